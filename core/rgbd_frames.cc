#include "core/rgbd_frames.h"

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>

#include "core/error.h"
#include "core/json_fields.h"
#include "core/tum_index.h"

namespace codedvo {
namespace {

namespace fs = std::filesystem;

bool IsNumber(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s) {
    if ((c < '0' || c > '9') && c != '.') return false;
  }
  return std::count(s.begin(), s.end(), '.') <= 1;
}

std::string Lower(std::string s) {
  for (char& c : s)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Files of dir by stem, keeping for each stem the first extension in preference order.
std::map<std::string, fs::path> FilesByStem(const fs::path& dir,
                                            const std::vector<std::string>& preference) {
  std::map<std::string, fs::path> by_stem;
  std::map<std::string, size_t> rank;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    const fs::path& path = entry.path();
    const std::string name = path.filename().string();
    if (name.empty() || name[0] == '.') continue;
    const std::string ext = Lower(path.extension().string());
    const auto it = std::find(preference.begin(), preference.end(), ext);
    if (it == preference.end()) continue;
    const size_t r = static_cast<size_t>(it - preference.begin());
    const std::string stem = path.stem().string();
    if (!rank.count(stem) || r < rank[stem]) {
      rank[stem] = r;
      by_stem[stem] = path;
    }
  }
  return by_stem;
}

fs::path LayersFor(const fs::path& root, const std::string& stem) {
  const fs::path layers = root / "layers" / (stem + ".exr");
  return fs::exists(layers) ? layers : fs::path();
}

RgbdDataset ListTum(const fs::path& root, const fs::path& associations) {
  RgbdDataset dataset;
  dataset.root = root;
  dataset.layout = "tum";
  dataset.depth_scale = 5000.0;
  for (const TumAssociationLine& line : ReadTumAssociations(associations)) {
    RgbdFrameFiles frame;
    frame.rgb = root / line.rgb;
    frame.depth = root / line.depth;
    for (const fs::path& p : {frame.rgb, frame.depth}) {
      if (!fs::exists(p)) {
        ThrowFileError(associations,
                       "line " + std::to_string(line.line) + ": " + p.string() + " does not exist");
      }
    }
    frame.stem = frame.rgb.stem().string();
    frame.layers = LayersFor(root, frame.stem);
    dataset.frames.push_back(frame);
  }
  return dataset;
}

// The fields of camera.json that coding needs; other keys belong to the renderer.
void ReadCameraJson(const fs::path& path, RgbdDataset* dataset) {
  const nlohmann::json json = ReadJsonFile(path.string());
  if (!json.is_object()) ThrowFileError(path, "expected a JSON object");
  try {
    if (json.contains("intrinsics") && json["intrinsics"].contains("guard_px"))
      dataset->guard_px = json["intrinsics"]["guard_px"].get<int>();
    if (json.contains("exposure")) dataset->exposure = json["exposure"].get<double>();
    if (json.contains("render") && json["render"].contains("layer_depths_m"))
      dataset->layer_depths_m = json["render"]["layer_depths_m"].get<std::vector<double>>();
  } catch (const nlohmann::json::exception& e) {
    ThrowFileError(
        path,
        std::string("bad intrinsics.guard_px, exposure or render.layer_depths_m: ") + e.what());
  }
  if (dataset->guard_px < 0) ThrowFileError(path, "intrinsics.guard_px is negative");
  if (!(dataset->exposure > 0)) ThrowFileError(path, "exposure must be positive");
}

}  // namespace

bool StemLess(const std::string& a, const std::string& b) {
  if (IsNumber(a) && IsNumber(b)) {
    const double x = std::stod(a), y = std::stod(b);
    if (x != y) return x < y;
  }
  return a < b;
}

RgbdDataset ListRgbdFrames(const fs::path& root, double depth_scale_override) {
  if (!fs::is_directory(root)) ThrowFileError(root, "dataset folder not found");
  RgbdDataset dataset;
  // Our sequence folders carry associations.txt too (for TUM tools), but camera.json and the
  // stem-named folders are the authority there: they hold the guard band and layer depths.
  if (fs::exists(root / "associations.txt") && !fs::exists(root / "camera.json")) {
    dataset = ListTum(root, root / "associations.txt");
  } else {
    for (const char* sub : {"rgb", "depth"}) {
      if (!fs::is_directory(root / sub)) {
        ThrowFileError(root, std::string("no ") + sub +
                                 "/ folder (and no associations.txt): not an RGB-D dataset");
      }
    }
    const auto rgb = FilesByStem(root / "rgb", {".png", ".exr", ".npy"});
    const auto depth = FilesByStem(root / "depth", {".exr", ".npy", ".png"});
    dataset.root = root;
    bool png_depth = false;
    for (const auto& [stem, path] : rgb) {
      const auto it = depth.find(stem);
      if (it == depth.end()) {
        ThrowFileError(root / "depth",
                       "no depth map for frame " + stem + " (" + path.string() + ")");
      }
      png_depth = png_depth || Lower(it->second.extension().string()) == ".png";
      dataset.frames.push_back({stem, path, it->second, LayersFor(root, stem)});
    }
    std::sort(
        dataset.frames.begin(), dataset.frames.end(),
        [](const RgbdFrameFiles& a, const RgbdFrameFiles& b) { return StemLess(a.stem, b.stem); });
    if (fs::exists(root / "camera.json")) {
      dataset.layout = "sequence";
      dataset.depth_scale = 5000.0;
      ReadCameraJson(root / "camera.json", &dataset);
    } else if (png_depth) {
      dataset.layout = "codedvo-nyu";
      dataset.depth_scale = 1000.0;
    } else {
      dataset.layout = "exr-depth";
      dataset.depth_scale = 5000.0;
    }
  }
  if (dataset.frames.empty()) ThrowFileError(root, "no frames found");
  if (depth_scale_override > 0) dataset.depth_scale = depth_scale_override;
  return dataset;
}

}  // namespace codedvo
