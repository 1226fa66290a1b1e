#include "core/error.h"

#include <charconv>

namespace codedvo {

void ThrowFileError(const std::filesystem::path& path, const std::string& message) {
  throw Error(path.string() + ": " + message);
}

std::string OneLine(const std::string& text) {
  std::string out;
  bool pending_break = false;
  for (char c : text) {
    if (c == '\n' || c == '\r') {
      pending_break = true;
      continue;
    }
    if (pending_break && (c == ' ' || c == '\t')) continue;
    if (pending_break && !out.empty()) {
      while (!out.empty() && (out.back() == ' ' || out.back() == '\t'))
        out.pop_back();
      out += "; ";
    }
    pending_break = false;
    out += c;
  }
  while (!out.empty() && (out.back() == ' ' || out.back() == '\t'))
    out.pop_back();
  const size_t first = out.find_first_not_of(" \t");
  return first == std::string::npos ? "" : out.substr(first);
}

std::string NumberText(double value) {
  char buffer[64];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, end);
}

}  // namespace codedvo
