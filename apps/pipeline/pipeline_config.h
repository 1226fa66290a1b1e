// The configuration of `codedvo bench` (issue 13): which scenes, and how each stage renders,
// codes, trains and tracks. A profile gives the defaults (quick: CPU, minutes; paper: the
// CodedVO paper's settings, Shah et al., RA-L 2024, Sec. IV); a JSON file (bench/paper.json)
// overrides them key by key, and an unknown key is an error that names it.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "core/option_table.h"
#include "evaluator/depthnet/training_run.h"
#include "renderer/handheld_trajectory.h"

namespace codedvo::apps {

struct PipelineConfig {
  // Scenes: builtin:NAME or glTF files. Training sequences, then test sequences.
  std::vector<std::string> train_scenes = {"builtin:livingroom"};
  std::vector<std::string> test_scenes = {"builtin:diningroom", "builtin:corridor"};
  // Render (renderer/README.md): ICL-NUIM's camera scaled to width x height, builtin:handheld
  // trajectories, Blender's material model (UMD-CodedVO was rendered in Blender).
  int width = 160;         // Image width, pixels.
  int height = 120;        // Image height, pixels.
  int train_frames = 384;  // Frames of each training sequence.
  int test_frames = 48;    // Frames of each test sequence.
  int spp = 8;             // Samples per pixel (denoised: the renderer bench's advice).
  bool denoise = true;     // Denoise the renderings (renderer/denoiser.h).
  int seed = 1;            // Seed of the scenes, trajectories, samples and nets.
  // The training sequences' builtin:handheld views (the test sequences keep its defaults):
  // camera heights above the floor, the lowest pitch, the nearest look-at target, the distance
  // kept from geometry, and the path's seed (-1: seed). Lower, steeper views at nearer targets
  // bring the training depths down to the near layers, where the bank's PSFs change fastest:
  // with these, 27 % of the training room's pixels lie under 1.5 m (3 % with builtin:handheld's
  // defaults, which the paper profile keeps; path seed 1 gives 9 %). README: with them both
  // depth claims held in 3 of 3 net seeds, by about one seed std.
  std::array<double, 2> train_view_height_m = {0.5, 1.6};
  double train_view_pitch_min_deg = -60.0;
  double train_view_target_min_m = 0.5;
  double train_view_clearance_m = 0.2;
  int train_view_seed = 3;
  // The training paths' frame rate: at fewer frames per second the same frames spread over a
  // longer walk, so a training sequence sees more of its room from more directions (at 30 fps,
  // 384 frames are 13 s: about four look-at targets). The test sequences keep 30.
  double train_view_fps = 30.0;
  // Code (optics/coded_image.h): the bank and model every sequence is coded with.
  std::string bank;               // PSF bank (.npy or .exr); empty: the published CodedVO bank.
  std::string model = "layered";  // Coding model: layered (the paper's) or linear.
  // Sensor pixel pitch over the bank's (optics/psf_resample.h): the bank's kernels integrated
  // over pixels this many times larger. 1: the bank's own pixels.
  double pixel_pitch_ratio = 1.0;
  // Train (evaluator/depthnet): the three nets of the paper's tables.
  int net_width = 16;  // U-Net width (the paper's: 64).
  int epochs = 48;     // Training epochs.
  int batch = 8;       // Batch size.
  // Training crop width, height in pixels (0 0: whole frames, the paper's), and whether it sits
  // at a random place per sample and epoch (else the centre). The quick profile's random 64 x 64
  // crops give many distinct samples per frame and make the nets read local cues (the coded
  // blur) rather than learn the training room's layout.
  std::array<int, 2> crop = {64, 64};
  bool random_crop = true;
  double learning_rate = 1e-3;  // Adam's step size (the paper's 1e-4 is for 80 epochs).
  // Adam's step size over the epochs (evaluator/depthnet/training_run.h): "constant" (the
  // paper's) or "cosine", decaying it towards 0. With cosine the quick profile's net seed 1 fit
  // the training room better and the test rooms worse (coded L_dw delta1 0.18 against 0.28).
  depthnet::LearningRateSchedule lr_schedule = depthnet::LearningRateSchedule::kConstant;
  // Photometric augmentation (evaluator/depthnet/training_run.h): per-channel gains in
  // [1 - jitter, 1 + jitter] per sample and epoch; 0: none (the paper's).
  double photometric_jitter = 0.0;
  int net_seed = -1;  // Initial weights and sample order; -1: seed (one seed for all).
  // Track (odometry/): trials per sequence and method; the median is reported.
  int trials = 3;
  // The ORB-SLAM2 peer's build (Table III's check column): "auto" uses the one `make bench`
  // made (BUILD/bench-cache/orbslam2/ORB_SLAM2) if it is there; "" runs none; else its folder.
  std::string orbslam2 = "auto";

  // The profile's defaults: "quick" or "paper". Throws naming the profile otherwise.
  static PipelineConfig ForProfile(const std::string& profile);
  // The builtin:handheld options of the training (train true) or test sequences.
  renderer::HandheldOptions Handheld(bool train) const;
  // Throws codedvo::Error naming the first field that is wrong.
  void Check() const;
  // Every field: JSON keys ("scenes.train", "render.width", ...), help and defaults.
  static OptionTable<PipelineConfig> Table();
};

// The profiles' names.
inline const std::vector<std::string> kPipelineProfiles = {"quick", "paper"};

}  // namespace codedvo::apps
