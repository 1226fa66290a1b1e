#include "apps/flag_names.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "apps/flag_checks.h"
#include "core/error.h"

namespace codedvo::apps {
namespace {

bool IsWordChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-' ||
         c == '/';
}

bool NamesWord(const std::string& text, const std::string& word) {
  for (size_t at = text.find(word); at != std::string::npos; at = text.find(word, at + 1)) {
    const size_t end = at + word.size();
    if ((at == 0 || !IsWordChar(text[at - 1])) && (end == text.size() || !IsWordChar(text[end])))
      return true;
  }
  return false;
}

// True if the text before message's first ": " is a path: no spaces, and a '/' or a '.' in it,
// or an existing file.
bool NamesFile(const std::string& message) {
  const size_t colon = message.find(": ");
  if (colon == std::string::npos) return false;
  const std::string head = message.substr(0, colon);
  if (head.empty()) return false;
  if (head.find(' ') == std::string::npos && head.find_first_of("/.") != std::string::npos)
    return true;
  std::error_code ec;
  return std::filesystem::exists(head, ec);
}

}  // namespace

std::string NameFlags(const FieldFlags& table, const std::string& message) {
  std::vector<std::string> flags;
  for (const FieldFlag& entry : table) {
    if (!NamesWord(message, entry.field)) continue;
    if (std::find(flags.begin(), flags.end(), entry.flag) == flags.end())
      flags.push_back(entry.flag);
  }
  std::string prefix;
  for (const std::string& flag : flags)
    prefix += flag + (flag == flags.back() ? ": " : ", ");
  return prefix + message;
}

std::function<void()> NamingFlags(FieldFlags table, std::function<void()> body) {
  return [table = std::move(table), body = std::move(body)] {
    try {
      body();
    } catch (const UsageError&) {
      throw;
    } catch (const Error& e) {
      const std::string named = NameFlags(table, e.what());
      if (named == e.what()) throw;
      // A message about a file ("<file>: ...") is bad data even where a flag could change the
      // outcome (--invalid-depth); one about an option value is a bad command line.
      if (NamesFile(e.what())) throw Error(named);
      throw UsageError(named);
    }
  };
}

}  // namespace codedvo::apps
