#include "evaluator/datasets.h"

#include <cmath>
#include <map>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image_io.h"
#include "evaluator/association.h"

namespace codedvo {
namespace fs = std::filesystem;
namespace {

[[noreturn]] void ThrowLine(const fs::path& path, int line, const std::string& what) {
  throw Error(path.string() + ":" + std::to_string(line) + ": " + what);
}

// Whitespace-separated fields of the non-comment lines, with their line numbers.
std::vector<std::pair<int, std::vector<std::string>>> IndexLines(const fs::path& path) {
  if (!fs::is_regular_file(path)) ThrowFileError(path, "index file not found");
  std::istringstream stream(ReadTextFile(path));
  std::vector<std::pair<int, std::vector<std::string>>> lines;
  std::string line;
  int number = 0;
  while (std::getline(stream, line)) {
    ++number;
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream fields(line);
    std::vector<std::string> tokens;
    for (std::string token; fields >> token;)
      tokens.push_back(token);
    if (!tokens.empty()) lines.emplace_back(number, tokens);
  }
  return lines;
}

double ParseTime(const std::string& token, const fs::path& path, int line) {
  try {
    size_t used = 0;
    const double value = std::stod(token, &used);
    if (used == token.size() && std::isfinite(value)) return value;
  } catch (const std::exception&) {
  }
  ThrowLine(path, line, "timestamp '" + token + "' is not a number");
}

bool LooksLikeDepthPath(const std::string& p) {
  return p.rfind("depth", 0) == 0 || p.find("/depth") != std::string::npos;
}

fs::path MustExist(const fs::path& root, const std::string& relative, const fs::path& index,
                   int line) {
  const fs::path path = root / relative;
  if (!fs::is_regular_file(path))
    ThrowLine(index, line, "listed file " + path.string() + " is missing");
  return path;
}

// Stem -> file in a folder, for the given extensions in order of preference.
std::map<std::string, fs::path> FilesByStem(const fs::path& dir,
                                            const std::vector<std::string>& extensions) {
  std::map<std::string, fs::path> by_stem;
  std::map<std::string, size_t> rank;
  if (!fs::is_directory(dir)) return by_stem;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_regular_file() || name.empty() || name[0] == '.') continue;
    const std::string ext = LowerExtension(entry.path());
    for (size_t k = 0; k < extensions.size(); ++k) {
      if (ext != extensions[k]) continue;
      const std::string stem = entry.path().stem().string();
      const auto it = rank.find(stem);
      if (it == rank.end() || k < it->second) {
        by_stem[stem] = entry.path();
        rank[stem] = k;
      }
    }
  }
  return by_stem;
}

void ReadTumLike(RgbdDataset* dataset) {
  const fs::path& root = dataset->root;
  const fs::path assoc = root / "associations.txt";
  if (fs::is_regular_file(assoc)) {
    const auto lines = ReadTumAssociations(assoc);
    for (size_t i = 0; i < lines.size(); ++i) {
      const auto& a = lines[i];
      RgbdFrameFiles f;
      f.timestamp_s = a.rgb_timestamp_s;
      f.rgb = MustExist(root, a.rgb, assoc, static_cast<int>(i + 1));
      f.depth = MustExist(root, a.depth, assoc, static_cast<int>(i + 1));
      f.stem = f.depth.stem().string();
      dataset->frames.push_back(f);
    }
    return;
  }
  // No associations.txt: associate rgb.txt and depth.txt as associate.py does.
  const auto rgb = ReadTumIndex(root / "rgb.txt");
  const auto depth = ReadTumIndex(root / "depth.txt");
  std::vector<double> rgb_t, depth_t;
  for (const auto& r : rgb)
    rgb_t.push_back(r.first);
  for (const auto& d : depth)
    depth_t.push_back(d.first);
  for (const auto& [i, j] : AssociateTimestamps(rgb_t, depth_t, AssociationOptions{})) {
    RgbdFrameFiles f;
    f.timestamp_s = rgb_t[i];
    f.rgb = MustExist(root, rgb[i].second, root / "rgb.txt", 0);
    f.depth = MustExist(root, depth[j].second, root / "depth.txt", 0);
    f.stem = f.depth.stem().string();
    dataset->frames.push_back(f);
  }
}

void ReadFolderLike(RgbdDataset* dataset, const std::vector<std::string>& depth_extensions) {
  const fs::path& root = dataset->root;
  const auto depth = FilesByStem(root / "depth", depth_extensions);
  if (depth.empty()) ThrowFileError(root / "depth", "no depth files (.exr or .png)");
  const auto rgb = FilesByStem(root / "rgb", {".png", ".jpg", ".jpeg"});
  auto coded = FilesByStem(root / "Codedphasecam-27Linear", {".png", ".exr"});
  if (coded.empty()) coded = FilesByStem(root / "Codedphasecam-27Layered", {".png", ".exr"});
  std::map<std::string, double> stamps;
  if (fs::is_regular_file(root / "rgb.txt")) {
    for (const auto& [t, path] : ReadTumIndex(root / "rgb.txt"))
      stamps[fs::path(path).stem().string()] = t;
  }
  int index = 0;
  for (const auto& [stem, depth_path] : depth) {
    RgbdFrameFiles f;
    f.stem = stem;
    f.depth = depth_path;
    const auto r = rgb.find(stem);
    if (r == rgb.end()) ThrowFileError(root / "rgb", "no colour image for depth frame " + stem);
    f.rgb = r->second;
    const auto c = coded.find(stem);
    if (c != coded.end()) f.coded = c->second;
    const auto t = stamps.find(stem);
    if (!stamps.empty() && t == stamps.end()) {
      ThrowFileError(root / "rgb.txt", "has no timestamp for frame " + stem);
    }
    f.timestamp_s = stamps.empty() ? index : t->second;
    ++index;
    dataset->frames.push_back(f);
  }
}

DatasetKind Detect(const fs::path& root) {
  if (fs::is_regular_file(root / "associations.txt")) {
    const auto lines = IndexLines(root / "associations.txt");
    if (!lines.empty() && lines[0].second.size() == 4 && LooksLikeDepthPath(lines[0].second[1])) {
      return DatasetKind::kIclNuim;
    }
    return DatasetKind::kTum;
  }
  if (fs::is_regular_file(root / "camera.json")) return DatasetKind::kSequence;
  if (fs::is_regular_file(root / "depth.txt") && fs::is_regular_file(root / "rgb.txt")) {
    return DatasetKind::kTum;
  }
  if (fs::is_directory(root / "rgb") && fs::is_directory(root / "depth")) {
    return fs::is_regular_file(root / "rgb.txt") ? DatasetKind::kSequence : DatasetKind::kCodedVo;
  }
  ThrowFileError(root,
                 "not a dataset folder (no associations.txt, rgb.txt + depth.txt, camera.json, "
                 "or rgb/ + depth/)");
}

}  // namespace

DatasetKind ParseDatasetKind(const std::string& name) {
  if (name == "auto") return DatasetKind::kAuto;
  if (name == "sequence") return DatasetKind::kSequence;
  if (name == "tum") return DatasetKind::kTum;
  if (name == "icl-nuim") return DatasetKind::kIclNuim;
  if (name == "codedvo") return DatasetKind::kCodedVo;
  throw Error("--dataset: expected auto, sequence, tum, icl-nuim or codedvo, got '" + name + "'");
}

std::string DatasetKindName(DatasetKind kind) {
  switch (kind) {
    case DatasetKind::kAuto:
      return "auto";
    case DatasetKind::kSequence:
      return "sequence";
    case DatasetKind::kTum:
      return "tum";
    case DatasetKind::kIclNuim:
      return "icl-nuim";
    case DatasetKind::kCodedVo:
      return "codedvo";
  }
  return "auto";
}

std::vector<std::pair<double, std::string>> ReadTumIndex(const fs::path& path) {
  std::vector<std::pair<double, std::string>> entries;
  for (const auto& [line, fields] : IndexLines(path)) {
    if (fields.size() != 2) {
      ThrowLine(path, line,
                "expected 2 fields 'timestamp path', found " + std::to_string(fields.size()));
    }
    entries.emplace_back(ParseTime(fields[0], path, line), fields[1]);
  }
  if (entries.empty()) ThrowFileError(path, "index lists no files");
  return entries;
}

std::vector<TumAssociationLine> ReadTumAssociations(const fs::path& path) {
  std::vector<TumAssociationLine> out;
  for (const auto& [line, f] : IndexLines(path)) {
    if (f.size() != 4) {
      ThrowLine(path, line,
                "expected 4 fields 't1 path1 t2 path2', found " + std::to_string(f.size()));
    }
    const double t1 = ParseTime(f[0], path, line), t2 = ParseTime(f[2], path, line);
    const bool first_depth = LooksLikeDepthPath(f[1]), second_depth = LooksLikeDepthPath(f[3]);
    if (first_depth == second_depth) {
      ThrowLine(path, line,
                "cannot tell the depth column: exactly one path must start with depth/");
    }
    out.push_back(first_depth ? TumAssociationLine{t2, f[3], t1, f[1]}
                              : TumAssociationLine{t1, f[1], t2, f[3]});
  }
  if (out.empty()) ThrowFileError(path, "lists no frames");
  return out;
}

RgbdDataset OpenRgbdDataset(const fs::path& root, DatasetKind kind) {
  if (!fs::is_directory(root)) ThrowFileError(root, "dataset folder not found");
  RgbdDataset dataset;
  dataset.root = root;
  dataset.kind = kind == DatasetKind::kAuto ? Detect(root) : kind;
  switch (dataset.kind) {
    case DatasetKind::kTum:
    case DatasetKind::kIclNuim:
      dataset.depth_scale = 5000.0;
      ReadTumLike(&dataset);
      break;
    case DatasetKind::kSequence:
      dataset.depth_scale = 5000.0;
      ReadFolderLike(&dataset, {".exr", ".png"});
      break;
    case DatasetKind::kCodedVo:
      dataset.depth_scale = 1000.0;
      ReadFolderLike(&dataset, {".png", ".exr"});
      break;
    case DatasetKind::kAuto:
      break;
  }
  if (dataset.kind == DatasetKind::kIclNuim) {
    dataset.reflect_ground_truth = true;
    dataset.has_intrinsics = true;
    dataset.intrinsics = IclNuimIntrinsics();
  }
  if (fs::is_regular_file(root / "groundtruth.txt")) dataset.groundtruth = root / "groundtruth.txt";
  if (dataset.frames.empty()) ThrowFileError(root, "dataset lists no frames");
  return dataset;
}

Trajectory ReflectIclNuim(const Trajectory& trajectory) {
  const Eigen::Matrix3d s = Eigen::Vector3d(1, -1, 1).asDiagonal();
  Trajectory out = trajectory;
  for (StampedPose& pose : out.poses) {
    Eigen::Isometry3d t = pose.WorldFromCam();
    Eigen::Isometry3d reflected = Eigen::Isometry3d::Identity();
    reflected.linear() = s * t.linear() * s;
    reflected.translation() = s * t.translation();
    pose = MakeStampedPose(pose.timestamp_s, reflected);
  }
  return out;
}

Trajectory ReadDatasetGroundTruth(const RgbdDataset& dataset) {
  if (dataset.groundtruth.empty()) ThrowFileError(dataset.root, "has no groundtruth.txt");
  Trajectory gt = ReadTumTrajectory(dataset.groundtruth);
  return dataset.reflect_ground_truth ? ReflectIclNuim(gt) : gt;
}

PinholeIntrinsics IclNuimIntrinsics() {
  return {481.20, 480.0, 319.5, 239.5};
}

}  // namespace codedvo
