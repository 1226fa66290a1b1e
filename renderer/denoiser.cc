// A-Trous denoiser; see denoiser.h for the equations and their sources.
#include "renderer/denoiser.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "core/error.h"
#include "core/parallel.h"
#include "renderer/bsdf.h"

namespace codedvo::renderer {
namespace {

// DenoiserOptions::sigma_normal is 8, not SVGF's 128: normal-mapped materials (every builtin
// room's fabrics and woods) tilt neighbouring shading normals by 10-20 degrees, where 128 leaves
// weights of 0.98^128 = 0.07 down to 1e-3, so the filter kept fireflies and noise on them
// (livingroom, 160x120, 8 spp: relative RMSE 0.132 with 128, 0.085 with 8, against 1024 spp).
constexpr float kAlbedoFloor = 1e-3f;
constexpr float kFireflyRatio = 2.0f;
constexpr float kKernel[5] = {1.0f / 16, 4.0f / 16, 6.0f / 16, 4.0f / 16, 1.0f / 16};
// Exponents are clamped here: exp(-20) = 2e-9 changes no half-precision output.
constexpr float kMaxExponent = 20.0f;

// exp(-x) for x in [0, kMaxExponent], relative error below 2e-6, without libm (glibc's expf
// was half the filter's time, and this vectorises): 2^(-x log2 e) split into an integer power
// and a degree-5 polynomial of the fraction. floor(t) is trunc(t + 32) - 32 (t > -32).
inline float ExpNeg(float x) {
  const float t = -x * 1.44269504f;
  const int32_t i = static_cast<int32_t>(t + 32.0f) - 32;
  const float f = t - static_cast<float>(i);  // [0, 1).
  const float p =
      1.0f +
      f * (0.693147182f +
           f * (0.240226507f + f * (0.0555041087f + f * (0.00961812911f + f * 0.00133335581f))));
  const int32_t bits = (i + 127) << 23;
  float scale;
  std::memcpy(&scale, &bits, 4);
  return p * scale;
}

// Rec. 709 luminance of linear RGB.
inline float Luminance(float r, float g, float b) {
  return 0.2126f * r + 0.7152f * g + 0.0722f * b;
}

// The per-pixel planes the filter reads, one float per pixel each (planes vectorise): the
// demodulated radiance and its luminance (filtered as a fourth channel: luminance is linear),
// the luminance variance, and the guides.
struct Planes {
  int width = 0, height = 0;
  std::vector<float> color[4];   // R, G, B / albedo, and their luminance.
  std::vector<float> variance;   // Luminance variance.
  std::vector<float> depth;      // Planar depth, 0 = miss.
  std::vector<float> slope[2];   // d depth / dx, dy (the smaller one-sided one).
  std::vector<float> normal[3];  // Unit normal (or 0).
};

// The one-sided difference of smaller magnitude (a silhouette on one side does not make the
// gradient huge), 0 for a miss or with no neighbour that hits.
float DepthSlope(const Image& depth, int x, int y, int dx, int dy) {
  const float z = depth.At(x, y);
  if (z <= 0.0f) return 0.0f;
  float best = 0.0f;
  bool found = false;
  for (int s : {-1, 1}) {
    const int xs = x + s * dx, ys = y + s * dy;
    if (xs < 0 || ys < 0 || xs >= depth.width || ys >= depth.height) continue;
    const float zs = depth.At(xs, ys);
    if (zs <= 0.0f) continue;
    const float slope = (zs - z) * s;
    if (!found || std::fabs(slope) < std::fabs(best)) best = slope;
    found = true;
  }
  return best;
}

// Clamps isolated outliers (fireflies: one sample of a rare bright path) to kFireflyRatio times
// the brightest of their 8 neighbours, in demodulated luminance, before filtering: the
// edge-stopping weights would otherwise keep a firefly whose neighbours reject it. The variance is
// left alone (the pixel stays uncertain, so the filter still averages it).
void SuppressFireflies(Planes* p) {
  const std::vector<float> lum = p->color[3];
  for (int y = 0; y < p->height; ++y)
    for (int x = 0; x < p->width; ++x) {
      float brightest = 0.0f;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int xs = x + dx, ys = y + dy;
          if ((dx == 0 && dy == 0) || xs < 0 || ys < 0 || xs >= p->width || ys >= p->height)
            continue;
          brightest = std::max(brightest, lum[static_cast<size_t>(ys) * p->width + xs]);
        }
      const size_t i = static_cast<size_t>(y) * p->width + x;
      const float limit = kFireflyRatio * brightest;
      if (!(lum[i] > limit)) continue;
      const float scale = limit / lum[i];
      for (auto& plane : p->color)
        plane[i] *= scale;
    }
}

Planes MakePlanes(const Image& linear, const Image& depth_m, const GuideBuffers& guides) {
  Planes p;
  p.width = linear.width;
  p.height = linear.height;
  const size_t n = linear.PixelCount();
  for (auto& plane : p.color)
    plane.resize(n);
  for (auto& plane : p.normal)
    plane.resize(n);
  p.variance.resize(n);
  p.depth = depth_m.pixels;
  p.slope[0].resize(n);
  p.slope[1].resize(n);
  for (size_t i = 0; i < n; ++i) {
    float a[3];
    for (int c = 0; c < 3; ++c) {
      a[c] = std::max(guides.albedo.pixels[3 * i + c], kAlbedoFloor);
      p.color[c][i] = linear.pixels[3 * i + c] / a[c];
    }
    p.color[3][i] = Luminance(p.color[0][i], p.color[1][i], p.color[2][i]);
    const float la = Luminance(a[0], a[1], a[2]);
    p.variance[i] = guides.luminance_variance.pixels[i] / (la * la);
    const float* nr = &guides.normal.pixels[3 * i];
    const float len = std::sqrt(nr[0] * nr[0] + nr[1] * nr[1] + nr[2] * nr[2]);
    for (int c = 0; c < 3; ++c)
      p.normal[c][i] = len > 0.0f ? nr[c] / len : 0.0f;
  }
  SuppressFireflies(&p);
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < p.width; ++x) {
      const size_t i = static_cast<size_t>(y) * p.width + x;
      p.slope[0][i] = DepthSlope(depth_m, x, y, 1, 0);
      p.slope[1][i] = DepthSlope(depth_m, x, y, 0, 1);
    }
  return p;
}

// 1 / (sigma_l sqrt(g3x3(Var)) + eps) around every pixel of row y, g3x3 the 3x3 Gaussian
// (1 2 1 / 2 4 2 / 1 2 1) / 16: SVGF's prefilter, as the estimate from a few samples is itself
// noisy.
void LuminanceScale(const Planes& p, int y, float sigma_l, float* out) {
  for (int x = 0; x < p.width; ++x) {
    float sum = 0.0f, weight = 0.0f;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int xs = x + dx, ys = y + dy;
        if (xs < 0 || ys < 0 || xs >= p.width || ys >= p.height) continue;
        const float w = (dx == 0 ? 2.0f : 1.0f) * (dy == 0 ? 2.0f : 1.0f);
        sum += w * p.variance[static_cast<size_t>(ys) * p.width + xs];
        weight += w;
      }
    out[x] = 1.0f / (sigma_l * std::sqrt(sum / weight) + 1e-10f);
  }
}

// The parameters of one iteration.
struct IterationParams {
  int step;           // Spread of the kernel taps, pixels.
  float sigma_z;      // sigma_depth.
  float sigma_l;      // sigma_luminance.
  float exponent;     // sigma_normal.
  int squarings;      // With square_chain: exponent = 2^squarings.
  bool square_chain;  // The exponent is a power of two: repeated squaring instead of pow.
};

// Accumulators of one row.
struct RowSums {
  std::vector<float> color[4], weight, variance, scale;
  explicit RowSums(int width) : weight(width), variance(width), scale(width) {
    for (auto& c : color)
      c.resize(width);
  }
};

// max(0, d)^(2^kSquarings) by repeated squaring; kSquarings < 0: max(0, d)^exponent by pow.
template <int kSquarings>
inline float NormalWeight(float d, float exponent) {
  d = MaxF(d, 0.0f);
  if constexpr (kSquarings < 0) {
    return std::pow(d, exponent);
  } else {
    for (int i = 0; i < kSquarings; ++i)
      d *= d;
    return d;
  }
}

// Adds tap (kx, ky) to row y's sums, for the pixels whose tap lies inside the image. Branch
// free over x, with restrict pointers, so that it vectorises (4 pixels per SSE instruction).
template <int kSquarings>
void AddTapAs(const Planes& p, const IterationParams& q, int y, int kx, int ky, RowSums* s) {
  const int ox = kx * q.step, oy = ky * q.step, ys = y + oy;
  const int x0 = std::max(0, -ox), x1 = std::min(p.width, p.width - ox);
  if (x0 >= x1) return;
  const size_t row = static_cast<size_t>(y) * p.width + x0;
  const size_t tap = static_cast<size_t>(ys) * p.width + x0 + ox;  // >= 0: x0 + ox >= 0.
  const int n = x1 - x0;
  const float h = kKernel[kx + 2] * kKernel[ky + 2];
  const float* __restrict zc = &p.depth[row];
  const float* __restrict gx = &p.slope[0][row];
  const float* __restrict gy = &p.slope[1][row];
  const float* __restrict lc = &p.color[3][row];
  const float* __restrict n0 = &p.normal[0][row];
  const float* __restrict n1 = &p.normal[1][row];
  const float* __restrict n2 = &p.normal[2][row];
  const float* __restrict scale = &s->scale[x0];
  const float* __restrict zt = &p.depth[tap];
  const float* __restrict lt = &p.color[3][tap];
  const float* __restrict t0 = &p.normal[0][tap];
  const float* __restrict t1 = &p.normal[1][tap];
  const float* __restrict t2 = &p.normal[2][tap];
  const float* __restrict c0 = &p.color[0][tap];
  const float* __restrict c1 = &p.color[1][tap];
  const float* __restrict c2 = &p.color[2][tap];
  const float* __restrict vt = &p.variance[tap];
  float* __restrict s0 = &s->color[0][x0];
  float* __restrict s1 = &s->color[1][x0];
  float* __restrict s2 = &s->color[2][x0];
  float* __restrict s3 = &s->color[3][x0];
  float* __restrict sw = &s->weight[x0];
  float* __restrict sv = &s->variance[x0];
  const float fox = static_cast<float>(ox), foy = static_cast<float>(oy);
  const float sigma_z = q.sigma_z, exponent = q.exponent;
  int x = 0;
#if defined(__SSE2__)
  if constexpr (kSquarings >= 0) {
    // Four pixels at a time, the same operations in the same order as the scalar loop below, so
    // the result is bit for bit the same (min/max as a > b ? a : b, as MaxF / MinF).
    const __m128 v_sigma = _mm_set1_ps(sigma_z), v_fox = _mm_set1_ps(fox), v_foy = _mm_set1_ps(foy),
                 v_h = _mm_set1_ps(h);
    const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
    const auto fabs4 = [&](__m128 v) { return _mm_and_ps(v, abs_mask); };
    const auto max4 = [](__m128 a, __m128 b) {  // a > b ? a : b.
      const __m128 gt = _mm_cmpgt_ps(a, b);
      return _mm_or_ps(_mm_and_ps(gt, a), _mm_andnot_ps(gt, b));
    };
    const auto min4 = [](__m128 a, __m128 b) {  // a < b ? a : b.
      const __m128 lt = _mm_cmplt_ps(a, b);
      return _mm_or_ps(_mm_and_ps(lt, a), _mm_andnot_ps(lt, b));
    };
    for (; x + 4 <= n; x += 4) {
      const __m128 z = _mm_loadu_ps(zc + x);
      const __m128 slope = fabs4(_mm_add_ps(_mm_mul_ps(_mm_loadu_ps(gx + x), v_fox),
                                            _mm_mul_ps(_mm_loadu_ps(gy + x), v_foy)));
      const __m128 den = _mm_add_ps(_mm_mul_ps(v_sigma, slope),
                                    max4(_mm_mul_ps(_mm_set1_ps(1e-3f), z), _mm_set1_ps(1e-6f)));
      const __m128 lum_t = _mm_loadu_ps(lt + x);
      const __m128 e = min4(_mm_add_ps(_mm_div_ps(fabs4(_mm_sub_ps(z, _mm_loadu_ps(zt + x))), den),
                                       _mm_mul_ps(fabs4(_mm_sub_ps(_mm_loadu_ps(lc + x), lum_t)),
                                                  _mm_loadu_ps(scale + x))),
                            _mm_set1_ps(kMaxExponent));
      __m128 d = _mm_add_ps(_mm_add_ps(_mm_mul_ps(_mm_loadu_ps(n0 + x), _mm_loadu_ps(t0 + x)),
                                       _mm_mul_ps(_mm_loadu_ps(n1 + x), _mm_loadu_ps(t1 + x))),
                            _mm_mul_ps(_mm_loadu_ps(n2 + x), _mm_loadu_ps(t2 + x)));
      d = max4(d, _mm_setzero_ps());
      for (int i = 0; i < kSquarings; ++i)
        d = _mm_mul_ps(d, d);
      // ExpNeg, four lanes.
      const __m128 t = _mm_mul_ps(_mm_sub_ps(_mm_setzero_ps(), e), _mm_set1_ps(1.44269504f));
      const __m128i i =
          _mm_sub_epi32(_mm_cvttps_epi32(_mm_add_ps(t, _mm_set1_ps(32.0f))), _mm_set1_epi32(32));
      const __m128 f = _mm_sub_ps(t, _mm_cvtepi32_ps(i));
      __m128 poly = _mm_set1_ps(0.00133335581f);
      for (const float c : {0.00961812911f, 0.0555041087f, 0.240226507f, 0.693147182f, 1.0f})
        poly = _mm_add_ps(_mm_set1_ps(c), _mm_mul_ps(f, poly));
      const __m128 pow2 =
          _mm_castsi128_ps(_mm_slli_epi32(_mm_add_epi32(i, _mm_set1_epi32(127)), 23));
      const __m128 w = _mm_mul_ps(_mm_mul_ps(v_h, d), _mm_mul_ps(poly, pow2));
      const auto accumulate = [&](float* sum, const float* value) {
        _mm_storeu_ps(sum + x,
                      _mm_add_ps(_mm_loadu_ps(sum + x), _mm_mul_ps(w, _mm_loadu_ps(value + x))));
      };
      accumulate(s0, c0);
      accumulate(s1, c1);
      accumulate(s2, c2);
      accumulate(s3, lt);
      _mm_storeu_ps(sw + x, _mm_add_ps(_mm_loadu_ps(sw + x), w));
      _mm_storeu_ps(sv + x, _mm_add_ps(_mm_loadu_ps(sv + x),
                                       _mm_mul_ps(_mm_mul_ps(w, w), _mm_loadu_ps(vt + x))));
    }
  }
#endif
  for (; x < n; ++x) {
    const float den = sigma_z * std::fabs(gx[x] * fox + gy[x] * foy) + MaxF(1e-3f * zc[x], 1e-6f);
    const float e =
        MinF(std::fabs(zc[x] - zt[x]) / den + std::fabs(lc[x] - lt[x]) * scale[x], kMaxExponent);
    const float wn =
        NormalWeight<kSquarings>(n0[x] * t0[x] + n1[x] * t1[x] + n2[x] * t2[x], exponent);
    const float w = h * wn * ExpNeg(e);
    s0[x] += w * c0[x];
    s1[x] += w * c1[x];
    s2[x] += w * c2[x];
    s3[x] += w * lt[x];
    sw[x] += w;
    sv[x] += w * w * vt[x];
  }
}

// AddTapAs for the iteration's normal exponent.
void AddTap(const Planes& p, const IterationParams& q, int y, int kx, int ky, RowSums* s) {
  if (!q.square_chain) return AddTapAs<-1>(p, q, y, kx, ky, s);
  switch (q.squarings) {
    case 0:
      return AddTapAs<0>(p, q, y, kx, ky, s);
    case 1:
      return AddTapAs<1>(p, q, y, kx, ky, s);
    case 2:
      return AddTapAs<2>(p, q, y, kx, ky, s);
    case 3:
      return AddTapAs<3>(p, q, y, kx, ky, s);
    case 4:
      return AddTapAs<4>(p, q, y, kx, ky, s);
    case 5:
      return AddTapAs<5>(p, q, y, kx, ky, s);
    case 6:
      return AddTapAs<6>(p, q, y, kx, ky, s);
    case 7:
      return AddTapAs<7>(p, q, y, kx, ky, s);
    default:
      return AddTapAs<-1>(p, q, y, kx, ky, s);
  }
}

// One A-Trous iteration: p's colour and variance filtered into out->color and out->variance
// (sized as p's; out's other planes are not used).
void Iterate(const Planes& p, const IterationParams& q, int threads, Planes* out) {
  ParallelFor(p.height, threads, [&](int y, int) {
    RowSums s(p.width);
    LuminanceScale(p, y, q.sigma_l, s.scale.data());
    const size_t row = static_cast<size_t>(y) * p.width;
    const float h0 = kKernel[2] * kKernel[2];
    for (int x = 0; x < p.width; ++x) {  // The centre tap, weight h0 (w = 1).
      for (int c = 0; c < 4; ++c)
        s.color[c][x] = h0 * p.color[c][row + x];
      s.weight[x] = h0;
      s.variance[x] = h0 * h0 * p.variance[row + x];
    }
    for (int ky = -2; ky <= 2; ++ky) {
      const int ys = y + ky * q.step;
      if (ys < 0 || ys >= p.height) continue;
      for (int kx = -2; kx <= 2; ++kx)
        if (kx != 0 || ky != 0) AddTap(p, q, y, kx, ky, &s);
    }
    for (int x = 0; x < p.width; ++x) {
      const float inv = 1.0f / s.weight[x];
      for (int c = 0; c < 4; ++c)
        out->color[c][row + x] = s.color[c][x] * inv;
      out->variance[row + x] = s.variance[x] * inv * inv;
    }
  });
}

}  // namespace

void DenoiserOptions::Check() const {
  Ensure(iterations >= 0 && iterations <= 10, "denoiser: iterations must be in [0, 10]");
  Ensure(std::isfinite(sigma_depth) && sigma_depth > 0, "denoiser: sigma_depth must be positive");
  Ensure(std::isfinite(sigma_normal) && sigma_normal >= 0, "denoiser: sigma_normal must be >= 0");
  Ensure(std::isfinite(sigma_luminance) && sigma_luminance > 0,
         "denoiser: sigma_luminance must be positive");
}

OptionTable<DenoiserOptions> DenoiserOptions::Table() {
  using O = DenoiserOptions;
  OptionTable<O> t;
  t.Add("iterations", &O::iterations, "A-Trous iterations of the denoiser (spread 2^i)",
        {"denoise-iterations"});
  t.Add("sigma_depth", &O::sigma_depth, "Denoiser depth tolerance along the depth gradient",
        {"denoise-sigma-depth"});
  t.Add("sigma_normal", &O::sigma_normal, "Denoiser normal weight exponent",
        {"denoise-sigma-normal"});
  t.Add("sigma_luminance", &O::sigma_luminance,
        "Denoiser luminance tolerance, noise standard deviations", {"denoise-sigma-luminance"});
  return t;
}

Image Denoise(const Image& linear, const Image& depth_m, const GuideBuffers& guides,
              const DenoiserOptions& options, int threads) {
  options.Check();
  Ensure(linear.channels == 3 && depth_m.channels == 1 && guides.albedo.channels == 3 &&
             guides.normal.channels == 3 && guides.luminance_variance.channels == 1,
         "denoiser: expected 3-channel radiance, albedo and normal, 1-channel depth and variance");
  Ensure(linear.SameSize(depth_m) && linear.SameSize(guides.albedo) &&
             linear.SameSize(guides.normal) && linear.SameSize(guides.luminance_variance),
         "denoiser: the radiance, depth and guide buffers differ in size");
  Planes p = MakePlanes(linear, depth_m, guides);
  IterationParams q;
  q.sigma_z = static_cast<float>(options.sigma_depth);
  q.sigma_l = static_cast<float>(options.sigma_luminance);
  q.exponent = static_cast<float>(options.sigma_normal);
  q.squarings = 0;
  while (q.squarings < 10 && std::ldexp(1.0, q.squarings) < options.sigma_normal)
    ++q.squarings;
  q.square_chain = std::ldexp(1.0, q.squarings) == options.sigma_normal;
  Planes next;  // Only what Iterate writes: the filtered colour and variance.
  for (auto& plane : next.color)
    plane.resize(p.variance.size());
  next.variance.resize(p.variance.size());
  for (int i = 0; i < options.iterations; ++i) {
    q.step = 1 << i;
    Iterate(p, q, threads, &next);
    for (int c = 0; c < 4; ++c)
      p.color[c].swap(next.color[c]);
    p.variance.swap(next.variance);
  }
  Image out(linear.width, linear.height, 3);
  for (size_t i = 0; i < linear.PixelCount(); ++i)
    for (int c = 0; c < 3; ++c)
      out.pixels[3 * i + c] =
          p.color[c][i] * std::max(guides.albedo.pixels[3 * i + c], kAlbedoFloor);
  return out;
}

void RescaleLayers(const Image& noisy, const Image& denoised, DeepLayers* layers) {
  Ensure(noisy.SameSize(denoised) && noisy.channels == 3 && denoised.channels == 3 &&
             layers->width == noisy.width && layers->height == noisy.height,
         "denoiser: the deep layers differ in size from the radiance");
  for (size_t p = 0; p < layers->PixelCount(); ++p) {
    for (int c = 0; c < 3; ++c) {
      const float before = noisy.pixels[3 * p + c], after = denoised.pixels[3 * p + c];
      for (uint32_t s = layers->sample_offsets[p]; s < layers->sample_offsets[p + 1]; ++s) {
        float& v = layers->rgb[3 * s + c];
        v = before > 0.0f ? v * (after / before) : layers->alpha[s] * after;
      }
    }
  }
}

}  // namespace codedvo::renderer
