// Camera trajectories in the TUM RGB-D text format (Sturm et al., IROS 2012): one pose per line,
// "t tx ty tz qx qy qz qw", t in seconds, translation in metres, unit quaternion (Hamilton,
// scalar last). Poses are camera-to-world (world_from_cam): p_world = R * p_cam + t.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace codedvo {

// One stamped pose exactly as stored: the raw quaternion is kept (not renormalised) so that a
// trajectory written back reproduces the file's values bit for bit.
struct StampedPose {
  double timestamp_s = 0.0;                                      // Seconds.
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();       // world_from_cam translation.
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  // world_from_cam, |q| ~ 1.

  // world_from_cam as a rigid transform (quaternion normalised).
  Eigen::Isometry3d WorldFromCam() const;
};

struct Trajectory {
  std::vector<StampedPose> poses;      // Strictly increasing timestamps.
  std::string source;                  // File it came from (for messages), may be empty.
  bool nanoseconds_converted = false;  // The file's stamps were nanoseconds, now seconds.

  size_t size() const { return poses.size(); }
  bool empty() const { return poses.empty(); }
  std::vector<double> Timestamps() const;
};

struct TumReadOptions {
  // Timestamps of 1e16 or more are taken as integer nanoseconds (ROS / EuRoC style) and converted
  // to seconds exactly from their integer digits; false makes such a file an error instead.
  bool convert_nanoseconds = true;
  // Largest allowed | |q| - 1 |.
  double quaternion_tolerance = 1e-3;
};

// Parses TUM text. Fields are separated by spaces, tabs and/or commas; '#' starts a comment; blank
// lines are skipped. Throws codedvo::Error "<source>:<line>: <problem>" for a wrong field count, a
// field that is not a finite number, a quaternion whose norm is off by more than the tolerance,
// a timestamp not greater than the previous one, a mix of second and nanosecond stamps, or no
// poses at all.
Trajectory ParseTumTrajectory(const std::string& text, const std::string& source,
                              const TumReadOptions& options = {});

// Reads and parses a TUM file (see ParseTumTrajectory); throws naming the file if unreadable.
Trajectory ReadTumTrajectory(const std::filesystem::path& path, const TumReadOptions& options = {});

// TUM text with every number in shortest round-trip form (std::to_chars), so that
// ParseTumTrajectory(FormatTumTrajectory(t)) reproduces t bit for bit. Starts with a '#' header.
std::string FormatTumTrajectory(const Trajectory& trajectory);

// Writes FormatTumTrajectory atomically.
void WriteTumTrajectory(const std::filesystem::path& path, const Trajectory& trajectory);

// A pose from a rigid transform (the quaternion is normalised, w >= 0).
StampedPose MakeStampedPose(double timestamp_s, const Eigen::Isometry3d& world_from_cam);

}  // namespace codedvo
