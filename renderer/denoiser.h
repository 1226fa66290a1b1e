// Edge-avoiding A-Trous wavelet denoiser (Dammertz et al., "Edge-Avoiding A-Trous Wavelet
// Transform for fast Global Illumination Filtering", HPG 2010) with the variance-guided edge
// stopping of SVGF's spatial filter (Schied et al., "Spatiotemporal Variance-Guided Filtering",
// HPG 2017, section 4.4; no temporal part). Guides are first-hit features the integrator already
// has: albedo, shading normal and depth.
//
// The radiance is demodulated by the albedo, c = L / max(a, 1e-3) per channel, so that texture
// stays out of the filter and is multiplied back afterwards (SVGF section 4.1). Iteration i
// (i = 0 .. iterations-1) filters with the 5x5 B3-spline kernel h = (1, 4, 6, 4, 1) / 16 spread
// by 2^i pixels (Dammertz eq. 2):
//   c'_p = sum_q h(q) w(p, q) c_q / sum_q h(q) w(p, q),
//   w(p, q) = w_z w_n w_l (SVGF eq. 3):
//   w_z = exp(-|z_p - z_q| / (sigma_z |grad z_p . (p - q)| + eps_p))       (SVGF eq. 4)
//   w_n = max(0, n_p . n_q)^sigma_n                                        (SVGF eq. 5)
//   w_l = exp(-|l_p - l_q| / (sigma_l sqrt(g3x3(Var(l_p))) + eps))           (SVGF eq. 6)
// with l the luminance of c, z the planar depth, g3x3 a 3x3 Gaussian, eps_p = 1e-3 z_p (a
// relative floor) and eps = 1e-10. The luminance variance starts as the variance of the pixel
// mean of the samples (demodulated) and follows the filter as in SVGF eq. 7:
//   Var'(l_p) = sum_q h(q)^2 w(p, q)^2 Var(l_q) / (sum_q h(q) w(p, q))^2.
// Every pixel depends only on the previous iteration, so the output is the same for any thread
// count.
#pragma once

#include <vector>

#include "core/deep_layers.h"
#include "core/image.h"
#include "core/option_table.h"

namespace codedvo::renderer {

struct DenoiserOptions {
  int iterations = 5;            // A-Trous iterations (filter footprint 4 (2^iterations - 1) + 1).
  double sigma_depth = 1.0;      // sigma_z: tolerance of depth differences along the gradient.
  double sigma_normal = 8.0;     // sigma_n: exponent of the normal weight (SVGF: 128, see .cc).
  double sigma_luminance = 4.0;  // sigma_l: luminance tolerance, in noise standard deviations.

  // Throws codedvo::Error naming the first field out of range.
  void Check() const;
  // Every field: JSON keys (the field names), help and flags (--denoise-<field>).
  static OptionTable<DenoiserOptions> Table();
};

// First-hit features of one frame, averaged over each pixel's samples.
struct GuideBuffers {
  Image albedo;              // W x H x 3: base colour at the first hit (1 for misses and emitters).
  Image normal;              // W x H x 3: world shading normal at the first hit (not normalised).
  Image luminance_variance;  // W x H x 1: variance of the pixel mean's luminance.
};

// The denoised radiance of linear (W x H x 3), guided by depth_m (W x H x 1, 0 = miss) and
// guides. Throws codedvo::Error if the sizes differ.
Image Denoise(const Image& linear, const Image& depth_m, const GuideBuffers& guides,
              const DenoiserOptions& options, int threads);

// Rescales the deep samples' radiance so that each pixel flattens to denoised (SVGF leaves depth
// and coverage alone, and so does this): per channel, every sample of a pixel is scaled by
// denoised / noisy; where noisy is 0, sample k gets C_k = A_k denoised, which flattens to the
// pixel's layer shares alpha_k times denoised (core/deep_layers.h). layers must be W x H as the
// images are.
void RescaleLayers(const Image& noisy, const Image& denoised, DeepLayers* layers);

}  // namespace codedvo::renderer
