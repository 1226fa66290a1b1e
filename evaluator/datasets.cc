#include "evaluator/datasets.h"

#include <cmath>
#include <map>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/sequence_folder.h"
#include "core/tum_index.h"
#include "evaluator/association.h"

namespace codedvo {
namespace fs = std::filesystem;
namespace {

fs::path MustExist(const fs::path& root, const std::string& relative, const fs::path& index) {
  const fs::path path = root / relative;
  if (!fs::is_regular_file(path))
    ThrowFileError(index, "listed file " + path.string() + " is missing");
  return path;
}

fs::path FileForStem(const fs::path& dir, const std::string& stem) {
  for (const char* ext : {".png", ".exr"}) {
    const fs::path path = dir / (stem + ext);
    if (fs::is_regular_file(path)) return path;
  }
  return {};
}

// TUM folder without associations.txt: associate rgb.txt with depth.txt as associate.py does.
RgbdDataset AssociateTumIndices(const fs::path& root, std::vector<double>* timestamps) {
  const auto rgb = ReadTumIndex(root / "rgb.txt");
  const auto depth = ReadTumIndex(root / "depth.txt");
  std::vector<double> rgb_t, depth_t;
  for (const auto& r : rgb)
    rgb_t.push_back(r.first);
  for (const auto& d : depth)
    depth_t.push_back(d.first);
  RgbdDataset listing;
  listing.root = root;
  listing.layout = "tum";
  listing.depth_scale = 5000.0;
  for (const auto& [i, j] : AssociateTimestamps(rgb_t, depth_t, AssociationOptions{})) {
    RgbdFrameFiles f;
    f.rgb = MustExist(root, rgb[i].second, root / "rgb.txt");
    f.depth = MustExist(root, depth[j].second, root / "depth.txt");
    f.stem = f.rgb.stem().string();
    listing.frames.push_back(f);
    timestamps->push_back(rgb_t[i]);
  }
  if (listing.frames.empty()) ThrowFileError(root / "depth.txt", "no depth frame matches rgb.txt");
  return listing;
}

DatasetKind Detect(const fs::path& root) {
  // Our sequence folders carry a TUM associations.txt too; camera.json identifies them.
  if (fs::is_regular_file(SequenceFolder{root}.CameraJson())) return DatasetKind::kSequence;
  if (fs::is_regular_file(root / "associations.txt")) {
    const bool depth_first = ReadTumAssociations(root / "associations.txt").front().depth_first;
    return depth_first ? DatasetKind::kIclNuim : DatasetKind::kTum;
  }
  if (fs::is_regular_file(root / "depth.txt") && fs::is_regular_file(root / "rgb.txt")) {
    return DatasetKind::kTum;
  }
  return DatasetKind::kCodedVo;
}

// camera.json's intrinsics {fx, fy, cx, cy} (pixels), checked by core's reader.
void ReadSequenceIntrinsics(const fs::path& path, EvalDataset* dataset) {
  const CameraIntrinsics k = ReadSequenceCamera(path).intrinsics;
  dataset->intrinsics = {k.fx, k.fy, k.cx, k.cy};
  dataset->has_intrinsics = true;
}

// The coded folder to score: the one named, else the first of SequenceFolder::CodedFolders
// (linear before layered, fewer layers first); empty if there is none.
fs::path ChooseCodedFolder(const fs::path& root, const std::string& name) {
  if (!name.empty()) {
    int layers = 0;
    std::string model;
    if (!ParseCodedFolderName(name, &layers, &model))
      throw Error("coded folder '" + name + "' is not of the form Codedphasecam-<D>Linear or " +
                  "Codedphasecam-<D>Layered");
    if (!fs::is_directory(root / name)) ThrowFileError(root / name, "coded folder not found");
    return root / name;
  }
  const std::vector<fs::path> found = SequenceFolder{root}.CodedFolders();
  return found.empty() ? fs::path() : found.front();
}

}  // namespace

EvalDataset OpenEvalDataset(const fs::path& root, DatasetKind kind,
                            const std::string& coded_folder) {
  if (!fs::is_directory(root)) ThrowFileError(root, "dataset folder not found");
  EvalDataset dataset;
  dataset.kind = kind == DatasetKind::kAuto ? Detect(root) : kind;
  const bool tum_like = dataset.kind == DatasetKind::kTum || dataset.kind == DatasetKind::kIclNuim;
  if (tum_like && !fs::is_regular_file(root / "associations.txt")) {
    dataset.listing = AssociateTumIndices(root, &dataset.timestamps_s);
  } else {
    dataset.listing = ListRgbdFrames(root);
    if (fs::is_regular_file(root / "associations.txt")) {
      for (const TumAssociationLine& line : ReadTumAssociations(root / "associations.txt"))
        dataset.timestamps_s.push_back(line.rgb_timestamp_s);
    } else if (fs::is_regular_file(root / "rgb.txt")) {
      std::map<std::string, double> stamps;
      for (const auto& [t, path] : ReadTumIndex(root / "rgb.txt"))
        stamps[fs::path(path).stem().string()] = t;
      for (const RgbdFrameFiles& f : dataset.listing.frames) {
        const auto it = stamps.find(f.stem);
        if (it == stamps.end())
          ThrowFileError(root / "rgb.txt", "has no timestamp for frame " + f.stem);
        dataset.timestamps_s.push_back(it->second);
      }
    } else {
      for (size_t i = 0; i < dataset.listing.frames.size(); ++i)
        dataset.timestamps_s.push_back(static_cast<double>(i));
    }
    if (dataset.timestamps_s.size() != dataset.listing.frames.size()) {
      ThrowFileError(root / "associations.txt", "frame count differs from the folder listing");
    }
  }
  dataset.coded_folder = ChooseCodedFolder(root, coded_folder);
  for (const RgbdFrameFiles& f : dataset.listing.frames) {
    dataset.coded.push_back(
        dataset.coded_folder.empty() ? fs::path() : FileForStem(dataset.coded_folder, f.stem));
  }
  if (tum_like) dataset.listing.depth_scale = 5000.0;
  if (dataset.kind == DatasetKind::kIclNuim) {
    dataset.reflect_ground_truth = true;
    dataset.has_intrinsics = true;
    dataset.intrinsics = IclNuimIntrinsics();
  }
  const SequenceFolder folder{root};
  if (dataset.kind == DatasetKind::kSequence && fs::is_regular_file(folder.CameraJson())) {
    ReadSequenceIntrinsics(folder.CameraJson(), &dataset);
  }
  if (fs::is_regular_file(root / kGroundTruthFile)) dataset.groundtruth = root / kGroundTruthFile;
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

Trajectory ReadDatasetGroundTruth(const EvalDataset& dataset) {
  if (dataset.groundtruth.empty()) ThrowFileError(dataset.listing.root, "has no groundtruth.txt");
  Trajectory gt = ReadTumTrajectory(dataset.groundtruth);
  return dataset.reflect_ground_truth ? ReflectIclNuim(gt) : gt;
}

PinholeIntrinsics IclNuimIntrinsics() {
  return {481.20, 480.0, 319.5, 239.5};
}

}  // namespace codedvo
