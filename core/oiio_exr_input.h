// OpenImageIO's EXR reader, alone. When OpenEXR refuses a file, ImageInput::open goes on to try
// every other format reader on it (LibRaw's among them zeroes megabytes per try), which is slow
// and can read a damaged .exr as something else. For .cc files that read EXRs through
// OpenImageIO (core/image_io.cc, optics/psf_bank_io.cc); it includes OpenImageIO's header.
#pragma once

#include <OpenImageIO/imageio.h>

#include <filesystem>
#include <memory>

namespace codedvo {

// Opens path with the OpenEXR reader only, with config's hints if given. Throws
// Error("<path>: cannot read EXR: <OpenImageIO's reason>") if it cannot.
std::unique_ptr<OIIO::ImageInput> OpenExrInput(const std::filesystem::path& path,
                                               const OIIO::ImageSpec* config = nullptr);

}  // namespace codedvo
