// libFuzzer target: height-map and aperture text matrices (optics/phase_mask.h), as `codedvo
// psf --height-map` and `--aperture` read them (5 x 5 pupil samples, the size of the seeds).
#include "optics/phase_mask.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = codedvo::fuzz::WriteInput(data, size, "mask.txt");
  codedvo::fuzz::AcceptOrReject([&] {
    const codedvo::optics::TextMatrix matrix = codedvo::optics::ReadTextMatrix(path);
    if (matrix.values.size() != static_cast<size_t>(matrix.rows) * matrix.columns) __builtin_trap();
  });
  codedvo::fuzz::AcceptOrReject([&] { codedvo::optics::ReadHeightMap(path, 5); });
  codedvo::fuzz::AcceptOrReject([&] { codedvo::optics::ReadAperture(path, 5); });
  return 0;
}
