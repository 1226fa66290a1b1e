// Sequence folder writer; see sequence_writer.h and renderer/README.md for the layout.
#include "renderer/sequence_writer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

#include "core/atomic_file.h"
#include "core/depth_io.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/json_fields.h"
#include "core/parallel.h"
#include "core/progress.h"
#include "core/srgb.h"

namespace codedvo::renderer {
namespace {

namespace fs = std::filesystem;

Image Crop(const Image& image, int guard) {
  if (guard == 0) return image;
  Image out(image.width - 2 * guard, image.height - 2 * guard, image.channels);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x)
      for (int c = 0; c < image.channels; ++c)
        out.At(x, y, c) = image.At(x + guard, y + guard, c);
  return out;
}

Image ToSrgb(const Image& linear, double exposure) {
  Image out = linear;
  for (float& v : out.pixels)
    v = LinearToSrgb(std::clamp(static_cast<float>(v * exposure), 0.0f, 1.0f));
  return out;
}

std::string Stamp(double t) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6f", t);
  return buf;
}

std::vector<fs::path> FramePaths(const fs::path& dir, const std::string& stem, bool layers) {
  std::vector<fs::path> paths;
  if (layers) paths.push_back(dir / "layers" / (stem + ".exr"));
  paths.push_back(dir / "linear" / (stem + ".exr"));
  paths.push_back(dir / "depth" / (stem + ".exr"));
  paths.push_back(dir / "depth" / (stem + ".png"));
  paths.push_back(dir / "rgb" / (stem + ".png"));
  return paths;
}

void WriteIndex(const fs::path& dir, const Trajectory& poses) {
  std::string rgb = "# color images\n# timestamp filename\n";
  std::string depth = "# depth maps (16-bit PNG, metres x 5000)\n# timestamp filename\n";
  std::string assoc = "";
  for (size_t i = 0; i < poses.size(); ++i) {
    const std::string t = Stamp(poses.poses[i].timestamp_s), stem = FrameStem(static_cast<int>(i));
    rgb += t + " rgb/" + stem + ".png\n";
    depth += t + " depth/" + stem + ".png\n";
    assoc += t + " rgb/" + stem + ".png " + t + " depth/" + stem + ".png\n";
  }
  WriteTextFileAtomically(dir / "rgb.txt", rgb);
  WriteTextFileAtomically(dir / "depth.txt", depth);
  WriteTextFileAtomically(dir / "associations.txt", assoc);
  WriteTumTrajectory(dir / "groundtruth.txt", poses);
}

void WriteCameraJson(const fs::path& dir, const nlohmann::json& camera_json) {
  const fs::path path = dir / "camera.json";
  if (fs::exists(path)) {
    const nlohmann::json existing = ReadJsonFile(path.string());
    if (existing != camera_json)
      ThrowFileError(path,
                     "holds a sequence rendered with other settings (scene, camera, "
                     "trajectory or render options); use a new --out folder");
    return;
  }
  WriteTextFileAtomically(path, camera_json.dump(2) + "\n");
}

void WriteFrame(const fs::path& dir, const std::string& stem, const RenderedFrame& f,
                const PinholeCamera& camera, const RenderOptions& ro, double exposure) {
  // The files are independent: written in parallel (PNG and EXR compression is a few percent of
  // a 64-spp frame, and most of one with layers/).
  std::vector<std::function<void()>> writes;
  const int layers = static_cast<int>(ro.layer_depths_m.size());
  if (layers) {
    writes.push_back([&] {
      // A.k, R.k, G.k, B.k plus Z: the guard-padded planar depth for the optics' linear model.
      Image stack(f.layers.width, f.layers.height, f.layers.channels + 1);
      for (size_t p = 0; p < f.layers.PixelCount(); ++p) {
        std::copy_n(&f.layers.pixels[p * f.layers.channels], f.layers.channels,
                    &stack.pixels[p * stack.channels]);
        stack.pixels[p * stack.channels + f.layers.channels] = f.depth_m.pixels[p];
      }
      ImageWriteOptions w;
      w.channel_names = LayerChannelNames(layers);
      w.channel_names.push_back("Z");
      w.string_attributes["codedvo:layer_depths_m"] = nlohmann::json(ro.layer_depths_m).dump();
      w.float_attributes["codedvo:guard_px"] = static_cast<float>(camera.guard_px);
      WriteImage(dir / "layers" / (stem + ".exr"), stack, w);
    });
  }
  const Image depth = Crop(f.depth_m, camera.guard_px);
  writes.push_back([&] { WriteImage(dir / "linear" / (stem + ".exr"), f.linear); });
  writes.push_back([&] { WriteDepth(dir / "depth" / (stem + ".exr"), depth, 1.0); });
  writes.push_back([&] { WriteDepth(dir / "depth" / (stem + ".png"), depth, 5000.0); });
  writes.push_back([&] {
    WriteImage(dir / "rgb" / (stem + ".png"), ToSrgb(Crop(f.linear, camera.guard_px), exposure));
  });
  ParallelFor(static_cast<int>(writes.size()), ro.threads,
              [&](int index, int) { writes[index](); });
}

}  // namespace

void SequenceOptions::Check() const {
  Ensure(!out_dir.empty(), "render: --out is required");
  Ensure(shard_count >= 1 && shard_index >= 0 && shard_index < shard_count,
         "render: --shard must be i/N with 0 <= i < N");
  Ensure(std::isfinite(exposure) && exposure > 0, "render: --exposure must be positive");
}

void ParseShard(const std::string& text, int* index, int* count) {
  const size_t slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    size_t used_i = 0, used_n = 0;
    *index = std::stoi(text.substr(0, slash), &used_i);
    *count = std::stoi(text.substr(slash + 1), &used_n);
    if (used_i != slash || used_n != text.size() - slash - 1) throw std::invalid_argument("junk");
  } catch (const std::exception&) {
    throw Error("--shard '" + text + "': expected i/N, e.g. 0/8");
  }
  if (*count < 1 || *index < 0 || *index >= *count)
    throw Error("--shard '" + text + "': need 0 <= i < N");
}

std::string FrameStem(int index) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%06d", index);
  return buf;
}

SequenceStats RenderSequence(const PathTracer& tracer, const PinholeCamera& camera,
                             const Trajectory& poses, const SequenceOptions& options,
                             const nlohmann::json& description) {
  options.Check();
  camera.Check();
  Ensure(!poses.empty(), "render: the trajectory has no poses");
  const fs::path& dir = options.out_dir;
  fs::create_directories(dir);
  const bool layers = !tracer.options().layer_depths_m.empty();
  nlohmann::json camera_json = description;
  camera_json["intrinsics"] = camera.ToJson();
  camera_json["rendered_size"] = {camera.RenderWidth(), camera.RenderHeight()};
  camera_json["padded_folders"] =
      layers ? nlohmann::json{"linear", "layers"} : nlohmann::json{"linear"};
  camera_json["cropped_folders"] = {"rgb", "depth"};
  camera_json["render"] = tracer.options().ToJson();
  camera_json["exposure"] = options.exposure;
  camera_json["frames"] = poses.size();
  camera_json["fps"] =
      poses.size() > 1
          ? (poses.size() - 1) / (poses.poses.back().timestamp_s - poses.poses.front().timestamp_s)
          : 0.0;
  WriteCameraJson(dir, camera_json);
  WriteIndex(dir, poses);

  SequenceStats stats;
  stats.frames = static_cast<int>(poses.size());
  std::vector<int> todo;
  for (int i = options.shard_index; i < stats.frames; i += options.shard_count) {
    ++stats.shard_frames;
    if (options.resume) {
      const auto paths = FramePaths(dir, FrameStem(i), layers);
      if (std::all_of(paths.begin(), paths.end(),
                      [](const fs::path& p) { return fs::exists(p); })) {
        ++stats.skipped;
        continue;
      }
    }
    todo.push_back(i);
  }
  stats.depth =
      DepthStatistics(options.statistics_depths_m.empty() ? tracer.options().layer_depths_m
                                                          : options.statistics_depths_m);
  ProgressBar bar("render", static_cast<int>(todo.size()), options.progress);
  const auto start = std::chrono::steady_clock::now();
  for (int i : todo) {
    const RenderedFrame frame = tracer.Render(camera, poses.poses[i].WorldFromCam(), i);
    WriteFrame(dir, FrameStem(i), frame, camera, tracer.options(), options.exposure);
    stats.rays += frame.rays;
    stats.depth.AddFrame(frame.depth_m, camera.guard_px);
    ++stats.rendered;
    bar.Advance();
  }
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return stats;
}

}  // namespace codedvo::renderer
