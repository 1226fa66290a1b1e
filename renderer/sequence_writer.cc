// Sequence folder writer; core/sequence_folder.h owns the layout, renderer/README.md explains it.
#include "renderer/sequence_writer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <vector>

#include "core/atomic_file.h"
#include "core/deep_layers.h"
#include "core/depth_io.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/limits.h"
#include "core/parallel.h"
#include "core/progress.h"
#include "core/run_record.h"
#include "core/sequence_folder.h"

namespace codedvo::renderer {
namespace {

namespace fs = std::filesystem;

// rgb/: the radiance x exposure, cropped to the camera, as 8-bit sRGB.
void WriteRgb(const fs::path& path, const Image& linear, int guard_px, double exposure) {
  Image exposed = CropBorder(linear, guard_px);
  for (float& v : exposed.pixels)
    v = static_cast<float>(v * exposure);
  ImageWriteOptions options;
  options.png_srgb = true;
  WriteImage(path, exposed, options);
}

// One file of a frame and the size it must decode at.
struct FrameFile {
  fs::path path;
  int width;
  int height;
  bool deep;  // layers/: a deep file.
};

// The files of frame stem: the guard-padded linear/, layers/ and AOVs, the camera-sized rgb/,
// depth/.
std::vector<FrameFile> FrameFiles(const SequenceFolder& folder, const std::string& stem,
                                  bool layers, bool aovs, const PinholeCamera& camera) {
  const int w = camera.width, h = camera.height;
  const int pw = camera.RenderWidth(), ph = camera.RenderHeight();
  std::vector<FrameFile> files = {{folder.Linear(stem), pw, ph, false},
                                  {folder.DepthExr(stem), w, h, false},
                                  {folder.DepthPng(stem), w, h, false},
                                  {folder.Rgb(stem), w, h, false}};
  if (layers) files.push_back({folder.Layers(stem), pw, ph, true});
  if (aovs) {
    files.push_back({folder.Albedo(stem), pw, ph, false});
    files.push_back({folder.Normal(stem), pw, ph, false});
  }
  return files;
}

// Why one of files cannot be trusted ("" if all decode completely at their sizes).
std::string FrameProblem(const std::vector<FrameFile>& files) {
  for (const FrameFile& f : files) {
    const std::string problem = f.deep ? DeepLayersFileProblem(f.path, f.width, f.height)
                                       : ImageFileProblem(f.path, f.width, f.height);
    if (!problem.empty()) return problem;
  }
  return "";
}

// This shard's frames to render; with resume, frames whose files all decode are skipped and
// broken ones counted as redone, after the temporaries of killed runs are removed.
std::vector<int> FramesToRender(const SequenceFolder& folder, const PinholeCamera& camera,
                                bool layers, const SequenceOptions& options, SequenceStats* stats) {
  if (options.resume) {
    for (const char* sub :
         {kRgbFolder, kLinearFolder, kDepthFolder, kLayersFolder, kAlbedoFolder, kNormalFolder})
      stats->temporaries_removed += RemoveStaleTemporaries(folder.root / sub);
  }
  std::vector<int> todo;
  for (int i = options.shard_index; i < stats->frames; i += options.shard_count) {
    ++stats->shard_frames;
    const std::vector<FrameFile> files =
        FrameFiles(folder, FrameStem(i), layers, options.aovs, camera);
    if (options.resume && std::all_of(files.begin(), files.end(),
                                      [](const FrameFile& f) { return fs::exists(f.path); })) {
      if (FrameProblem(files).empty()) {
        ++stats->skipped;
        continue;
      }
      ++stats->redone;  // A file truncated or damaged after it was written: render again.
    }
    todo.push_back(i);
  }
  return todo;
}

void WriteFrame(const SequenceFolder& folder, const std::string& stem, const RenderedFrame& f,
                const PinholeCamera& camera, const RenderOptions& ro,
                const SequenceOptions& options) {
  // The files are independent: written in parallel (PNG and EXR compression is a few percent of
  // a 64-spp frame).
  std::vector<std::function<void()>> writes;
  if (!ro.layer_depths_m.empty())  // Deep samples near to far (core/deep_layers.h).
    writes.push_back([&] { WriteDeepLayers(folder.Layers(stem), f.layers); });
  const Image depth = CropBorder(f.depth_m, camera.guard_px);
  ImageWriteOptions half;
  half.exr_half = true;  // Radiance to 11 significant bits; float only beyond half's range.
  writes.push_back([&] { WriteImage(folder.Linear(stem), f.linear, half); });
  if (options.aovs) {
    writes.push_back([&] { WriteImage(folder.Albedo(stem), f.guides.albedo, half); });
    writes.push_back([&] { WriteImage(folder.Normal(stem), f.guides.normal, half); });
  }
  writes.push_back([&] { WriteDepth(folder.DepthExr(stem), depth, 1.0); });
  writes.push_back([&] { WriteDepth(folder.DepthPng(stem), depth, kSequencePngDepthScale); });
  writes.push_back(
      [&] { WriteRgb(folder.Rgb(stem), f.linear, camera.guard_px, options.exposure); });
  ParallelFor(static_cast<int>(writes.size()), ro.threads,
              [&](int index, int) { writes[index](); });
}

}  // namespace

void SequenceOptions::Check() const {
  Ensure(!out_dir.empty(), "sequence options: out_dir is required");
  Ensure(shard_count >= 1 && shard_index >= 0 && shard_index < shard_count,
         "sequence options: need 0 <= shard_index < shard_count, got " +
             std::to_string(shard_index) + " and " + std::to_string(shard_count));
  Ensure(std::isfinite(exposure) && exposure > 0, "sequence options: exposure must be positive");
}

OptionTable<SequenceOptions> SequenceOptions::Table() {
  using O = SequenceOptions;
  OptionTable<O> t;
  t.Add("exposure", &O::exposure,
        "rgb/ = sRGB(clamp(exposure x linear)); exposure only, no tone mapping");
  t.Add("resume", &O::resume, "Skip frames whose files all exist");
  t.Add("aovs", &O::aovs, "Also write albedo/ and normal/, the first-hit guide buffers");
  return t;
}

SequenceStats RenderSequence(const PathTracer& tracer, const PinholeCamera& camera,
                             const Trajectory& poses, const SequenceOptions& options,
                             const nlohmann::json& source) {
  options.Check();
  camera.Check();
  Ensure(!poses.empty(), "render: the trajectory has no poses");
  CheckFrameMemory(camera, tracer.options(), PhysicalMemoryBytes());  // Before writing anything.
  const SequenceFolder folder{options.out_dir};
  CreateFolder(folder.root);
  const bool layers = !tracer.options().layer_depths_m.empty();
  SequenceCamera sequence_camera;
  sequence_camera.intrinsics = camera.Intrinsics();
  sequence_camera.exposure = options.exposure;
  sequence_camera.layer_depths_m = tracer.options().layer_depths_m;
  sequence_camera.aovs = options.aovs;
  sequence_camera.frames = static_cast<int>(poses.size());
  sequence_camera.fps =
      poses.size() > 1
          ? (poses.size() - 1) / (poses.poses.back().timestamp_s - poses.poses.front().timestamp_s)
          : 0.0;
  sequence_camera.version = CodedvoVersion();
  sequence_camera.source = source;
  sequence_camera.source["render"] = tracer.options().ToJson();
  WriteSequenceCamera(folder.CameraJson(), sequence_camera);
  WriteSequenceIndex(folder.root, poses);

  SequenceStats stats;
  stats.frames = static_cast<int>(poses.size());
  const std::vector<int> todo = FramesToRender(folder, camera, layers, options, &stats);
  stats.depth =
      DepthStatistics(options.statistics_depths_m.empty() ? tracer.options().layer_depths_m
                                                          : options.statistics_depths_m);
  ProgressBar bar("render", static_cast<int>(todo.size()), options.progress);
  const auto start = std::chrono::steady_clock::now();
  for (int i : todo) {
    const RenderedFrame frame = tracer.Render(camera, poses.poses[i].WorldFromCam(), i);
    WriteFrame(folder, FrameStem(i), frame, camera, tracer.options(), options);
    stats.rays += frame.rays;
    stats.depth.AddFrame(frame.depth_m, camera.guard_px);
    ++stats.rendered;
    bar.Advance();
  }
  stats.seconds = SecondsSince(start);
  return stats;
}

}  // namespace codedvo::renderer
