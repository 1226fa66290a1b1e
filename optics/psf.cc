// Fourier-optics PSFs with FFTW (double precision): see psf.h for the equations.
#include "optics/psf.h"

#include <fftw3.h>

#include <cmath>
#include <complex>
#include <memory>
#include <mutex>

#include "core/error.h"

namespace codedvo::optics {
namespace {

// FFTW's double-precision planner (libfftw3, separate from fftw3f's) is not thread-safe; only
// fftw_execute is. This lock serialises plan creation and destruction within this library.
std::mutex& PlannerMutex() {
  static std::mutex mutex;
  return mutex;
}

struct FftwDoubleFree {
  void operator()(fftw_complex* data) const { fftw_free(data); }
};

struct FftwDoublePlanDestroy {
  void operator()(fftw_plan_s* plan) const {
    std::lock_guard<std::mutex> lock(PlannerMutex());
    fftw_destroy_plan(plan);
  }
};

// An in-place forward 2-D FFT of a size x size complex buffer, owning buffer and plan.
class Fft2d {
 public:
  explicit Fft2d(int size) : size_(size) {
    const size_t count = static_cast<size_t>(size) * size;
    data_.reset(static_cast<fftw_complex*>(fftw_malloc(sizeof(fftw_complex) * count)));
    Ensure(data_ != nullptr, "out of memory for a " + std::to_string(size) + "^2 FFT");
    std::lock_guard<std::mutex> lock(PlannerMutex());
    plan_.reset(
        fftw_plan_dft_2d(size, size, data_.get(), data_.get(), FFTW_FORWARD, FFTW_ESTIMATE));
    Ensure(plan_ != nullptr, "FFTW could not plan a " + std::to_string(size) + "^2 FFT");
  }

  std::complex<double>* data() { return reinterpret_cast<std::complex<double>*>(data_.get()); }
  int size() const { return size_; }
  void Execute() { fftw_execute(plan_.get()); }

 private:
  int size_;
  std::unique_ptr<fftw_complex, FftwDoubleFree> data_;
  std::unique_ptr<fftw_plan_s, FftwDoublePlanDestroy> plan_;
};

double SumOfSquares(const PupilMap& aperture) {
  double sum = 0;
  for (double a : aperture.values)
    sum += a * a;
  return sum;
}

// Fills fft's buffer with the zero-padded pupil, transforms it and returns the centred,
// normalised intensity.
std::vector<double> PsfWith(Fft2d& fft, const PupilMap& aperture,
                            const std::vector<double>& phase_rad, double aperture_energy) {
  const int grid = fft.size();
  const int n = aperture.size;
  const int offset = (grid - n) / 2;
  std::complex<double>* data = fft.data();
  std::fill(data, data + static_cast<size_t>(grid) * grid, std::complex<double>(0.0, 0.0));
  for (int row = 0; row < n; ++row) {
    for (int column = 0; column < n; ++column) {
      const size_t i = static_cast<size_t>(row) * n + column;
      data[static_cast<size_t>(row + offset) * grid + column + offset] =
          std::polar(aperture.values[i], phase_rad[i]);
    }
  }
  fft.Execute();
  // fftshift: output index k holds frequency (k - grid/2) mod grid.
  const double norm = 1.0 / (static_cast<double>(grid) * grid * aperture_energy);
  const int shift = grid / 2;
  std::vector<double> psf(static_cast<size_t>(grid) * grid);
  for (int row = 0; row < grid; ++row) {
    const int source_row = (row - shift + grid) % grid;
    for (int column = 0; column < grid; ++column) {
      const int source_column = (column - shift + grid) % grid;
      psf[static_cast<size_t>(row) * grid + column] =
          std::norm(data[static_cast<size_t>(source_row) * grid + source_column]) * norm;
    }
  }
  return psf;
}

void EnsurePupilInputs(const PupilMap& aperture, const std::vector<double>& phase_rad,
                       int grid_size) {
  Ensure(aperture.size >= 1 &&
             aperture.values.size() == static_cast<size_t>(aperture.size) * aperture.size,
         "PSF: aperture map is not square");
  Ensure(phase_rad.size() == aperture.values.size(),
         "PSF: phase map has " + std::to_string(phase_rad.size()) + " samples, aperture has " +
             std::to_string(aperture.values.size()));
  Ensure(grid_size >= aperture.size, "PSF: FFT grid " + std::to_string(grid_size) +
                                         " is smaller than the pupil (" +
                                         std::to_string(aperture.size) + ")");
}

}  // namespace

std::vector<double> PupilPhaseRad(const PupilMap& height_m, double wavelength_m,
                                  double refractive_index, double defocus_rad,
                                  double reference_wavelength_m, double pupil_extent) {
  const int n = height_m.size;
  const std::vector<double> x = PupilCoordinates(n, pupil_extent);
  const double mask_scale = 2.0 * M_PI / wavelength_m * (refractive_index - 1.0);
  const double defocus_scale = defocus_rad * reference_wavelength_m / wavelength_m;
  std::vector<double> phase(static_cast<size_t>(n) * n);
  for (int row = 0; row < n; ++row) {
    for (int column = 0; column < n; ++column) {
      const size_t i = static_cast<size_t>(row) * n + column;
      const double r2 = x[column] * x[column] + x[row] * x[row];
      phase[i] = mask_scale * height_m.values[i] + defocus_scale * r2;
    }
  }
  return phase;
}

std::vector<double> ComputePsf(const PupilMap& aperture, const std::vector<double>& phase_rad,
                               int grid_size) {
  EnsurePupilInputs(aperture, phase_rad, grid_size);
  const double energy = SumOfSquares(aperture);
  Ensure(energy > 0, "PSF: the aperture is zero everywhere");
  Fft2d fft(grid_size);
  return PsfWith(fft, aperture, phase_rad, energy);
}

std::vector<double> CenterCrop(const std::vector<double>& map, int grid_size, int kernel_size) {
  Ensure(kernel_size <= grid_size, "PSF: crop " + std::to_string(kernel_size) +
                                       " is larger than the grid " + std::to_string(grid_size));
  const int start = grid_size / 2 - kernel_size / 2;
  std::vector<double> crop(static_cast<size_t>(kernel_size) * kernel_size);
  for (int row = 0; row < kernel_size; ++row) {
    for (int column = 0; column < kernel_size; ++column) {
      crop[static_cast<size_t>(row) * kernel_size + column] =
          map[static_cast<size_t>(row + start) * grid_size + column + start];
    }
  }
  return crop;
}

std::vector<double> ComputeChannelPsf(const PupilMap& height_m, const PupilMap& aperture,
                                      const OpticsOptions& options, double depth_m, int channel) {
  Ensure(channel >= 0 && channel < 3, "PSF: channel must be 0, 1 or 2");
  const std::vector<double> phase = PupilPhaseRad(
      height_m, options.wavelengths_m[channel], options.refractive_index,
      options.DefocusPhaseRad(depth_m), options.reference_wavelength_m, options.pupil_extent);
  return CenterCrop(ComputePsf(aperture, phase, options.grid_sizes[channel]),
                    options.grid_sizes[channel], options.kernel_size);
}

PsfBank ComputePsfBank(const PupilMap& height_m, const PupilMap& aperture,
                       const OpticsOptions& options) {
  options.Check();
  const int n = options.pupil_samples;
  Ensure(height_m.size == n, "PSF: height map is " + std::to_string(height_m.size) + " x " +
                                 std::to_string(height_m.size) + ", pupil_samples is " +
                                 std::to_string(n));
  Ensure(aperture.size == n, "PSF: aperture is " + std::to_string(aperture.size) + " x " +
                                 std::to_string(aperture.size) + ", pupil_samples is " +
                                 std::to_string(n));
  const double energy = SumOfSquares(aperture);
  Ensure(energy > 0, "PSF: the aperture is zero everywhere");

  PsfBank bank;
  bank.depths_m = options.DepthsM();
  bank.kernel_size = options.kernel_size;
  bank.wavelengths_m = options.wavelengths_m;
  bank.parameters = {{"optics", options.ToJson()},
                     {"mask", height_m.provenance},
                     {"aperture", aperture.provenance},
                     {"model", "PhaseCam3D gen_PSFs discretisation"}};
  const int k = options.kernel_size;
  bank.values.assign(bank.depths_m.size() * k * k * 3, 0.0f);
  for (int c = 0; c < 3; ++c) {
    const int grid = options.grid_sizes[c];
    Fft2d fft(grid);
    for (size_t d = 0; d < bank.depths_m.size(); ++d) {
      const std::vector<double> phase =
          PupilPhaseRad(height_m, options.wavelengths_m[c], options.refractive_index,
                        options.DefocusPhaseRad(bank.depths_m[d]), options.reference_wavelength_m,
                        options.pupil_extent);
      const std::vector<double> kernel = CenterCrop(PsfWith(fft, aperture, phase, energy), grid, k);
      for (size_t i = 0; i < kernel.size(); ++i) {
        bank.values[(d * k * k + i) * 3 + c] = static_cast<float>(kernel[i]);
      }
    }
  }
  bank.Check("computed PSF bank");
  return bank;
}

}  // namespace codedvo::optics
