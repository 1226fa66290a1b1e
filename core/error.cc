#include "core/error.h"

#include <charconv>

namespace codedvo {

void ThrowFileError(const std::filesystem::path& path, const std::string& message) {
  throw Error(path.string() + ": " + message);
}

std::string NumberText(double value) {
  char buffer[64];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, end);
}

}  // namespace codedvo
