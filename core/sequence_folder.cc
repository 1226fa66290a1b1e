#include "core/sequence_folder.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/atomic_file.h"
#include "core/depth_layers.h"
#include "core/error.h"
#include "core/json_fields.h"

namespace codedvo {
namespace {

namespace fs = std::filesystem;

constexpr char kCodedPrefix[] = "Codedphasecam-";
constexpr char kPredDepthPrefix[] = "pred_depth_";

std::string Stamp(double t) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6f", t);
  return buf;
}

CameraIntrinsics IntrinsicsFromJson(const nlohmann::json& json, const std::string& context) {
  if (!json.is_object()) throw Error(context + ": intrinsics must be an object");
  JsonFields fields(json, context + ": intrinsics");
  CameraIntrinsics k;
  for (const char* key : {"width", "height", "fx", "fy", "cx", "cy"})
    if (!json.contains(key)) throw Error(context + ": intrinsics." + key + " is missing");
  fields.Get("width", &k.width);
  fields.Get("height", &k.height);
  fields.Get("fx", &k.fx);
  fields.Get("fy", &k.fy);
  fields.Get("cx", &k.cx);
  fields.Get("cy", &k.cy);
  fields.Get("guard_px", &k.guard_px);
  fields.Finish();
  return k;
}

// The keys of camera.json that follow from the fields (written for readers of the file).
nlohmann::json DerivedJson(const SequenceCamera& camera) {
  const CameraIntrinsics& k = camera.intrinsics;
  nlohmann::json padded = {kLinearFolder};
  if (!camera.layer_depths_m.empty()) padded.push_back(kLayersFolder);
  if (camera.aovs) {
    padded.push_back(kAlbedoFolder);
    padded.push_back(kNormalFolder);
  }
  return {{"rendered_size", {k.width + 2 * k.guard_px, k.height + 2 * k.guard_px}},
          {"padded_folders", padded},
          {"cropped_folders", {kRgbFolder, kDepthFolder}},
          {"conventions",
           {{"pose",
             "world_from_cam, camera x right, y down, z forward, glTF world frame (+Y up), "
             "metres"},
            {"depth", "planar z-depth in metres, 0 = invalid"},
            {"channels", "R, G, B = 610, 530, 470 nm"}}}};
}

}  // namespace

std::string FrameStem(int index) {
  Ensure(index >= 0, "frame index must be >= 0, got " + std::to_string(index));
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%06d", index);
  return buf;
}

std::string CodedFolderName(int layer_count, const std::string& model) {
  Ensure(layer_count >= 1, "coded folder: layer count must be >= 1");
  if (model == "linear") return kCodedPrefix + std::to_string(layer_count) + "Linear";
  if (model == "layered") return kCodedPrefix + std::to_string(layer_count) + "Layered";
  throw Error("coded folder: model '" + model + "' is not one of linear, layered");
}

bool ParseCodedFolderName(const std::string& name, int* layer_count, std::string* model) {
  const std::string prefix = kCodedPrefix;
  if (name.rfind(prefix, 0) != 0) return false;
  size_t i = prefix.size(), digits = 0;
  while (i + digits < name.size() && std::isdigit(static_cast<unsigned char>(name[i + digits])))
    ++digits;
  if (digits == 0 || digits > 5 || name[i] == '0') return false;
  const std::string rest = name.substr(i + digits);
  if (rest != "Linear" && rest != "Layered") return false;
  *layer_count = std::stoi(name.substr(i, digits));
  *model = rest == "Linear" ? "linear" : "layered";
  return true;
}

std::string PredDepthFolderName(const std::string& run) {
  const bool ok = !run.empty() && std::all_of(run.begin(), run.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.';
  });
  Ensure(ok && run != "." && run != "..",
         "run name '" + run + "' must be non-empty letters, digits, '-', '_' or '.'");
  return kPredDepthPrefix + run;
}

fs::path SequenceFolder::Rgb(const std::string& stem) const {
  return root / kRgbFolder / (stem + ".png");
}
fs::path SequenceFolder::Linear(const std::string& stem) const {
  return root / kLinearFolder / (stem + ".exr");
}
fs::path SequenceFolder::DepthExr(const std::string& stem) const {
  return root / kDepthFolder / (stem + ".exr");
}
fs::path SequenceFolder::DepthPng(const std::string& stem) const {
  return root / kDepthFolder / (stem + ".png");
}
fs::path SequenceFolder::Layers(const std::string& stem) const {
  return root / kLayersFolder / (stem + ".exr");
}
fs::path SequenceFolder::Albedo(const std::string& stem) const {
  return root / kAlbedoFolder / (stem + ".exr");
}
fs::path SequenceFolder::Normal(const std::string& stem) const {
  return root / kNormalFolder / (stem + ".exr");
}
fs::path SequenceFolder::CameraJson() const {
  return root / kCameraJson;
}
fs::path SequenceFolder::CodedFolder(int layer_count, const std::string& model) const {
  return root / CodedFolderName(layer_count, model);
}
fs::path SequenceFolder::PredDepthFolder(const std::string& run) const {
  return root / PredDepthFolderName(run);
}
fs::path SequenceFolder::TrajectoryFile(const std::string& method) const {
  Ensure(!method.empty() && method.find('/') == std::string::npos,
         "trajectory method '" + method + "' must be a non-empty name without '/'");
  return root / kTrajectoriesFolder / (method + ".txt");
}

std::vector<fs::path> SequenceFolder::CodedFolders() const {
  struct Found {
    std::string model;
    int layers;
    fs::path path;
  };
  std::vector<Found> found;
  if (!fs::is_directory(root)) return {};
  for (const auto& entry : fs::directory_iterator(root)) {
    int layers = 0;
    std::string model;
    if (entry.is_directory() &&
        ParseCodedFolderName(entry.path().filename().string(), &layers, &model))
      found.push_back({model, layers, entry.path()});
  }
  std::sort(found.begin(), found.end(), [](const Found& a, const Found& b) {
    return a.model != b.model ? a.model == "linear" : a.layers < b.layers;
  });
  std::vector<fs::path> paths;
  for (const Found& f : found)
    paths.push_back(f.path);
  return paths;
}

void CameraIntrinsics::Check(const std::string& context) const {
  const std::string p = context + ": intrinsics.";
  Ensure(width >= 1 && height >= 1, p + "width and height must be >= 1, got " +
                                        std::to_string(width) + "x" + std::to_string(height));
  Ensure(std::isfinite(fx) && fx != 0, p + "fx must be finite and non-zero");
  Ensure(std::isfinite(fy) && fy != 0, p + "fy must be finite and non-zero");
  Ensure(std::isfinite(cx) && std::isfinite(cy), p + "cx and cy must be finite");
  Ensure(guard_px >= 0, p + "guard_px must be >= 0, got " + std::to_string(guard_px));
}

nlohmann::json CameraIntrinsics::ToJson() const {
  return {{"width", width}, {"height", height},    {"fx", fx}, {"fy", fy}, {"cx", cx},
          {"cy", cy},       {"guard_px", guard_px}};
}

void SequenceCamera::Check(const std::string& context) const {
  intrinsics.Check(context);
  Ensure(std::isfinite(exposure) && exposure > 0, context + ": exposure must be positive");
  if (!layer_depths_m.empty()) CheckDepthSamples(layer_depths_m, context + ": layer_depths_m");
  Ensure(frames >= 0, context + ": frames must be >= 0");
  Ensure(std::isfinite(fps) && fps >= 0, context + ": fps must be finite and >= 0");
  Ensure(source.is_object(), context + ": source must be an object");
}

nlohmann::json SequenceCamera::ToJson() const {
  nlohmann::json json = {{"version", version},   {"intrinsics", intrinsics.ToJson()},
                         {"exposure", exposure}, {"layer_depths_m", layer_depths_m},
                         {"frames", frames},     {"fps", fps},
                         {"source", source}};
  if (aovs) json["aovs"] = true;  // Written only when set: folders without them stay as they were.
  json.update(DerivedJson(*this));
  return json;
}

SequenceCamera SequenceCamera::FromJson(const nlohmann::json& json, const std::string& context) {
  if (!json.is_object()) throw Error(context + ": expected a JSON object");
  for (const char* key : {"intrinsics", "frames"})
    if (!json.contains(key)) throw Error(context + ": key '" + key + "' is missing");
  JsonFields fields(json, context);
  SequenceCamera camera;
  camera.intrinsics = IntrinsicsFromJson(fields.Object("intrinsics"), context);
  fields.Get("version", &camera.version);
  fields.Get("exposure", &camera.exposure);
  fields.Get("layer_depths_m", &camera.layer_depths_m);
  fields.Get("frames", &camera.frames);
  fields.Get("fps", &camera.fps);
  fields.Get("aovs", &camera.aovs);
  if (fields.Has("source")) camera.source = fields.Object("source");
  camera.Check(context);
  // The derived keys must agree with the fields (a hand-edited size or folder list is a
  // mistake the stages would otherwise act on).
  const nlohmann::json derived = DerivedJson(camera);
  for (const auto& [key, value] : derived.items()) {
    if (!fields.Has(key)) continue;
    if (key != "conventions" && json[key] != value)
      throw Error(context + ": " + key + " is " + json[key].dump() +
                  " but the intrinsics and "
                  "layer_depths_m give " +
                  value.dump());
  }
  fields.Finish();
  return camera;
}

SequenceCamera ReadSequenceCamera(const fs::path& path) {
  return SequenceCamera::FromJson(ReadJsonFile(path.string()), path.string());
}

void WriteSequenceCamera(const fs::path& path, const SequenceCamera& camera) {
  camera.Check(path.string());
  const nlohmann::json json = camera.ToJson();
  if (fs::exists(path)) {
    if (ReadJsonFile(path.string()) != json)
      ThrowFileError(path,
                     "holds a sequence made with other settings (scene, camera, trajectory or "
                     "render options); use a new output folder");
    return;
  }
  WriteTextFileAtomically(path, json.dump(2) + "\n");
}

void WriteSequenceIndex(const fs::path& root, const Trajectory& poses) {
  std::string rgb = "# color images\n# timestamp filename\n";
  std::string depth = "# depth maps (16-bit PNG, metres x 5000)\n# timestamp filename\n";
  std::string associations;
  for (size_t i = 0; i < poses.size(); ++i) {
    const std::string t = Stamp(poses.poses[i].timestamp_s);
    const std::string stem = FrameStem(static_cast<int>(i));
    const std::string rgb_path = std::string(kRgbFolder) + "/" + stem + ".png";
    const std::string depth_path = std::string(kDepthFolder) + "/" + stem + ".png";
    rgb += t + " " + rgb_path + "\n";
    depth += t + " " + depth_path + "\n";
    associations += t + " " + rgb_path + " " + t + " " + depth_path + "\n";
  }
  WriteTextFileAtomically(root / kRgbIndexFile, rgb);
  WriteTextFileAtomically(root / kDepthIndexFile, depth);
  WriteTextFileAtomically(root / kAssociationsFile, associations);
  WriteTumTrajectory(root / kGroundTruthFile, poses);
}

}  // namespace codedvo
