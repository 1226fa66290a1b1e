// Sequence folders (core/sequence_folder.h, docs/design.md and renderer/README.md): renders the
// frames of one shard of a trajectory and writes every file atomically (temp + rename), so a killed
// run loses at most the frames in flight and --resume skips the complete ones. A frame is complete
// when all of its files exist and decode completely at their sizes; --resume renders a frame with
// a broken file again and removes the temporaries killed runs left.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/option_table.h"
#include "core/trajectory.h"
#include "renderer/camera.h"
#include "renderer/depth_statistics.h"
#include "renderer/path_tracer.h"

namespace codedvo::renderer {

struct SequenceOptions {
  std::filesystem::path out_dir;  // The sequence folder.
  int shard_index = 0;            // This run renders frames i with i % shard_count == shard_index.
  int shard_count = 1;            // Number of shards.
  bool resume = false;            // Skip frames whose files all exist.
  double exposure = 1.0;          // rgb/ = sRGB(clamp(exposure * linear, 0, 1)).
  bool progress = false;          // Draw a progress bar with ETA on stderr.
  bool aovs = false;              // Also write albedo/ and normal/ (the denoiser's guides).
  // Depth samples of SequenceStats::depth's layer occupancy; empty: the tracer's layer_depths_m.
  std::vector<double> statistics_depths_m;

  // Throws codedvo::Error naming the first field out of range.
  void Check() const;
  // The plain fields, resume, exposure and aovs (out_dir and the shard are where a run writes, the
  // rest follow from other options): JSON keys (the field names), help and flags.
  static OptionTable<SequenceOptions> Table();
};

struct SequenceStats {
  int frames = 0;        // Frames in the whole sequence.
  int shard_frames = 0;  // Frames of this shard.
  int rendered = 0;      // Frames rendered by this run.
  int skipped = 0;       // Frames skipped by --resume (every file decodes at its size).
  int redone = 0;        // Frames --resume found broken (a file truncated or damaged): rendered
                         // again, and counted in rendered too.
  int temporaries_removed = 0;  // Stale temporaries of killed runs removed by --resume.
  double seconds = 0.0;         // Wall time spent rendering.
  uint64_t rays = 0;            // Rays traced.
  // Depth of the frames rendered by this run, W x H as depth/ holds it (guard band left out).
  DepthStatistics depth;
};

// Writes the index files and camera.json (core/sequence_folder.h) for all frames of poses, then
// renders this shard's frames. source describes how the frames are made (scene, trajectory; the
// render options are added) and goes into camera.json's source. If camera.json already exists
// with other contents, throws (a folder holds one sequence). Returns the run record's figures.
SequenceStats RenderSequence(const PathTracer& tracer, const PinholeCamera& camera,
                             const Trajectory& poses, const SequenceOptions& options,
                             const nlohmann::json& source);

}  // namespace codedvo::renderer
