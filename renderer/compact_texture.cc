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

namespace {

uint32_t Bits(float f) {
  uint32_t b;
  std::memcpy(&b, &f, sizeof b);
  return b;
}

}  // namespace

CompactTexture::CompactTexture(const Texture& source) : source_(&source) {
  const size_t n = static_cast<size_t>(std::max(source.width, 0)) * std::max(source.height, 0);
  if (n == 0 || source.texels.size() != n * 4) return;
  // Distinct values by bit pattern (so that -0 and 0 stay apart and the lookup is exact).
  std::vector<uint32_t> values[3];
  for (int c = 0; c < 3; ++c) {
    values[c].resize(n);
    for (size_t i = 0; i < n; ++i)
      values[c][i] = Bits(source.texels[i * 4 + c]);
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
      const uint32_t b = Bits(source.texels[i * 4 + c]);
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
  // The steps and operation order of scenes::Texture::Sample, with texel value
  // palette[code] in place of the float texel.
  if (t.wrap_s == Wrap::kRepeat) uv.x -= std::floor(uv.x);
  if (t.wrap_t == Wrap::kRepeat) uv.y -= std::floor(uv.y);
  const float fx = uv.x * t.width - 0.5f;
  const float fy = uv.y * t.height - 0.5f;
  const auto index = [](int i, int n, Wrap wrap) {
    return (i >= 0 && i < n) ? i : scenes::WrapIndex(i, n, wrap);
  };
  const auto texel = [&](int x, int y, int c) {
    return palette_[c * 256 + codes_[(static_cast<size_t>(y) * t.width + x) * 4 + c]];
  };
  if (t.nearest) {
    const int x = index(static_cast<int>(std::floor(fx + 0.5f)), t.width, t.wrap_s);
    const int y = index(static_cast<int>(std::floor(fy + 0.5f)), t.height, t.wrap_t);
    return {texel(x, y, 0), texel(x, y, 1), texel(x, y, 2)};
  }
  const float x0f = std::floor(fx);
  const float y0f = std::floor(fy);
  const float ax = fx - x0f;
  const float ay = fy - y0f;
  const int x0 = static_cast<int>(x0f);
  const int y0 = static_cast<int>(y0f);
  const int xs[2] = {index(x0, t.width, t.wrap_s), index(x0 + 1, t.width, t.wrap_s)};
  const int ys[2] = {index(y0, t.height, t.wrap_t), index(y0 + 1, t.height, t.wrap_t)};
  const float wx[2] = {1.0f - ax, ax};
  const float wy[2] = {1.0f - ay, ay};
  float out[3] = {0.0f, 0.0f, 0.0f};
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      const float w = wx[i] * wy[j];
      for (int c = 0; c < 3; ++c)
        out[c] += w * texel(xs[i], ys[j], c);
    }
  return {out[0], out[1], out[2]};
}

}  // namespace codedvo::renderer
