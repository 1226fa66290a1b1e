// The depth layers of a PSF bank, shared by the renderer (layers/) and the optics (coding):
// the depth samples and the rule that assigns a depth to one of them. One implementation, so a
// pixel lands in the same layer whichever stage assigns it.
// - Samples: numpy.linspace(min, max, count) as CodedVO's generator builds them
//   (sample i = i * step + min, the last one exactly max).
// - Assignment: defocus is linear in inverse depth (PhaseCam3D, Wu et al. 2019, eq. 2), so a
//   depth goes to the sample nearest in 1/d. The boundary between samples j and j + 1 is the
//   midpoint of their inverse depths; a depth exactly on it goes to the NEARER sample j.
//   Depths beyond either end go to that end, never dropped.
#pragma once

#include <string>
#include <vector>

namespace codedvo {

// numpy.linspace(min_m, max_m, count). Throws codedvo::Error unless 0 < min_m <= max_m and
// 1 <= count <= kMaxDepthLayers (core/limits.h; min_m == max_m only with count == 1).
std::vector<double> LinspaceDepthsM(double min_m, double max_m, int count);

// Throws codedvo::Error unless depths_m is non-empty, at most kMaxDepthLayers long (core/limits.h),
// finite, positive and strictly increasing.
// The message starts with name (the field, e.g. "optics option depths_m" or "<file>:
// layer_depths_m") and names the entry: "<name>[2] is -1, not a positive ...".
void CheckDepthSamples(const std::vector<double>& depths_m, const std::string& name);

// Index of the sample of depths_m (strictly increasing) nearest to depth_m in inverse depth,
// ties to the nearer sample. depth_m must be finite and positive (callers handle invalid
// depth); depths beyond either end map to that end.
int NearestLayerInInverseDepth(double depth_m, const std::vector<double>& depths_m);

// NearestLayerInInverseDepth for many depths against one set of samples: the boundaries are
// computed once (the same expressions, so the same answers) instead of per call.
class InverseDepthLayers {
 public:
  // depths_m: strictly increasing (the caller checks it, e.g. with CheckDepthSamples).
  explicit InverseDepthLayers(const std::vector<double>& depths_m);

  // As NearestLayerInInverseDepth(depth_m, depths_m).
  int Nearest(double depth_m) const;

 private:
  static constexpr int kCountedBoundaries = 64;  // Up to this many: counted, not searched.
  std::vector<double> boundaries_;               // Inverse depth between samples j and j + 1.
};

}  // namespace codedvo
