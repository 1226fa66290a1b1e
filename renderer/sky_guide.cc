// Sky guide construction and sampling; see sky_guide.h for the mixture and its sources.
#include "renderer/sky_guide.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/parallel.h"
#include "renderer/bsdf.h"
#include "renderer/ray_caster.h"
#include "renderer/sampler.h"
#include "scenes/scene.h"

namespace codedvo::renderer {

using scenes::Cross;
using scenes::Dot;
using scenes::Length;

namespace {

constexpr int kClasses = 6;  // Dominant axis of the normal and its sign.
constexpr float kInvPi = 0.318309886f;

int NormalClass(Vec3f n) {
  const float ax = std::fabs(n.x), ay = std::fabs(n.y), az = std::fabs(n.z);
  if (ax >= ay && ax >= az) return n.x >= 0.0f ? 0 : 1;
  if (ay >= az) return n.y >= 0.0f ? 2 : 3;
  return n.z >= 0.0f ? 4 : 5;
}

float UnitHash(uint64_t key) {
  return ToUnitFloat(static_cast<uint32_t>(Mix64(key) >> 32));
}

// The interval [cdf[i], cdf[i + 1]) of cdf[0 .. n] (increasing from 0 to 65535) that holds
// u in [0, 65535): the last of positive width that starts at or below u. A branch-free count: a
// binary search's branches on random u mispredict, and they took most of the sampling time.
template <int n>
int Interval(const uint16_t* cdf, float u) {
  int i = 0;
  for (int k = 1; k < n; ++k)
    i += cdf[k] <= u;
  return i;
}

// part / whole in units of 1/65535, rounded (whole > 0, part <= whole).
uint16_t Quantize(uint64_t part, uint64_t whole) {
  return static_cast<uint16_t>((part * 65535 + whole / 2) / whole);
}

// Triangles by area, for points uniform over the surface.
struct AreaTable {
  explicit AreaTable(const scenes::Scene& scene) : cdf(scene.triangles.size()) {
    for (size_t i = 0; i < scene.triangles.size(); ++i) {
      const auto& v = scene.triangles[i].v;
      total += 0.5 * Length(Cross(scene.positions[v[1]] - scene.positions[v[0]],
                                  scene.positions[v[2]] - scene.positions[v[0]]));
      cdf[i] = total;
    }
  }
  size_t Pick(double u) const {
    return std::min<size_t>(cdf.size() - 1,
                            std::upper_bound(cdf.begin(), cdf.end(), u * total) - cdf.begin());
  }
  std::vector<double> cdf;
  double total = 0.0;
};

// Training point i: a point on the surface, offset along the unit normal n of side `side`.
bool TrainingPoint(const scenes::Scene& scene, const AreaTable& areas, int i, int side, Vec3f* x,
                   Vec3f* n) {
  const uint64_t key = static_cast<uint64_t>(i) * 0x9E3779B97F4A7C15ull;
  const auto& v = scene.triangles[areas.Pick(UnitHash(key ^ 1))].v;
  const Vec3f p0 = scene.positions[v[0]], p1 = scene.positions[v[1]], p2 = scene.positions[v[2]];
  const Vec3f cross = Cross(p1 - p0, p2 - p0);
  const float len = Length(cross);
  if (!(len > 0.0f)) return false;
  const float su = std::sqrt(UnitHash(key ^ 2)), sv = UnitHash(key ^ 3);
  const Vec3f p = p0 * (1.0f - su) + p1 * (su * (1.0f - sv)) + p2 * (su * sv);
  const float eps =
      1e-4f * MaxF(scenes::MaxComponent({std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)}), 1.0f);
  *n = (side ? -1.0f : 1.0f) * (cross / len);
  *x = p + *n * eps;
  return true;
}

// Ray r of `rays` from a training point's side: cosine-weighted about n, stratified over the
// largest square number of them.
Vec3f TrainingRay(int i, int side, int r, int rays, Vec3f n) {
  const int strata = static_cast<int>(std::sqrt(static_cast<double>(rays)));
  const uint64_t key = (static_cast<uint64_t>(i) * 0x9E3779B97F4A7C15ull) ^
                       (static_cast<uint64_t>(side * 65536 + r + 16) << 32);
  float u = UnitHash(key ^ 4), w = UnitHash(key ^ 5);
  if (r < strata * strata) {
    u = ((r % strata) + u) / strata;
    w = ((r / strata) + w) / strata;
  }
  return CosineAbout(n, u, w);
}

}  // namespace

void SkyGuideOptions::Check() const {
  // At most 32^3 cells x 6 classes x 128 bins of 4-byte counts (100 MB) while training, and
  // fewer than 2^31 rays, so that no count overflows.
  Ensure(cells >= 1 && cells <= 32, "sky_guide.cells must be in [1, 32]");
  Ensure(points >= 1 && points <= (1 << 22), "sky_guide.points must be in [1, 4194304]");
  Ensure(rays_per_point >= 1 && rays_per_point <= 256,
         "sky_guide.rays_per_point must be in [1, 256]");
  Ensure(min_escapes >= 1, "sky_guide.min_escapes must be >= 1");
  Ensure(min_rays >= 1, "sky_guide.min_rays must be >= 1");
  Ensure(cosine_share > 0.0 && cosine_share <= 1.0, "sky_guide.cosine_share must be in (0, 1]");
}

OptionTable<SkyGuideOptions> SkyGuideOptions::Table() {
  using O = SkyGuideOptions;
  OptionTable<O> t;
  t.Add("cells", &O::cells, "Sky guide grid cells along the scene's longest axis",
        {"sky-guide-cells"});
  t.Add("points", &O::points, "Sky guide training points (each on both sides)",
        {"sky-guide-points"});
  t.Add("rays_per_point", &O::rays_per_point, "Sky guide training rays per point and side",
        {"sky-guide-rays-per-point"});
  t.Add("min_escapes", &O::min_escapes, "Escapes a sky guide histogram needs",
        {"sky-guide-min-escapes"});
  t.Add("min_rays", &O::min_rays, "Training rays that, with fewer escapes, mean no sky ray there",
        {"sky-guide-min-rays"});
  t.Add("cosine_share", &O::cosine_share, "Share of cosine sampling in the sky guide's mixture",
        {"sky-guide-cosine-share"});
  return t;
}

SkyGuide::SkyGuide(const scenes::Scene& scene, const RayCaster& caster,
                   const SkyGuideOptions& options, int threads)
    : options_(options) {
  options_.Check();
  Ensure(!scene.triangles.empty(), "sky guide: scene '" + scene.name + "' has no triangles");
  Vec3f upper;
  scene.Bounds(&lower_, &upper);
  const Vec3f extent = upper - lower_;
  inv_cell_ = options_.cells / (MaxF(scenes::MaxComponent(extent), 1e-3f) * 1.0001f);
  nx_ = std::max(1, static_cast<int>(std::ceil(extent.x * inv_cell_)));
  ny_ = std::max(1, static_cast<int>(std::ceil(extent.y * inv_cell_)));
  nz_ = std::max(1, static_cast<int>(std::ceil(extent.z * inv_cell_)));
  const size_t slots = static_cast<size_t>(nx_) * ny_ * nz_ * kClasses;
  const AreaTable areas(scene);
  // Integer counts, so that the sums do not depend on the order the threads add them in.
  std::vector<std::atomic<uint32_t>> escapes(slots * kBins);
  std::vector<std::atomic<uint32_t>> escaped(slots), traced(slots);
  const int rays = options_.rays_per_point;
  constexpr int kChunk = 256;
  ParallelFor((options_.points + kChunk - 1) / kChunk, threads, [&](int chunk, int) {
    for (int i = chunk * kChunk; i < std::min(options_.points, (chunk + 1) * kChunk); ++i)
      for (int side = 0; side < 2; ++side) {
        Vec3f x, n;
        if (!TrainingPoint(scene, areas, i, side, &x, &n)) continue;
        const int slot = Slot(x, n);
        uint32_t slot_escapes = 0;
        for (int r = 0; r < rays; ++r) {
          const Vec3f d = TrainingRay(i, side, r, rays, n);
          if (caster.Occluded(x, d, 0.0f, std::numeric_limits<float>::infinity())) continue;
          escapes[static_cast<size_t>(slot) * kBins + Bin(d)].fetch_add(1,
                                                                        std::memory_order_relaxed);
          ++slot_escapes;
        }
        escaped[slot].fetch_add(slot_escapes, std::memory_order_relaxed);
        traced[slot].fetch_add(rays, std::memory_order_relaxed);
      }
  });
  training_rays_ = 2ull * rays * options_.points;
  std::vector<uint32_t> escape_counts(slots * kBins);
  std::vector<uint32_t> escaped_counts(slots), traced_counts(slots);
  for (size_t k = 0; k < escape_counts.size(); ++k)
    escape_counts[k] = escapes[k].load();
  for (size_t s = 0; s < slots; ++s) {
    escaped_counts[s] = escaped[s].load();
    traced_counts[s] = traced[s].load();
  }
  Build(escape_counts, escaped_counts, traced_counts);
}

void SkyGuide::Build(const std::vector<uint32_t>& escapes, const std::vector<uint32_t>& escaped,
                     const std::vector<uint32_t>& traced) {
  index_.assign(escaped.size(), kCosine);
  for (size_t s = 0; s < escaped.size(); ++s) {
    if (escaped[s] < static_cast<uint32_t>(options_.min_escapes)) {
      if (traced[s] >= static_cast<uint32_t>(options_.min_rays)) index_[s] = kNoSky;
      continue;
    }
    index_[s] = histograms();
    const uint32_t* w = &escapes[s * kBins];
    Histogram h{};
    uint64_t row_running = 0;
    for (int r = 0; r < kRows; ++r) {
      uint64_t row_total = 0;
      for (int c = 0; c < kColumns; ++c)
        row_total += w[r * kColumns + c];
      uint64_t running = 0;
      for (int c = 0; c < kColumns; ++c) {
        running += w[r * kColumns + c];
        h.column[r][c + 1] = row_total ? Quantize(running, row_total) : Quantize(c + 1, kColumns);
      }
      row_running += row_total;
      h.row[r + 1] = Quantize(row_running, escaped[s]);
    }
    histograms_.push_back(h);
  }
}

int SkyGuide::no_sky_slots() const {
  return static_cast<int>(std::count(index_.begin(), index_.end(), kNoSky));
}

int SkyGuide::Slot(Vec3f x, Vec3f n) const {
  const Vec3f g = (x - lower_) * inv_cell_;
  const int ix = std::clamp(static_cast<int>(g.x), 0, nx_ - 1);
  const int iy = std::clamp(static_cast<int>(g.y), 0, ny_ - 1);
  const int iz = std::clamp(static_cast<int>(g.z), 0, nz_ - 1);
  return ((iz * ny_ + iy) * nx_ + ix) * kClasses + NormalClass(n);
}

// Row from z = w.y; column of phi = atan2(w.z, w.x) in [0, 2 pi) without atan2 (a libm call,
// a fifth of the guide's cost): the quadrant from the signs, then within it the local angle
// theta = atan2(b, a) of the rotated (a, b) >= 0 is past 22.5, 45 and 67.5 degrees where
// b >= tan(22.5) a, b >= a and a <= tan(22.5) b.
int SkyGuide::Bin(Vec3f w) {
  static_assert(kColumns == 16, "Bin splits each quadrant into four columns");
  constexpr float kTan = 0.414213562f;  // tan(22.5 deg) = sqrt(2) - 1.
  const int row = std::clamp(static_cast<int>((w.y + 1.0f) * (0.5f * kRows)), 0, kRows - 1);
  int quadrant;
  float a, b;
  if (w.x > 0.0f && w.z >= 0.0f) {
    quadrant = 0, a = w.x, b = w.z;
  } else if (w.x <= 0.0f && w.z > 0.0f) {
    quadrant = 1, a = w.z, b = -w.x;
  } else if (w.x < 0.0f && w.z <= 0.0f) {
    quadrant = 2, a = -w.x, b = -w.z;
  } else {
    quadrant = 3, a = -w.z, b = w.x;  // Also w.x = w.z = 0: column 12, any is fine there.
  }
  const int column = 4 * quadrant + (b >= kTan * a) + (b >= a) + (a <= kTan * b);
  return row * kColumns + column;
}

float SkyGuide::Density(const Histogram& h, int row, int column) const {
  constexpr float kScale = kBins * 0.25f * kInvPi / (65535.0f * 65535.0f);
  // Unsigned: the product of two steps reaches 65535^2, past int's range.
  const uint32_t steps = static_cast<uint32_t>(h.row[row + 1] - h.row[row]) *
                         static_cast<uint32_t>(h.column[row][column + 1] - h.column[row][column]);
  return static_cast<float>(steps) * kScale;
}

int SkyGuide::Find(Vec3f x, Vec3f ng) const {
  return index_[Slot(x, ng)];
}

float SkyGuide::SampleCosine(Vec3f ng, float u, float v, Vec3f* wi) {
  *wi = CosineAbout(ng, u, v);
  return CosinePdf(ng, *wi);
}

float SkyGuide::CosinePdf(Vec3f ng, Vec3f wi) {
  return MaxF(Dot(wi, ng), 0.0f) * kInvPi;
}

float SkyGuide::Sample(int sky, Vec3f ng, float u, float v, Vec3f* wi) const {
  if (sky < 0) return SampleCosine(ng, u, v, wi);
  const float c = static_cast<float>(options_.cosine_share);
  if (u < c) {
    *wi = CosineAbout(ng, u / c, v);
    return Pdf(sky, ng, *wi);
  }
  const Histogram& h = histograms_[sky];
  const float uu = (u - c) / (1.0f - c) * 65535.0f, vv = v * 65535.0f;
  const int r = Interval<kRows>(h.row, uu);
  const float fu = MinF((uu - h.row[r]) / (h.row[r + 1] - h.row[r]), 0.99999994f);
  const int col = Interval<kColumns>(h.column[r], vv);
  const float fv =
      MinF((vv - h.column[r][col]) / (h.column[r][col + 1] - h.column[r][col]), 0.99999994f);
  const float z = -1.0f + 2.0f * (r + fu) / kRows;
  float sin_phi, cos_phi;
  SinCos2Pi((col + fv) / kColumns, &sin_phi, &cos_phi);
  const float rho = std::sqrt(MaxF(0.0f, 1.0f - z * z));
  *wi = {rho * cos_phi, z, rho * sin_phi};
  return c * CosinePdf(ng, *wi) + (1.0f - c) * Density(h, r, col);
}

float SkyGuide::Pdf(int sky, Vec3f ng, Vec3f wi) const {
  const float cosine = CosinePdf(ng, wi);
  if (sky < 0) return cosine;
  const float c = static_cast<float>(options_.cosine_share);
  const int bin = Bin(wi);
  return c * cosine + (1.0f - c) * Density(histograms_[sky], bin / kColumns, bin % kColumns);
}

}  // namespace codedvo::renderer
