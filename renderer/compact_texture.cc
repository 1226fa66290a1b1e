// Palette-coded textures; see compact_texture.h.
#include "renderer/compact_texture.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace codedvo::renderer {

using scenes::Texture;
using scenes::Vec2f;
using scenes::Vec3f;
using scenes::Wrap;

using scenes::FloatBits;

CompactTexture::CompactTexture(const Texture& source) : source_(&source) {
  const size_t n = static_cast<size_t>(std::max(source.width, 0)) * std::max(source.height, 0);
  if (n == 0 || source.texels.size() != n * 4) return;
  // Distinct values by bit pattern (so that -0 and 0 stay apart and the lookup is exact).
  std::vector<uint32_t> values[3];
  for (int c = 0; c < 3; ++c) {
    values[c].resize(n);
    for (size_t i = 0; i < n; ++i)
      values[c][i] = FloatBits(source.texels[i * 4 + c]);
    std::sort(values[c].begin(), values[c].end());
    values[c].erase(std::unique(values[c].begin(), values[c].end()), values[c].end());
    if (values[c].size() > 256) return;
  }
  palette_.assign(3 * 256, 0.0f);
  codes_.assign(n * 4, 0);
  for (int c = 0; c < 3; ++c) {
    for (size_t k = 0; k < values[c].size(); ++k)
      std::memcpy(&palette_[c * 256 + k], &values[c][k], sizeof(float));
    for (size_t i = 0; i < n; ++i) {
      const uint32_t b = FloatBits(source.texels[i * 4 + c]);
      codes_[i * 4 + c] = static_cast<uint8_t>(
          std::lower_bound(values[c].begin(), values[c].end(), b) - values[c].begin());
    }
  }
  compact_ = true;
}

Vec3f CompactTexture::SampleRgb(Vec2f uv) const {
  const Texture& t = *source_;
  if (!compact_) {
    const auto s = t.Sample(uv);
    return {s[0], s[1], s[2]};
  }
  const auto rgb = scenes::FilterTexels<3>(
      uv, t.width, t.height, t.wrap_s, t.wrap_t, t.nearest, [&](int x, int y, int c) {
        return palette_[c * 256 + codes_[(static_cast<size_t>(y) * t.width + x) * 4 + c]];
      });
  return {rgb[0], rgb[1], rgb[2]};
}

}  // namespace codedvo::renderer
