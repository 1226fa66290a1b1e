#include "core/error.h"

namespace codedvo {

void ThrowFileError(const std::filesystem::path& path, const std::string& message) {
  throw Error(path.string() + ": " + message);
}

}  // namespace codedvo
