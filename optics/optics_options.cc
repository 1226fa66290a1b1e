// OpticsOptions: depth samples, the defocus phase Phi(d) = pi R^2 / lambda_ref (1/d - 1/d_f)
// (PhaseCam3D, Wu et al. 2019, eq. 2; the reference README), validation and strict JSON.
#include "optics/optics_options.h"

#include <algorithm>
#include <cmath>

#include "core/depth_layers.h"
#include "core/error.h"
#include "core/json_fields.h"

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
    Ensure(depth_count >= 1,
           "optics option depth_count must be >= 1, got " + std::to_string(depth_count));
    Ensure(depth_count == 1 || depth_max_m > depth_min_m,
           "optics option depth_max_m must be greater than depth_min_m");
  } else {
    for (size_t i = 0; i < depths_m.size(); ++i) {
      EnsurePositive(depths_m[i], "depths_m[" + std::to_string(i) + "]", "metres");
      Ensure(
          i == 0 || depths_m[i] > depths_m[i - 1],
          "optics option depths_m must be strictly increasing (entry " + std::to_string(i) + ")");
    }
  }
  Ensure(pupil_samples >= 2,
         "optics option pupil_samples must be >= 2, got " + std::to_string(pupil_samples));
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
  }
}

OpticsOptions OpticsOptions::FromJson(const nlohmann::json& object, const std::string& context) {
  OpticsOptions options;
  JsonFields fields(object, context);
  fields.Get("wavelengths_m", &options.wavelengths_m);
  fields.Get("reference_wavelength_m", &options.reference_wavelength_m);
  fields.Get("refractive_index", &options.refractive_index);
  fields.Get("focal_length_m", &options.focal_length_m);
  fields.Get("f_number", &options.f_number);
  fields.Get("focus_distance_m", &options.focus_distance_m);
  fields.Get("depth_min_m", &options.depth_min_m);
  fields.Get("depth_max_m", &options.depth_max_m);
  fields.Get("depth_count", &options.depth_count);
  fields.Get("depths_m", &options.depths_m);
  fields.Get("grid_sizes", &options.grid_sizes);
  fields.Get("pupil_samples", &options.pupil_samples);
  fields.Get("pupil_extent", &options.pupil_extent);
  fields.Get("kernel_size", &options.kernel_size);
  fields.Finish();
  try {
    options.Check();
  } catch (const Error& e) {
    throw Error(context + ": " + e.what());
  }
  return options;
}

nlohmann::json OpticsOptions::ToJson() const {
  return {{"wavelengths_m", wavelengths_m},
          {"reference_wavelength_m", reference_wavelength_m},
          {"refractive_index", refractive_index},
          {"focal_length_m", focal_length_m},
          {"f_number", f_number},
          {"focus_distance_m", focus_distance_m},
          {"depth_min_m", depth_min_m},
          {"depth_max_m", depth_max_m},
          {"depth_count", depth_count},
          {"depths_m", depths_m},
          {"grid_sizes", grid_sizes},
          {"pupil_samples", pupil_samples},
          {"pupil_extent", pupil_extent},
          {"kernel_size", kernel_size}};
}

}  // namespace codedvo::optics
