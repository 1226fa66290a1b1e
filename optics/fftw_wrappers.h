// RAII wrappers over single-precision FFTW (fftw3f) for the optics .cc files. PRIVATE to the
// optics library: fftw3.h is linked privately, so no public optics header includes this file.
// Plans are created once (FFTW's planner is not thread-safe, so creation is serialised here) and
// executed with FFTW's new-array API, which is thread-safe, on per-thread buffers that
// fftwf_malloc aligns exactly as the planning buffers were.
#pragma once

#include <fftw3.h>

#include <complex>
#include <cstddef>
#include <memory>

namespace codedvo::optics {

struct FftwFree {
  void operator()(void* p) const { fftwf_free(p); }
};

// An fftwf_malloc'd array of count values of T (float or fftwf_complex), zero-initialised.
template <typename T>
class FftwArray {
 public:
  FftwArray() = default;
  explicit FftwArray(size_t count);
  T* data() const { return data_.get(); }
  size_t size() const { return count_; }

 private:
  std::unique_ptr<T, FftwFree> data_;
  size_t count_ = 0;
};

using FftwReal = FftwArray<float>;
using FftwComplex = FftwArray<fftwf_complex>;

struct FftwPlanDestroy {
  void operator()(fftwf_plan_s* p) const;
};
using FftwPlanHandle = std::unique_ptr<fftwf_plan_s, FftwPlanDestroy>;

// A pair of n x n real-to-complex / complex-to-real plans (unnormalised: inverse(forward(x)) is
// n^2 x). Spectra have n x (n / 2 + 1) values.
class FftwPlan2d {
 public:
  // measure: FFTW_MEASURE (slower to create, faster to run) instead of FFTW_ESTIMATE.
  FftwPlan2d(int n, bool measure);
  int n() const { return n_; }
  int SpectrumSize() const { return n_ * (n_ / 2 + 1); }
  // in: n*n floats, out: SpectrumSize() values; both fftwf_malloc'd, distinct.
  void Forward(float* in, fftwf_complex* out) const;
  // in is destroyed (FFTW c2r semantics); out: n*n floats.
  void Inverse(fftwf_complex* in, float* out) const;

 private:
  int n_;
  FftwPlanHandle forward_;
  FftwPlanHandle inverse_;
};

}  // namespace codedvo::optics
