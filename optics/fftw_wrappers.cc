#include "optics/fftw_wrappers.h"

#include <cstring>
#include <mutex>
#include <new>

#include "core/error.h"

namespace codedvo::optics {
namespace {

// FFTW's planner keeps process-wide state and is not thread-safe; this lock is the one piece of
// shared state here and exists only because FFTW's own planner is global.
std::mutex& PlannerMutex() {
  static std::mutex mutex;
  return mutex;
}

}  // namespace

template <typename T>
FftwArray<T>::FftwArray(size_t count) : count_(count) {
  void* p = fftwf_malloc(sizeof(T) * (count ? count : 1));
  if (!p) throw std::bad_alloc();
  std::memset(p, 0, sizeof(T) * (count ? count : 1));
  data_.reset(static_cast<T*>(p));
}

template class FftwArray<float>;
template class FftwArray<fftwf_complex>;

void FftwPlanDestroy::operator()(fftwf_plan_s* p) const {
  std::lock_guard<std::mutex> lock(PlannerMutex());
  fftwf_destroy_plan(p);
}

FftwPlan2d::FftwPlan2d(int n, bool measure) : n_(n) {
  FftwReal real(static_cast<size_t>(n) * n);
  FftwComplex spectrum(static_cast<size_t>(SpectrumSize()));
  const unsigned flags = measure ? FFTW_MEASURE : FFTW_ESTIMATE;
  std::lock_guard<std::mutex> lock(PlannerMutex());
  forward_.reset(fftwf_plan_dft_r2c_2d(n, n, real.data(), spectrum.data(), flags));
  inverse_.reset(fftwf_plan_dft_c2r_2d(n, n, spectrum.data(), real.data(), flags));
  Ensure(forward_ && inverse_,
         "FFTW could not plan a " + std::to_string(n) + "x" + std::to_string(n) + " transform");
}

void FftwPlan2d::Forward(float* in, fftwf_complex* out) const {
  fftwf_execute_dft_r2c(forward_.get(), in, out);
}

void FftwPlan2d::Inverse(fftwf_complex* in, float* out) const {
  fftwf_execute_dft_c2r(inverse_.get(), in, out);
}

}  // namespace codedvo::optics
