// libFuzzer target: a sequence folder's camera.json (core/sequence_folder.h), read and written
// back.
#include "core/sequence_folder.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = codedvo::fuzz::WriteInput(data, size, "camera.json");
  codedvo::fuzz::AcceptOrReject([&] {
    const codedvo::SequenceCamera camera = codedvo::ReadSequenceCamera(path);
    codedvo::SequenceCamera::FromJson(camera.ToJson(), "again").Check("again");
  });
  return 0;
}
