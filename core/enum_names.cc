#include "core/enum_names.h"

#include "core/error.h"

namespace codedvo {

void ThrowNotOneOf(const std::string& what, const std::string& text,
                   const std::vector<std::string>& names) {
  std::string list;
  for (const std::string& name : names)
    list += (list.empty() ? "" : ", ") + name;
  throw Error(what + " '" + text + "' is not one of " + list);
}

}  // namespace codedvo
