#include "core/oiio_exr_input.h"

#include <string>

#include "core/error.h"

namespace codedvo {

std::unique_ptr<OIIO::ImageInput> OpenExrInput(const std::filesystem::path& path,
                                               const OIIO::ImageSpec* config) {
  auto input = OIIO::ImageInput::create("openexr", false, config);
  if (!input) ThrowFileError(path, "cannot read EXR: " + OneLine(OIIO::geterror()));
  OIIO::ImageSpec spec;
  const bool opened =
      config ? input->open(path.string(), spec, *config) : input->open(path.string(), spec);
  if (!opened) ThrowFileError(path, "cannot read EXR: " + OneLine(input->geterror()));
  return input;
}

}  // namespace codedvo
