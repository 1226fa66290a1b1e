// The camera path of a render: a TUM trajectory file (camera-to-world, seconds), optionally its
// first N poses, or a builtin generator ("builtin:handheld", renderer/handheld_trajectory.h).
#pragma once

#include <string>

#include "core/trajectory.h"
#include "renderer/handheld_trajectory.h"
#include "renderer/ray_caster.h"
#include "scenes/scene.h"

namespace codedvo::renderer {

struct TrajectorySource {
  std::string trajectory;    // A TUM file, or "builtin:handheld".
  int frames = 0;            // TUM: the first N poses (0: all); builtin:handheld: poses, >= 1.
  HandheldOptions handheld;  // builtin:handheld's options (its frames field is ignored).

  // Throws codedvo::Error naming the field: empty trajectory, negative frames, an unknown
  // builtin, or builtin:handheld without frames.
  void Check() const;
};

// The poses the source names. Throws naming the file (unreadable, malformed, fewer poses than
// frames) or the field at fault.
Trajectory LoadTrajectory(const TrajectorySource& source, const scenes::Scene& scene,
                          const RayCaster& caster);

}  // namespace codedvo::renderer
