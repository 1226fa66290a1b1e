// Physical parameters of the coded camera (PhaseCam3D / CodedVO defaults). All lengths in
// metres. The aperture radius is R = f / (2 N); the defocus phase at the pupil rim is
//   Phi(d) = pi R^2 / lambda_ref * (1/d - 1/d_f)            (PhaseCam3D, Wu et al. 2019, eq. 2)
// and the depth samples are linspace(depth_min_m, depth_max_m, depth_count) unless depths_m
// lists them.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/option_table.h"

namespace codedvo::optics {

struct OpticsOptions {
  // Wavelengths of the R, G, B channels (the renderer's radiance channels too).
  std::array<double, 3> wavelengths_m = {610e-9, 530e-9, 470e-9};
  // Wavelength at which the defocus phase Phi is defined.
  double reference_wavelength_m = 530e-9;
  // Refractive index of the phase-mask material.
  double refractive_index = 1.5;
  // Lens focal length f.
  double focal_length_m = 0.050;
  // f-number N; the aperture radius is f / (2 N).
  double f_number = 17.0;
  // Distance the lens is focused at, d_f.
  double focus_distance_m = 0.85;
  // Nearest depth sample.
  double depth_min_m = 0.5;
  // Farthest depth sample.
  double depth_max_m = 6.0;
  // Number of depth samples (layers of the PSF bank).
  int depth_count = 27;
  // Explicit, strictly increasing depth samples; when non-empty it overrides min/max/count.
  std::vector<double> depths_m;
  // FFT grid size per channel (R, G, B): the pupil is zero-padded to this many samples.
  std::array<int, 3> grid_sizes = {31, 27, 23};
  // Samples across the pupil grid (height map and aperture are pupil_samples^2).
  int pupil_samples = 23;
  // The pupil grid spans [-pupil_extent, pupil_extent] aperture radii.
  double pupil_extent = 1.1;
  // Side of the centre crop of each PSF (odd).
  int kernel_size = 23;

  // R = f / (2 N), metres.
  double ApertureRadiusM() const { return focal_length_m / (2.0 * f_number); }
  // The depth samples in metres, strictly increasing.
  std::vector<double> DepthsM() const;
  // Phi(d) in radians at the pupil rim, at the reference wavelength.
  double DefocusPhaseRad(double depth_m) const;
  // Throws codedvo::Error saying which field is wrong and why.
  void Check() const;
  // Reads the fields from a JSON object (keys as the field names); unknown keys are errors that
  // name the key and context. Missing keys keep their defaults. Calls Check().
  static OpticsOptions FromJson(const nlohmann::json& object, const std::string& context);
  // All fields, as FromJson reads them.
  nlohmann::json ToJson() const;
  // The one binding of every field: JSON key, help, CLI flag and its unit (the CLI shows
  // wavelengths in nanometres and the focal length in millimetres).
  static OptionTable<OpticsOptions> Table();
};

}  // namespace codedvo::optics
