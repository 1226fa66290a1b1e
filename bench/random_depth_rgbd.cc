// random_depth_rgbd: the coding benchmark's worst case as an RGB-D folder that `codedvo code
// --dataset` reads (layout exr-depth): FRAMES frames of rgb/NNNNNN.png (the synthetic frame's
// texture, sRGB 8-bit, seeded per frame) and depth/NNNNNN.exr (metres, channel Z) whose depth is
// drawn independently per pixel, uniformly in [MIN_M, MAX_M], so that every layer of a bank over
// that range occupies every tile of the simulator. depth/NNNNNN.png (metres x 5000) holds the
// same depth for readers without EXR depth (CodedVO's generator reads TUM PNGs). Deterministic
// from the seed (splitmix64, not std:: distributions, so every standard library agrees).
// Usage: random_depth_rgbd OUT FRAMES [WIDTH HEIGHT MIN_M MAX_M SEED]
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>

#include "core/depth_io.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/synthetic_rgbd.h"

namespace {

using namespace codedvo;

struct Settings {
  std::filesystem::path out;
  int frames = 10, width = 640, height = 480;
  double min_m = 0.5, max_m = 6.0;  // The published bank's range, linspace(0.5, 6, 27).
  uint64_t seed = 1;
};

// splitmix64 (Steele et al. 2014): one 64-bit step of the sequence.
uint64_t SplitMix64(uint64_t* state) {
  uint64_t z = (*state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

void WriteFrame(const Settings& s, int index) {
  char stem[16];
  std::snprintf(stem, sizeof stem, "%06d", index);
  SyntheticRgbdOptions texture;
  texture.width = s.width;
  texture.height = s.height;
  texture.seed = s.seed + static_cast<uint64_t>(index);
  Image rgb = MakeSyntheticRgbd(texture).rgb_linear;
  ImageWriteOptions srgb;
  srgb.png_srgb = true;
  WriteImage(s.out / "rgb" / (std::string(stem) + ".png"), rgb, srgb);
  Image depth(s.width, s.height, 1);
  uint64_t state = s.seed * 0x100000001b3ULL + static_cast<uint64_t>(index);
  for (float& d : depth.pixels) {
    const double u = static_cast<double>(SplitMix64(&state) >> 11) * 0x1.0p-53;  // [0, 1).
    d = static_cast<float>(s.min_m + (s.max_m - s.min_m) * u);
  }
  WriteDepth(s.out / "depth" / (std::string(stem) + ".exr"), depth, 1.0);
  WriteDepth(s.out / "depth" / (std::string(stem) + ".png"), depth, 5000.0);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3 && argc != 8) {
    std::fprintf(stderr, "usage: random_depth_rgbd OUT FRAMES [WIDTH HEIGHT MIN_M MAX_M SEED]\n");
    return 2;
  }
  try {
    Settings s;
    s.out = argv[1];
    s.frames = std::stoi(argv[2]);
    if (argc == 8) {
      s.width = std::stoi(argv[3]);
      s.height = std::stoi(argv[4]);
      s.min_m = std::stod(argv[5]);
      s.max_m = std::stod(argv[6]);
      s.seed = std::stoull(argv[7]);
    }
    Ensure(s.frames > 0 && s.width > 0 && s.height > 0 && s.min_m > 0 && s.max_m > s.min_m,
           "random_depth_rgbd: need FRAMES, WIDTH, HEIGHT > 0 and 0 < MIN_M < MAX_M");
    for (int i = 0; i < s.frames; ++i)
      WriteFrame(s, i);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "random_depth_rgbd: error: %s\n", e.what());
    return 1;
  }
}
