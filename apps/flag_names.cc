#include "apps/flag_names.h"

#include <algorithm>
#include <cctype>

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
    } catch (const Error& e) {
      throw Error(NameFlags(table, e.what()));
    }
  };
}

}  // namespace codedvo::apps
