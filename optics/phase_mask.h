// Pupil-plane maps of the coded camera: the phase mask's height map (metres) and the aperture
// transmission A, both sampled on the PhaseCam3D pupil grid x_i = linspace(-e, e, N)[i] in
// aperture radii (e = pupil_extent, N = pupil_samples), row-major with row = pupil y and
// column = pupil x (numpy.meshgrid(x0, x0) order, as PhaseCam3D's gen_OOFphase).
// The default aperture is the disc r = sqrt(x^2 + y^2) <= 1 (PhaseCam3D's aperture_idx).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace codedvo::optics {

// A square map on the pupil grid.
struct PupilMap {
  int size = 0;                                          // N samples per side.
  std::vector<double> values;                            // N * N values, row-major.
  nlohmann::json provenance = nlohmann::json::object();  // Where the values came from.

  double At(int row, int column) const { return values[static_cast<size_t>(row) * size + column]; }
};

// A whitespace-separated numeric matrix read from a text file.
struct TextMatrix {
  int rows = 0;                // Non-empty lines.
  int columns = 0;             // Numbers per line (every line has the same count).
  std::vector<double> values;  // rows * columns values, row-major.
};

// Reads a text matrix: one row per non-empty line, numbers separated by spaces or tabs ('#'
// starts a comment). Throws naming the file and line for a missing file, a value that is not a
// number, a non-finite value, rows of different lengths, or an empty file.
TextMatrix ReadTextMatrix(const std::filesystem::path& path);

// The pupil coordinates linspace(-extent, extent, samples), aperture radii.
std::vector<double> PupilCoordinates(int samples, double extent);

// Height map of a phase mask in metres (N x N text file, see ReadTextMatrix). Throws naming the
// file unless it is pupil_samples x pupil_samples.
PupilMap ReadHeightMap(const std::filesystem::path& path, int pupil_samples);

// A flat mask (all heights 0): the clear-aperture camera.
PupilMap FlatHeightMap(int pupil_samples);

// The circular aperture: 1 where r <= 1 (with 1e-9 tolerance for the rounding of linspace, so
// that rim samples such as (0, -1.1 + 0.1) count as inside), 0 elsewhere.
PupilMap CircularAperture(int pupil_samples, double pupil_extent);

// An aperture transmission map from an N x N text file of values in [0, 1] (usually 0/1).
// Throws naming the file for a wrong size, values outside [0, 1] or an all-zero aperture.
PupilMap ReadAperture(const std::filesystem::path& path, int pupil_samples);

}  // namespace codedvo::optics
