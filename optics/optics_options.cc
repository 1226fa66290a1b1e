// OpticsOptions: depth samples, the defocus phase Phi(d) = pi R^2 / lambda_ref (1/d - 1/d_f)
// (PhaseCam3D, Wu et al. 2019, eq. 2; the reference README), validation and strict JSON.
#include "optics/optics_options.h"

#include <algorithm>
#include <cmath>

#include "core/depth_layers.h"
#include "core/error.h"
#include "core/json_fields.h"
#include "core/limits.h"

namespace codedvo::optics {
namespace {

bool PositiveFinite(double value) {
  return std::isfinite(value) && value > 0;
}

void EnsurePositive(double value, const std::string& name, const std::string& unit) {
  Ensure(PositiveFinite(value), "optics option " + name + " must be a positive number of " + unit +
                                    ", got " + std::to_string(value));
}

}  // namespace

std::vector<double> OpticsOptions::DepthsM() const {
  if (!depths_m.empty()) return depths_m;
  return LinspaceDepthsM(depth_min_m, depth_max_m, depth_count);
}

double OpticsOptions::DefocusPhaseRad(double depth_m) const {
  const double radius_m = ApertureRadiusM();
  return M_PI * radius_m * radius_m / reference_wavelength_m *
         (1.0 / depth_m - 1.0 / focus_distance_m);
}

void OpticsOptions::Check() const {
  const char* channels[] = {"R", "G", "B"};
  for (int c = 0; c < 3; ++c) {
    EnsurePositive(wavelengths_m[c], std::string("wavelengths_m[") + channels[c] + "]", "metres");
  }
  EnsurePositive(reference_wavelength_m, "reference_wavelength_m", "metres");
  Ensure(std::isfinite(refractive_index) && refractive_index >= 1.0,
         "optics option refractive_index must be >= 1, got " + std::to_string(refractive_index));
  EnsurePositive(focal_length_m, "focal_length_m", "metres");
  EnsurePositive(f_number, "f_number", "(dimensionless)");
  EnsurePositive(focus_distance_m, "focus_distance_m", "metres");
  if (depths_m.empty()) {
    EnsurePositive(depth_min_m, "depth_min_m", "metres");
    EnsurePositive(depth_max_m, "depth_max_m", "metres");
    Ensure(depth_count >= 1 && depth_count <= kMaxDepthLayers,
           "optics option depth_count must be in [1, " + std::to_string(kMaxDepthLayers) +
               "], got " + std::to_string(depth_count));
    Ensure(depth_count == 1 || depth_max_m > depth_min_m,
           "optics option depth_max_m must be greater than depth_min_m");
  } else {
    CheckDepthSamples(depths_m, "optics option depths_m");
  }
  Ensure(pupil_samples >= 2 && pupil_samples <= kMaxFftSize,
         "optics option pupil_samples must be in [2, " + std::to_string(kMaxFftSize) + "], got " +
             std::to_string(pupil_samples));
  EnsurePositive(pupil_extent, "pupil_extent", "aperture radii");
  Ensure(kernel_size >= 1 && kernel_size % 2 == 1,
         "optics option kernel_size must be odd and >= 1, got " + std::to_string(kernel_size));
  for (int c = 0; c < 3; ++c) {
    const std::string name = std::string("grid_sizes[") + channels[c] + "]";
    Ensure(grid_sizes[c] >= pupil_samples,
           "optics option " + name + " (" + std::to_string(grid_sizes[c]) +
               ") must be >= pupil_samples (" + std::to_string(pupil_samples) + ")");
    Ensure(grid_sizes[c] >= kernel_size,
           "optics option " + name + " (" + std::to_string(grid_sizes[c]) +
               ") must be >= kernel_size (" + std::to_string(kernel_size) + ")");
    Ensure(grid_sizes[c] <= kMaxFftSize, "optics option " + name + " (" +
                                             std::to_string(grid_sizes[c]) +
                                             ") must be <= " + std::to_string(kMaxFftSize));
  }
}

OptionTable<OpticsOptions> OpticsOptions::Table() {
  using O = OpticsOptions;
  OptionTable<O> t;
  t.Add("wavelengths_m", &O::wavelengths_m, "wavelengths of R, G, B, nanometres",
        {"wavelengths-nm", 1e-9});
  t.Add("reference_wavelength_m", &O::reference_wavelength_m,
        "wavelength at which the defocus phase is defined, nanometres",
        {"reference-wavelength-nm", 1e-9});
  t.Add("refractive_index", &O::refractive_index, "refractive index of the mask material");
  t.Add("focal_length_m", &O::focal_length_m, "lens focal length f, millimetres",
        {"focal-length-mm", 1e-3});
  t.Add("f_number", &O::f_number, "f-number N; aperture radius = f / (2 N)");
  t.Add("focus_distance_m", &O::focus_distance_m, "distance the lens is focused at, metres");
  t.Add("depth_min_m", &O::depth_min_m, "nearest depth sample, metres");
  t.Add("depth_max_m", &O::depth_max_m, "farthest depth sample, metres");
  t.Add("depth_count", &O::depth_count,
        "number of depth samples, linspace(min, max, count), 1..1024");
  t.Add("depths_m", &O::depths_m,
        "explicit, increasing depth samples in metres (overrides min/max/count)");
  t.Add("grid_sizes", &O::grid_sizes,
        "FFT grid per channel R G B, samples (pupil zero-padded to it), <= 4096");
  t.Add("pupil_samples", &O::pupil_samples, "pupil grid samples per side, N, 2..4096");
  t.Add("pupil_extent", &O::pupil_extent, "pupil grid half-width, aperture radii");
  t.Add("kernel_size", &O::kernel_size, "PSF kernel side after centre crop, odd, pixels");
  return t;
}

OpticsOptions OpticsOptions::FromJson(const nlohmann::json& object, const std::string& context) {
  OpticsOptions options;
  Table().ReadJson(object, context, &options);
  try {
    options.Check();
  } catch (const Error& e) {
    throw Error(context + ": " + e.what());
  }
  return options;
}

nlohmann::json OpticsOptions::ToJson() const {
  return Table().ToJson(*this);
}

}  // namespace codedvo::optics
