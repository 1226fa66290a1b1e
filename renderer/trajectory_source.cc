#include "renderer/trajectory_source.h"

#include "core/error.h"

namespace codedvo::renderer {
namespace {

constexpr char kHandheld[] = "builtin:handheld";

bool IsBuiltin(const std::string& trajectory) {
  return trajectory.rfind("builtin:", 0) == 0;
}

}  // namespace

void TrajectorySource::Check() const {
  Ensure(!trajectory.empty(), "trajectory source: trajectory is required");
  Ensure(frames >= 0, "trajectory source: frames must be >= 0, got " + std::to_string(frames));
  if (!IsBuiltin(trajectory)) return;
  Ensure(trajectory == kHandheld, "trajectory source: unknown trajectory '" + trajectory +
                                      "' (builtin trajectories: builtin:handheld)");
  Ensure(frames >= 1, "trajectory source: frames (>= 1) is required with builtin:handheld");
}

Trajectory LoadTrajectory(const TrajectorySource& source, const scenes::Scene& scene,
                          const RayCaster& caster) {
  source.Check();
  if (source.trajectory == kHandheld) {
    HandheldOptions options = source.handheld;
    options.frames = source.frames;
    return MakeHandheldTrajectory(scene, caster, options);
  }
  Trajectory poses = ReadTumTrajectory(source.trajectory);
  if (source.frames > 0) {
    if (static_cast<size_t>(source.frames) > poses.size())
      ThrowFileError(source.trajectory, "has " + std::to_string(poses.size()) +
                                            " poses, fewer than the " +
                                            std::to_string(source.frames) + " frames asked for");
    poses.poses.resize(source.frames);
  }
  return poses;
}

}  // namespace codedvo::renderer
