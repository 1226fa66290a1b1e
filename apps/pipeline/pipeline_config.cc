// The pipeline's configuration; see pipeline_config.h.
#include "apps/pipeline/pipeline_config.h"

#include <cmath>

#include "core/error.h"

namespace codedvo::apps {

PipelineConfig PipelineConfig::ForProfile(const std::string& profile) {
  PipelineConfig c;
  if (profile == "quick") return c;
  Ensure(profile == "paper", "bench: profile '" + profile + "' is not one of quick, paper");
  // Sec. IV of the paper: 640 x 480, 1000 training frames per set, U-Net width 64, batch 3,
  // learning rate 1e-4, 80 epochs; ATE is the median of 5 trials.
  c.width = 640;
  c.height = 480;
  c.train_frames = 1000;
  c.test_frames = 300;
  c.net_width = 64;
  c.epochs = 80;
  c.batch = 3;
  c.crop = {0, 0};
  c.random_crop = false;
  c.learning_rate = 1e-4;
  c.trials = 5;
  const renderer::HandheldOptions handheld;  // UMD-CodedVO-style views for training too.
  c.train_view_height_m = {handheld.height_min_m, handheld.height_max_m};
  c.train_view_pitch_min_deg = handheld.pitch_min_deg;
  c.train_view_target_min_m = handheld.target_min_m;
  c.train_view_clearance_m = handheld.clearance_m;
  c.train_view_seed = -1;
  c.train_view_fps = handheld.fps;
  return c;
}

renderer::HandheldOptions PipelineConfig::Handheld(bool train) const {
  renderer::HandheldOptions h;
  h.seed = static_cast<uint64_t>(train && train_view_seed >= 0 ? train_view_seed : seed);
  if (!train) return h;
  h.height_min_m = train_view_height_m[0];
  h.height_max_m = train_view_height_m[1];
  h.pitch_min_deg = train_view_pitch_min_deg;
  h.target_min_m = train_view_target_min_m;
  h.clearance_m = train_view_clearance_m;
  h.fps = train_view_fps;
  return h;
}

void PipelineConfig::Check() const {
  Ensure(!train_scenes.empty(), "bench: scenes.train must name at least one scene");
  Ensure(!test_scenes.empty(), "bench: scenes.test must name at least one scene");
  Ensure(width >= 16 && width <= 8192 && height >= 16 && height <= 8192,
         "bench: render.width and render.height must be in [16, 8192]");
  Ensure(train_frames >= 1 && test_frames >= 1,
         "bench: render.train_frames and render.test_frames must be >= 1");
  Ensure(spp >= 1 && spp <= 65536, "bench: render.spp must be in [1, 65536]");
  Ensure(seed >= 0, "bench: seed must be >= 0");
  Ensure(train_view_seed >= -1, "bench: render.train_views.trajectory_seed must be >= -1");
  try {
    Handheld(true).Check();
  } catch (const Error& e) {
    throw Error(std::string("bench: render.train_views: ") + e.what());
  }
  Ensure(model == "layered" || model == "linear", "bench: code.model must be layered or linear");
  Ensure(std::isfinite(pixel_pitch_ratio) && pixel_pitch_ratio >= 1.0,
         "bench: code.pixel_pitch_ratio must be a number >= 1");
  Ensure(net_width >= 1 && net_width <= 256, "bench: train.width must be in [1, 256]");
  Ensure(epochs >= 1 && batch >= 1, "bench: train.epochs and train.batch must be >= 1");
  Ensure((crop[0] == 0 && crop[1] == 0) ||
             (crop[0] >= 16 && crop[1] >= 16 && crop[0] <= width && crop[1] <= height),
         "bench: train.crop must be 0 0 (whole frames) or at least 16 x 16 and within "
         "render.width x render.height");
  Ensure(!random_crop || crop[0] > 0, "bench: train.random_crop needs a train.crop size");
  Ensure(learning_rate > 0.0, "bench: train.learning_rate must be positive");
  Ensure(std::isfinite(photometric_jitter) && photometric_jitter >= 0 && photometric_jitter < 1,
         "bench: train.photometric_jitter must be in [0, 1)");
  Ensure(net_seed >= -1, "bench: train.seed must be >= 0 (or -1: the run's seed)");
  Ensure(trials >= 1, "bench: track.trials must be >= 1");
}

OptionTable<PipelineConfig> PipelineConfig::Table() {
  using C = PipelineConfig;
  OptionTable<C> t;
  t.Add("scenes.train", &C::train_scenes, "Training scenes (builtin:NAME or glTF)");
  t.Add("scenes.test", &C::test_scenes, "Test scenes (builtin:NAME or glTF)");
  t.Add("render.width", &C::width, "Image width, pixels");
  t.Add("render.height", &C::height, "Image height, pixels");
  t.Add("render.train_frames", &C::train_frames, "Frames of each training sequence");
  t.Add("render.test_frames", &C::test_frames, "Frames of each test sequence");
  t.Add("render.spp", &C::spp, "Samples per pixel");
  t.Add("render.denoise", &C::denoise, "Denoise the renderings");
  t.Add("render.train_views.height_m", &C::train_view_height_m,
        "Training views: lowest and highest camera height above the floor, metres");
  t.Add("render.train_views.pitch_min_deg", &C::train_view_pitch_min_deg,
        "Training views: lowest camera pitch, degrees (negative looks down, >= -60)");
  t.Add("render.train_views.target_min_m", &C::train_view_target_min_m,
        "Training views: nearest look-at target, metres");
  t.Add("render.train_views.clearance_m", &C::train_view_clearance_m,
        "Training views: distance kept from geometry, metres");
  t.Add("render.train_views.trajectory_seed", &C::train_view_seed,
        "Training views: seed of the path (-1: seed)");
  t.Add("render.train_views.fps", &C::train_view_fps,
        "Training views: frame rate of the path, frames per second (fewer: a longer walk)");
  t.Add("seed", &C::seed, "Seed of scenes, trajectories, samples and nets");
  t.Add("code.bank", &C::bank, "PSF bank file (empty: the published CodedVO bank)");
  t.Add("code.model", &C::model, "Coding model: layered or linear");
  t.Add("code.pixel_pitch_ratio", &C::pixel_pitch_ratio,
        "Sensor pixel pitch over the bank's, >= 1 (kernels integrated over larger pixels)");
  t.Add("train.width", &C::net_width, "U-Net width");
  t.Add("train.epochs", &C::epochs, "Training epochs");
  t.Add("train.batch", &C::batch, "Batch size");
  t.Add("train.crop", &C::crop, "Training crop width, height, pixels (0 0: whole frames)");
  t.Add("train.random_crop", &C::random_crop,
        "Crop at a random place per sample and epoch (false: the centre)");
  t.Add("train.learning_rate", &C::learning_rate, "Adam's learning rate");
  t.AddEnum(
      "train.lr_schedule", [](C& c) -> depthnet::LearningRateSchedule& { return c.lr_schedule; },
      depthnet::kLearningRateScheduleNames,
      "Learning rate over the epochs: constant, or cosine towards 0");
  t.Add("train.photometric_jitter", &C::photometric_jitter,
        "Per-channel input gains in [1 - jitter, 1 + jitter] per sample and epoch (0: none)");
  t.Add("train.seed", &C::net_seed,
        "Seed of the nets' weights and sample order (-1: seed); varies the nets alone");
  t.Add("track.trials", &C::trials, "Odometry trials per sequence and method (median reported)");
  t.Add("track.orbslam2", &C::orbslam2,
        "ORB-SLAM2 peer build for a check column: auto (make bench's, if built), a folder, or "
        "\"\" (none)");
  return t;
}

}  // namespace codedvo::apps
