// Readers for the RGB-D datasets the paper uses, giving one list of frame files per sequence:
// - our sequence folders (docs/design.md): rgb/, depth/ (EXR metres or PNG x5000), coded folders,
//   rgb.txt (timestamps of the stems), groundtruth.txt;
// - TUM RGB-D (Sturm et al., IROS 2012): rgb.txt, depth.txt, groundtruth.txt, associations.txt
//   (rgb first), depth PNG x5000;
// - ICL-NUIM in its TUM-compatible form (Handa et al., ICRA 2014): associations.txt lists depth
//   first, timestamps are frame indices, depth PNG x5000, and the official intrinsics have
//   fy = -480. With the PNGs one uses fy = +480, which mirrors the camera's y axis, so the
//   ground truth must be mirrored too: T' = S T S with S = diag(1, -1, 1) (ReflectIclNuim);
// - CodedVO / NYU folders (Shah et al., RA-L 2024): rgb/, depth/ (PNG x1000 or Blender EXR),
//   Codedphasecam-<D><Model>/ (any bank size, either model), frames ordered by stem.
// Frame listing is core/rgbd_frames.h's (ListRgbdFrames); this file adds timestamps, coded
// images, ground truth and the ICL-NUIM fixes, and TUM folders that lack associations.txt.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "core/enum_names.h"
#include "core/rgbd_frames.h"
#include "core/trajectory.h"
#include "core/tum_index.h"

namespace codedvo {

enum class DatasetKind { kAuto, kSequence, kTum, kIclNuim, kCodedVo };

// The kinds' names (OpenEvalDataset's kind, EvalDataset.kind).
inline constexpr EnumEntry<DatasetKind> kDatasetKindNames[] = {{DatasetKind::kAuto, "auto"},
                                                               {DatasetKind::kSequence, "sequence"},
                                                               {DatasetKind::kTum, "tum"},
                                                               {DatasetKind::kIclNuim, "icl-nuim"},
                                                               {DatasetKind::kCodedVo, "codedvo"}};

// Name <-> value through kDatasetKindNames; throws "dataset kind 'x' is not one of auto, ...".
inline DatasetKind ParseDatasetKind(const std::string& name) {
  return ParseEnum(kDatasetKindNames, name, "dataset kind");
}
inline std::string DatasetKindName(DatasetKind kind) {
  return EnumName(kDatasetKindNames, kind);
}

struct PinholeIntrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;  // Pixels.
};

// A dataset as the evaluator sees it: core's frame listing (core/rgbd_frames.h) plus what
// scoring needs, per frame and per sequence.
struct EvalDataset {
  DatasetKind kind = DatasetKind::kAuto;     // Resolved kind, never kAuto.
  RgbdDataset listing;                       // Frames (rgb, depth by stem) and depth_scale.
  std::vector<double> timestamps_s;          // Per frame: rgb.txt / associations.txt (ICL-NUIM:
                                             // the frame index as stored), else the frame index.
  std::filesystem::path coded_folder;        // The Codedphasecam-<D><Model>/ folder scored, or
                                             // empty if the dataset has none.
  std::vector<std::filesystem::path> coded;  // Per frame: its image in coded_folder, empty where
                                             // absent.
  std::filesystem::path groundtruth;         // groundtruth.txt, or empty.
  bool reflect_ground_truth = false;         // ICL-NUIM: apply ReflectIclNuim.
  bool has_intrinsics = false;               // Whether intrinsics are known for the dataset.
  PinholeIntrinsics intrinsics;              // For use with the PNGs (ICL-NUIM: fy = +480;
                                             // sequence folders: camera.json's).
};

// Opens a sequence root. kAuto picks our sequence folder if camera.json exists (its
// intrinsics are read), ICL-NUIM if associations.txt lists depth first, TUM if it
// lists rgb first or if only rgb.txt and depth.txt exist (then associated as associate.py, max
// difference 0.02 s), else CodedVO / NYU. Forcing
// kIclNuim on an rgb-first folder still applies the ICL-NUIM fixes. coded_folder names the
// Codedphasecam-<D><Model> folder to use; empty picks the first that exists (linear before
// layered, fewer layers first). Throws naming the folder or index file:line for a missing
// folder, a malformed index, a listed file that is missing, or a bad coded_folder.
EvalDataset OpenEvalDataset(const std::filesystem::path& root, DatasetKind kind,
                            const std::string& coded_folder = "");

// The ground truth read the ICL-NUIM way: T' = S T S, S = diag(1, -1, 1), on every pose, which is
// t' = S t and R' = S R S. An involution: applying it twice gives the input back.
Trajectory ReflectIclNuim(const Trajectory& trajectory);

// The dataset's ground-truth trajectory, reflected for ICL-NUIM. Throws naming the folder when
// it has no groundtruth.txt.
Trajectory ReadDatasetGroundTruth(const EvalDataset& dataset);

// ICL-NUIM intrinsics for its 640x480 PNGs: fx = 481.20, fy = +480.0 (the official value is
// -480.0), cx = 319.5, cy = 239.5.
PinholeIntrinsics IclNuimIntrinsics();

}  // namespace codedvo
