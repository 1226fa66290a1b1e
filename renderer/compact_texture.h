// A texture whose channels each hold at most 256 distinct values (every 8-bit image, e.g. the
// PNG/JPEG textures of a glTF file) stored as one byte per channel plus a 256-entry palette per
// channel. Lookups are memory bound (incoherent rays touch random texels), and the codes take a
// quarter of the float texels' memory; the bilinear arithmetic is the same as
// scenes::Texture::Sample, so the result is identical bit for bit. Other textures (procedural
// float textures) are sampled through scenes::Texture::Sample unchanged.
#pragma once

#include <cstdint>
#include <vector>

#include "scenes/scene.h"

namespace codedvo::renderer {

class CompactTexture {
 public:
  // Builds the codes if every channel of source has at most 256 distinct values. source must
  // outlive this object.
  explicit CompactTexture(const scenes::Texture& source);

  // RGB of source.Sample(uv), bit for bit.
  scenes::Vec3f SampleRgb(scenes::Vec2f uv) const;

 private:
  const scenes::Texture* source_;
  bool compact_ = false;
  std::vector<uint8_t> codes_;  // width * height * 4 (R, G, B codes and one pad byte).
  std::vector<float> palette_;  // 3 * 256: channel c's value of code k at c * 256 + k.
};

}  // namespace codedvo::renderer
