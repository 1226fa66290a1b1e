// The sequence folder (docs/design.md): the one owner of its layout. Every stage that reads or
// writes a sequence folder takes its names, the PNG depth scale, camera.json and the TUM index
// files from here, so a name changes in one place.
//
//   rgb/<stem>.png                 all-in-focus, sRGB 8-bit
//   linear/<stem>.exr              linear radiance R, G, B (610, 530, 470 nm), guard-padded
//   depth/<stem>.exr, .png         planar z-depth: float metres (Z) / uint16 metres x 5000
//   layers/<stem>.exr              per-pixel depth-layer samples (deep OpenEXR), guard-padded
//   albedo/, normal/<stem>.exr     optional first-hit guide buffers (render --aovs), guard-padded
//   Codedphasecam-<D><Model>/      coded images of a D-layer bank, Model = Linear | Layered
//   pred_depth_<run>/<stem>.exr    predicted metric depth
//   trajectories/<method>.txt      estimated trajectories (TUM)
//   groundtruth.txt, rgb.txt, depth.txt, associations.txt   TUM RGB-D index files
//   camera.json                    SequenceCamera below
// Frame stems are zero-padded 6-digit indices ("000042"), the same in every folder.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/trajectory.h"

namespace codedvo {

inline constexpr char kRgbFolder[] = "rgb";
inline constexpr char kLinearFolder[] = "linear";
inline constexpr char kDepthFolder[] = "depth";
inline constexpr char kLayersFolder[] = "layers";
inline constexpr char kAlbedoFolder[] = "albedo";
inline constexpr char kNormalFolder[] = "normal";
inline constexpr char kTrajectoriesFolder[] = "trajectories";
inline constexpr char kCameraJson[] = "camera.json";
inline constexpr char kGroundTruthFile[] = "groundtruth.txt";
inline constexpr char kRgbIndexFile[] = "rgb.txt";
inline constexpr char kDepthIndexFile[] = "depth.txt";
inline constexpr char kAssociationsFile[] = "associations.txt";
// depth/<stem>.png holds round(metres x kSequencePngDepthScale) (TUM / ICL-NUIM convention).
inline constexpr double kSequencePngDepthScale = 5000.0;

// Zero-padded 6-digit frame stem: 42 -> "000042". index must be >= 0.
std::string FrameStem(int index);

// CodedVO's coded-folder name for a bank of layer_count layers and a model named "linear" or
// "layered": "Codedphasecam-27Linear", "Codedphasecam-33Layered". Throws for another model.
std::string CodedFolderName(int layer_count, const std::string& model);

// Inverse of CodedFolderName: true and the layer count and model ("linear" / "layered") if name
// has that form, false otherwise.
bool ParseCodedFolderName(const std::string& name, int* layer_count, std::string* model);

// "pred_depth_<run>". run must be non-empty and use only letters, digits, '-', '_' and '.'
// (it names a folder); throws naming the run otherwise.
std::string PredDepthFolderName(const std::string& run);

// Paths of one sequence folder's files.
struct SequenceFolder {
  std::filesystem::path root;  // The sequence folder.

  std::filesystem::path Rgb(const std::string& stem) const;       // rgb/<stem>.png
  std::filesystem::path Linear(const std::string& stem) const;    // linear/<stem>.exr
  std::filesystem::path DepthExr(const std::string& stem) const;  // depth/<stem>.exr
  std::filesystem::path DepthPng(const std::string& stem) const;  // depth/<stem>.png
  std::filesystem::path Layers(const std::string& stem) const;    // layers/<stem>.exr
  std::filesystem::path Albedo(const std::string& stem) const;    // albedo/<stem>.exr
  std::filesystem::path Normal(const std::string& stem) const;    // normal/<stem>.exr
  std::filesystem::path CameraJson() const;                       // camera.json
  // Codedphasecam-<D><Model>/.
  std::filesystem::path CodedFolder(int layer_count, const std::string& model) const;
  // pred_depth_<run>/.
  std::filesystem::path PredDepthFolder(const std::string& run) const;
  // trajectories/<method>.txt.
  std::filesystem::path TrajectoryFile(const std::string& method) const;
  // The coded folders present, by model (linear first) then layer count; empty if none.
  std::vector<std::filesystem::path> CodedFolders() const;
};

// Pinhole intrinsics of the cropped images (rgb/, depth/); linear/ and layers/ are padded by
// guard_px on every side, with principal point (cx + guard_px, cy + guard_px).
struct CameraIntrinsics {
  int width = 0;     // Image width in pixels, without the guard band.
  int height = 0;    // Image height in pixels, without the guard band.
  double fx = 0.0;   // Focal length along x, pixels.
  double fy = 0.0;   // Focal length along y, pixels.
  double cx = 0.0;   // Principal point x, pixels (pixel centres at integers).
  double cy = 0.0;   // Principal point y, pixels.
  int guard_px = 0;  // Guard band of the padded folders, pixels per side.

  // Throws codedvo::Error "<context>: intrinsics.<field> ..." naming the first bad field.
  void Check(const std::string& context) const;
  // {"width", "height", "fx", "fy", "cx", "cy", "guard_px"}.
  nlohmann::json ToJson() const;
};

// camera.json: what a sequence folder holds and how it was made.
struct SequenceCamera {
  CameraIntrinsics intrinsics;         // Of rgb/ and depth/ (see CameraIntrinsics).
  double exposure = 1.0;               // rgb/ = sRGB(clamp(exposure x linear/)).
  std::vector<double> layer_depths_m;  // Bank depths of layers/, near to far; empty: none.
  bool aovs = false;                   // albedo/ and normal/ hold the renderer's guide buffers.
  int frames = 0;                      // Frames in the sequence.
  double fps = 0.0;                    // Frame rate of the trajectory (0 for one frame).
  std::string version;                 // codedvo version that wrote the folder.
  nlohmann::json source = nlohmann::json::object();  // How the frames were made (scene,
                                                     // trajectory, render options): the
                                                     // producer's, not interpreted here.

  // Throws codedvo::Error "<context>: <field> ..." naming the first bad field.
  void Check(const std::string& context) const;
  // The camera.json object: the fields above plus rendered_size, padded_folders,
  // cropped_folders and conventions, which follow from them.
  nlohmann::json ToJson() const;
  // Parses and checks a camera.json object; an unknown key, a missing required key
  // (intrinsics, frames) or a bad value is an error naming the key and context.
  static SequenceCamera FromJson(const nlohmann::json& json, const std::string& context);
};

// Reads and checks camera.json; throws naming the file.
SequenceCamera ReadSequenceCamera(const std::filesystem::path& path);

// Writes camera.json atomically. If the file exists with other contents, throws naming it (a
// folder holds one sequence); if it exists with the same contents, leaves it.
void WriteSequenceCamera(const std::filesystem::path& path, const SequenceCamera& camera);

// Writes groundtruth.txt, rgb.txt, depth.txt and associations.txt for the frames of poses
// (stem i for pose i, depth/ as PNG), atomically.
void WriteSequenceIndex(const std::filesystem::path& root, const Trajectory& poses);

}  // namespace codedvo
