#include "core/trajectory.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"

namespace codedvo {
namespace {

constexpr double kNanosecondThreshold = 1e16;  // 1e16 s is 3e8 years; 1e16 ns is 116 days.

[[noreturn]] void ThrowLineError(const std::string& source, int line, const std::string& what) {
  throw Error(source + ":" + std::to_string(line) + ": " + what);
}

// Splits a line at spaces, tabs and commas; empty fields between two commas are an error.
std::vector<std::string> SplitFields(const std::string& line, const std::string& source, int n) {
  std::vector<std::string> fields;
  std::string current;
  bool comma_pending = false;
  auto flush = [&](bool from_comma) {
    if (!current.empty()) {
      fields.push_back(current);
      current.clear();
      comma_pending = from_comma;
    } else if (from_comma) {
      if (comma_pending || fields.empty()) ThrowLineError(source, n, "empty field between commas");
      comma_pending = true;
    }
  };
  for (char c : line) {
    if (c == ',') {
      flush(true);
    } else if (c == ' ' || c == '\t' || c == '\r') {
      flush(false);
    } else {
      current += c;
      comma_pending = false;
    }
  }
  flush(false);
  return fields;
}

double ParseNumber(const std::string& token, const std::string& source, int line, int field) {
  double value = 0.0;
  const char* begin = token.data();
  const char* end = begin + token.size();
  if (!token.empty() && token[0] == '+') ++begin;
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end || !std::isfinite(value)) {
    ThrowLineError(
        source, line,
        "field " + std::to_string(field + 1) + " '" + token + "' is not a finite number");
  }
  return value;
}

bool AllDigits(const std::string& token) {
  if (token.empty()) return false;
  for (char c : token) {
    if (c < '0' || c > '9') return false;
  }
  return true;
}

void AppendNumber(std::string* out, double value) {
  char buffer[64];
  const auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  out->append(buffer, ptr);
}

}  // namespace

Eigen::Isometry3d StampedPose::WorldFromCam() const {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = rotation.normalized().toRotationMatrix();
  pose.translation() = translation_m;
  return pose;
}

std::vector<double> Trajectory::Timestamps() const {
  std::vector<double> stamps;
  stamps.reserve(poses.size());
  for (const StampedPose& p : poses)
    stamps.push_back(p.timestamp_s);
  return stamps;
}

Trajectory ParseTumTrajectory(const std::string& text, const std::string& source,
                              const TumReadOptions& options) {
  Trajectory trajectory;
  trajectory.source = source;
  std::istringstream stream(text);
  std::string line;
  int line_number = 0;
  int previous_line = 0;
  std::uint64_t previous_ns = 0;
  bool first = true;
  bool nanoseconds = false;
  while (std::getline(stream, line)) {
    ++line_number;
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    const std::vector<std::string> fields = SplitFields(line, source, line_number);
    if (fields.empty()) continue;
    if (fields.size() != 8) {
      ThrowLineError(
          source, line_number,
          "expected 8 fields 't tx ty tz qx qy qz qw', found " + std::to_string(fields.size()));
    }
    double values[8];
    for (int i = 0; i < 8; ++i)
      values[i] = ParseNumber(fields[i], source, line_number, i);
    StampedPose pose;
    const bool is_ns = std::fabs(values[0]) >= kNanosecondThreshold;
    if (first) {
      nanoseconds = is_ns;
      if (nanoseconds && !options.convert_nanoseconds) {
        ThrowLineError(source, line_number,
                       "timestamp " + fields[0] + " looks like nanoseconds; expected seconds");
      }
    } else if (is_ns != nanoseconds) {
      ThrowLineError(source, line_number,
                     "timestamp " + fields[0] + " mixes nanoseconds and seconds (line " +
                         std::to_string(previous_line) + " used " +
                         (nanoseconds ? "nanoseconds" : "seconds") + ")");
    }
    if (nanoseconds) {
      if (!AllDigits(fields[0])) {
        ThrowLineError(source, line_number,
                       "nanosecond timestamp '" + fields[0] + "' is not a non-negative integer");
      }
      std::uint64_t ns = 0;
      const auto [ptr, ec] =
          std::from_chars(fields[0].data(), fields[0].data() + fields[0].size(), ns);
      if (ec != std::errc()) ThrowLineError(source, line_number, "timestamp out of range");
      if (!first && ns <= previous_ns) {
        ThrowLineError(source, line_number,
                       "timestamp " + fields[0] + " is not greater than the previous one (line " +
                           std::to_string(previous_line) + ")");
      }
      previous_ns = ns;
      pose.timestamp_s =
          static_cast<double>(ns / 1000000000ull) + static_cast<double>(ns % 1000000000ull) * 1e-9;
    } else {
      pose.timestamp_s = values[0];
      if (!first && !(values[0] > trajectory.poses.back().timestamp_s)) {
        ThrowLineError(source, line_number,
                       "timestamp " + fields[0] + " is not greater than the previous one (line " +
                           std::to_string(previous_line) + ")");
      }
    }
    pose.translation_m = Eigen::Vector3d(values[1], values[2], values[3]);
    pose.rotation = Eigen::Quaterniond(values[7], values[4], values[5], values[6]);
    const double norm = pose.rotation.norm();
    if (!(std::fabs(norm - 1.0) <= options.quaternion_tolerance)) {
      std::ostringstream what;
      what << "quaternion norm " << norm << " is not 1 (tolerance " << options.quaternion_tolerance
           << ")";
      ThrowLineError(source, line_number, what.str());
    }
    trajectory.poses.push_back(pose);
    previous_line = line_number;
    first = false;
  }
  if (trajectory.poses.empty()) throw Error(source + ": no poses (empty trajectory file)");
  trajectory.nanoseconds_converted = nanoseconds;
  return trajectory;
}

Trajectory ReadTumTrajectory(const std::filesystem::path& path, const TumReadOptions& options) {
  if (!std::filesystem::is_regular_file(path)) ThrowFileError(path, "trajectory file not found");
  return ParseTumTrajectory(ReadTextFile(path), path.string(), options);
}

std::string FormatTumTrajectory(const Trajectory& trajectory) {
  std::string out = "# timestamp tx ty tz qx qy qz qw\n";
  for (const StampedPose& p : trajectory.poses) {
    const double values[8] = {p.timestamp_s,       p.translation_m.x(), p.translation_m.y(),
                              p.translation_m.z(), p.rotation.x(),      p.rotation.y(),
                              p.rotation.z(),      p.rotation.w()};
    for (int i = 0; i < 8; ++i) {
      if (i) out += ' ';
      AppendNumber(&out, values[i]);
    }
    out += '\n';
  }
  return out;
}

void WriteTumTrajectory(const std::filesystem::path& path, const Trajectory& trajectory) {
  WriteTextFileAtomically(path, FormatTumTrajectory(trajectory));
}

StampedPose MakeStampedPose(double timestamp_s, const Eigen::Isometry3d& world_from_cam) {
  StampedPose pose;
  pose.timestamp_s = timestamp_s;
  pose.translation_m = world_from_cam.translation();
  Eigen::Quaterniond q(world_from_cam.rotation());
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  pose.rotation = q;
  return pose;
}

}  // namespace codedvo
