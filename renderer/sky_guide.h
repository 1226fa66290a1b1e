// Sky guide: where the environment is visible from the scene's surfaces, so that next-event
// rays to the sky go through a room's windows instead of into its walls (a learnt, automatic
// stand-in for the portals of Bitterli et al., "Portal-Masked Environment Map Sampling", EGSR
// 2015, with the directional histograms of path guiding: Vorba et al., SIGGRAPH 2014).
//
// Built once per scene. Points drawn uniformly over the surface area, on both sides of each
// triangle, trace cosine-weighted rays; those that escape are counted into a directional
// histogram of the point's grid cell and normal class (the dominant axis of the side's normal,
// so that the inside and the outside face of a wall keep apart). Its bins split the sphere into
// equal solid angles (rows of equal z = cos theta about +y, columns of equal phi), so its density
//   p_sky(w) = P(bin(w)) n_bins / (4 pi)
// is proportional to cos x visibility, which the sky's contribution follows at those points.
//
// The integrator draws the sky's next-event rays from the one-sample mixture
//   p(w) = c cos(w, n_g) / pi + (1 - c) p_sky(w),
// whose defensive share c of cosine sampling (Hesterberg 1995) keeps the estimator unbiased and
// bounded where the histogram is sparse or wrong; MIS against BSDF sampling uses that p(w)
// (Veach 1997, eq. 9.13). Bins are drawn by inverting the row and column CDFs with the sampler's
// (u, v), a monotone map that keeps the low-discrepancy points stratified.
//
// Where the training traced many rays and few escaped (deep inside a room, behind a wall) the
// sky's next-event ray would almost always be blocked: there the integrator traces none, and
// the BSDF rays that escape take the whole weight of the sky (still unbiased; MIS with one
// strategy). Where the training saw too few rays to tell, the cosine alone is sampled.
#pragma once

#include <cstdint>
#include <vector>

#include "core/option_table.h"
#include "scenes/vec.h"

namespace codedvo::scenes {
struct Scene;
}

namespace codedvo::renderer {

class RayCaster;

struct SkyGuideOptions {
  int cells = 12;             // Grid cells along the scene bounds' longest axis.
  int points = 65536;         // Surface points traced, each on both sides.
  int rays_per_point = 16;    // Cosine rays per point and side.
  int min_escapes = 16;       // Escapes a (cell, class) needs for a histogram.
  int min_rays = 512;         // Rays that, with fewer escapes, mean "no sky here": no NEE ray.
  double cosine_share = 0.1;  // Defensive share c of cosine sampling in the mixture.

  // Throws codedvo::Error naming the first field out of range.
  void Check() const;
  // Every field: JSON keys (the field names), help and flags (--sky-guide-<field>).
  static OptionTable<SkyGuideOptions> Table();
};

class SkyGuide {
 public:
  static constexpr int kCosine = -1;  // Find: too few training rays here, cosine sampling.
  static constexpr int kNoSky = -2;   // Find: the sky is (almost) never visible, no NEE ray.

  // Traces the training rays of scene through caster (the tracer's own) on threads threads
  // (<= 0: all); the guide does not depend on the thread count.
  SkyGuide(const scenes::Scene& scene, const RayCaster& caster, const SkyGuideOptions& options,
           int threads);

  // The histogram for the point x with unit geometric normal ng (on the side the path is on):
  // an id >= 0 for Sample and Pdf, kCosine or kNoSky.
  int Find(scenes::Vec3f x, scenes::Vec3f ng) const;
  // Draws a direction from the mixture p(w) of histogram sky (from Find, not kNoSky) about ng
  // with (u, v) in [0, 1)^2; returns p(wi). wi may lie below the surface (then p(wi) is the
  // guide's share alone, and the caller's integrand is 0).
  float Sample(int sky, scenes::Vec3f ng, float u, float v, scenes::Vec3f* wi) const;
  // The mixture density p(wi) of Sample.
  float Pdf(int sky, scenes::Vec3f ng, scenes::Vec3f wi) const;
  // kCosine's sampling, which a tracer without a guide uses too: wi cosine-weighted about ng
  // from (u, v) in [0, 1)^2; returns its density, max(cos(wi, ng), 0) / pi (CosinePdf).
  static float SampleCosine(scenes::Vec3f ng, float u, float v, scenes::Vec3f* wi);
  static float CosinePdf(scenes::Vec3f ng, scenes::Vec3f wi);

  // Histograms kept, (cell, class) slots without sky, and training rays traced (run records).
  int histograms() const { return static_cast<int>(histograms_.size()); }
  int no_sky_slots() const;
  uint64_t training_rays() const { return training_rays_; }

  // Bin rows of equal z about +y and columns of equal phi.
  static constexpr int kRows = 8, kColumns = 16, kBins = kRows * kColumns;
  // The bin of unit direction w (public for its test: phi binned without atan2).
  static int Bin(scenes::Vec3f w);

 private:
  // One histogram as CDFs in units of 1/65535: the row CDF and each row's column CDF, from 0 to
  // 65535. P(bin) is the product of the two steps, so Sample and Pdf agree exactly. A 320-byte
  // block each (the Godot room's 610 fit in L2).
  struct alignas(64) Histogram {
    uint16_t row[kRows + 1];
    uint16_t column[kRows][kColumns + 1];
  };

  int Slot(scenes::Vec3f x, scenes::Vec3f n) const;  // Grid cell and normal class.
  void Build(const std::vector<uint32_t>& escapes, const std::vector<uint32_t>& escaped,
             const std::vector<uint32_t>& traced);
  float Density(const Histogram& h, int row, int column) const;

  SkyGuideOptions options_;
  scenes::Vec3f lower_;
  float inv_cell_ = 0.0f;
  int nx_ = 1, ny_ = 1, nz_ = 1;
  std::vector<int32_t> index_;  // Per (cell, class) slot: histogram id, kCosine or kNoSky.
  std::vector<Histogram> histograms_;
  uint64_t training_rays_ = 0;
};

}  // namespace codedvo::renderer
