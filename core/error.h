// Errors. Every library failure is a codedvo::Error whose message is one line that names the
// file (or option) and what was wrong with it. Libraries throw; only main() catches, prints the
// line and exits non-zero.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>

namespace codedvo {

// text with each control character (newline, tab, ...) written as \n, \t or \xNN, for quoting
// user text (a JSON key) in a message that must stay one line.
std::string PrintableText(const std::string& text);

// The one exception type the project throws on bad input or failed I/O. Its message is always one
// line: control characters that reach it from quoted file content (an .npy dtype, a CSV token)
// are escaped by PrintableText, so main() never prints a second line.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(PrintableText(message)) {}
  explicit Error(const char* message) : Error(std::string(message)) {}
};

// Throws Error("<path>: <message>").
[[noreturn]] void ThrowFileError(const std::filesystem::path& path, const std::string& message);

// Shortest text that reads back as value (std::to_chars: "0.02", "-1", "inf", "nan"), for the
// "got <value>" part of messages.
std::string NumberText(double value);

// text on one line: every run of line breaks (and the spaces around it) becomes "; ", leading and
// trailing blanks are dropped. For third-party messages (OpenImageIO, libpng, OpenCV) that go
// into an Error.
std::string OneLine(const std::string& text);

// Throws Error(message) unless condition holds.
inline void Ensure(bool condition, const std::string& message) {
  if (!condition) throw Error(message);
}

}  // namespace codedvo
