// libFuzzer target: .npy files (core/npy.h), as `codedvo psf --bank` and the evaluator read them.
#include "core/npy.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = codedvo::fuzz::WriteInput(data, size, "input.npy");
  codedvo::fuzz::AcceptOrReject([&] {
    const codedvo::NpyArray array = codedvo::ReadNpy(path);
    size_t count = 1;
    for (size_t d : array.shape)
      count *= d;
    if (count != array.values.size()) __builtin_trap();
  });
  return 0;
}
