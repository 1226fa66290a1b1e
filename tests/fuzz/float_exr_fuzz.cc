// libFuzzer target: the float scanline EXR reader (core/exr_float_reader.h) after the header
// check, as ReadImage runs them for depth maps and linear colour. Files it does not take are
// left to OpenEXR, which this target does not run.
#include "core/exr_float_reader.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = codedvo::fuzz::WriteInput(data, size, "input.exr");
  codedvo::fuzz::AcceptOrReject([&] {
    const codedvo::ExrLayout layout = codedvo::CheckExrHeader(path);
    codedvo::Image image;
    if (!codedvo::ReadFloatScanlineExr(path, layout, &image, nullptr)) return;
    if (image.pixels.size() !=
        static_cast<size_t>(image.width) * image.height * static_cast<size_t>(image.channels))
      __builtin_trap();
  });
  return 0;
}
