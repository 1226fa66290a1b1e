// libFuzzer target: glTF scenes (scenes/gltf_loader.h), .gltf or .glb by the magic bytes. The
// fixture's texture tiny.png sits beside the input so that the seed's external image resolves.
#include <cstring>
#include <filesystem>

#include "scenes/gltf_loader.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  std::filesystem::copy_file(std::filesystem::path(CODEDVO_TEST_DIR) / "data/scenes/tiny.png",
                             codedvo::fuzz::FuzzDir() / "tiny.png",
                             std::filesystem::copy_options::overwrite_existing);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const bool binary = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  const auto path = codedvo::fuzz::WriteInput(data, size, binary ? "input.glb" : "input.gltf");
  codedvo::fuzz::AcceptOrReject([&] { codedvo::scenes::LoadGltfScene(path); });
  return 0;
}
