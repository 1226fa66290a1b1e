// Pupil-plane maps: text height maps and apertures, the PhaseCam3D circular aperture.
#include "optics/phase_mask.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace codedvo::optics {
namespace {

// Parses one line's numbers; throws naming path and line_number on a bad token.
std::vector<double> ParseLine(const std::string& line, const std::filesystem::path& path,
                              int line_number) {
  std::vector<double> numbers;
  std::istringstream tokens(line);
  std::string token;
  while (tokens >> token) {
    char* end = nullptr;
    const double value = std::strtod(token.c_str(), &end);
    if (end == token.c_str() || *end != '\0') {
      ThrowFileError(path,
                     "line " + std::to_string(line_number) + ": '" + token + "' is not a number");
    }
    if (!std::isfinite(value)) {
      ThrowFileError(
          path, "line " + std::to_string(line_number) + ": value '" + token + "' is not finite");
    }
    numbers.push_back(value);
  }
  return numbers;
}

void EnsureSquare(const TextMatrix& matrix, int samples, const std::filesystem::path& path,
                  const std::string& what) {
  if (matrix.rows != samples || matrix.columns != samples) {
    ThrowFileError(path, what + " is " + std::to_string(matrix.rows) + " x " +
                             std::to_string(matrix.columns) + ", expected " +
                             std::to_string(samples) + " x " + std::to_string(samples) +
                             " (pupil_samples)");
  }
}

}  // namespace

TextMatrix ReadTextMatrix(const std::filesystem::path& path) {
  if (!std::filesystem::is_regular_file(path)) ThrowFileError(path, "file not found");
  std::ifstream in(path);
  if (!in) ThrowFileError(path, "cannot open file");
  TextMatrix matrix;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    const size_t comment = line.find('#');
    if (comment != std::string::npos) line.resize(comment);
    std::vector<double> numbers = ParseLine(line, path, line_number);
    if (numbers.empty()) continue;
    if (matrix.rows == 0) matrix.columns = static_cast<int>(numbers.size());
    if (static_cast<int>(numbers.size()) != matrix.columns) {
      ThrowFileError(path, "line " + std::to_string(line_number) + " has " +
                               std::to_string(numbers.size()) + " values, earlier rows have " +
                               std::to_string(matrix.columns) + " (ragged rows)");
    }
    matrix.values.insert(matrix.values.end(), numbers.begin(), numbers.end());
    ++matrix.rows;
  }
  if (in.bad()) ThrowFileError(path, "read error");
  if (matrix.rows == 0) ThrowFileError(path, "no numbers in file");
  return matrix;
}

std::vector<double> PupilCoordinates(int samples, double extent) {
  // numpy.linspace(-extent, extent, samples): i * step + start, last sample exactly extent.
  std::vector<double> x(samples);
  const double step = samples > 1 ? 2.0 * extent / (samples - 1) : 0.0;
  for (int i = 0; i < samples; ++i)
    x[i] = i * step - extent;
  if (samples > 1) x.back() = extent;
  return x;
}

PupilMap ReadHeightMap(const std::filesystem::path& path, int pupil_samples) {
  const TextMatrix matrix = ReadTextMatrix(path);
  EnsureSquare(matrix, pupil_samples, path, "height map");
  PupilMap map;
  map.size = pupil_samples;
  map.values = matrix.values;
  map.provenance = {{"source", "height_map"}, {"file", path.string()}};
  return map;
}

PupilMap FlatHeightMap(int pupil_samples) {
  PupilMap map;
  map.size = pupil_samples;
  map.values.assign(static_cast<size_t>(pupil_samples) * pupil_samples, 0.0);
  map.provenance = {{"source", "flat"}};
  return map;
}

PupilMap CircularAperture(int pupil_samples, double pupil_extent) {
  const std::vector<double> x = PupilCoordinates(pupil_samples, pupil_extent);
  PupilMap map;
  map.size = pupil_samples;
  map.values.resize(static_cast<size_t>(pupil_samples) * pupil_samples);
  for (int row = 0; row < pupil_samples; ++row) {
    for (int column = 0; column < pupil_samples; ++column) {
      const double r = std::hypot(x[column], x[row]);
      map.values[static_cast<size_t>(row) * pupil_samples + column] = r <= 1.0 + 1e-9 ? 1.0 : 0.0;
    }
  }
  map.provenance = {{"source", "circular"}, {"pupil_extent", pupil_extent}};
  return map;
}

PupilMap ReadAperture(const std::filesystem::path& path, int pupil_samples) {
  const TextMatrix matrix = ReadTextMatrix(path);
  EnsureSquare(matrix, pupil_samples, path, "aperture");
  double total = 0;
  for (double v : matrix.values) {
    if (v < 0.0 || v > 1.0) {
      ThrowFileError(path, "aperture values must lie in [0, 1], found " + std::to_string(v));
    }
    total += v;
  }
  if (total <= 0) ThrowFileError(path, "aperture is zero everywhere (no light passes)");
  PupilMap map;
  map.size = pupil_samples;
  map.values = matrix.values;
  map.provenance = {{"source", "file"}, {"file", path.string()}};
  return map;
}

}  // namespace codedvo::optics
