// libFuzzer target: TUM RGB-D index files, rgb.txt / depth.txt and associations.txt
// (core/tum_index.h), both read from the same input.
#include "core/tum_index.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = codedvo::fuzz::WriteInput(data, size, "associations.txt");
  codedvo::fuzz::AcceptOrReject([&] { codedvo::ReadTumIndex(path); });
  codedvo::fuzz::AcceptOrReject([&] { codedvo::ReadTumAssociations(path); });
  return 0;
}
