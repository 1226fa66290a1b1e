// Helpers shared by the optics tests: paths of the shared reference data.
#pragma once

#include <string>

namespace codedvo::testing {

// ../shared/reference/<name>.
inline std::string ReferencePath(const std::string& name) {
  return std::string(CODEDVO_SHARED_DIR) + "/reference/" + name;
}

}  // namespace codedvo::testing
