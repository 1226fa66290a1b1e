// `codedvo train`'s work, without libtorch (the net is a DepthNet, depth_net.h): the released
// code's loop (trainer.py) over folders of training samples (training_data.h), with
// validation after every epoch and the run's files, each written atomically:
//   RUN/config.json  the options (TrainingOptions, the L_dw normalisation included), the data
//                    and validation folders, the net's parameter count;
//   RUN/log.csv      per epoch: the mean training loss and the validation l1, l1 < 3 m, delta1;
//   RUN/last.pt      the net and Adam's state after the last epoch (what --resume continues);
//   RUN/best.pt      the net of the epoch with the lowest validation l1 < 3 m (the released
//                    code's choice; l1 where no pixel is nearer than 3 m; the last epoch when
//                    there is no validation set).
// Epoch e visits the samples in an order and with left-right flips drawn from (seed, e) alone,
// so a resumed run repeats the epochs an uninterrupted one would have run, and the files hold
// no timings (they are the same bytes for the same inputs, seed and thread count).
// Adam's step size in epoch e (0-based) of E: the net's learning_rate lr0 throughout (constant,
// the released code's), or the cosine schedule of Loshchilov & Hutter, "SGDR", ICLR 2017,
// Eq. 5 with one cycle and eta_min 0, taken per epoch: lr0 (1 + cos(pi e / E)) / 2.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/option_table.h"
#include "evaluator/depthnet/depth_net.h"
#include "evaluator/depthnet/training_data.h"

namespace codedvo::depthnet {

// How Adam's step size changes over the epochs (above).
enum class LearningRateSchedule { kConstant, kCosine };

inline constexpr EnumEntry<LearningRateSchedule> kLearningRateScheduleNames[] = {
    {LearningRateSchedule::kConstant, "constant"}, {LearningRateSchedule::kCosine, "cosine"}};

struct TrainingOptions {
  DepthNetSpec net;                     // The U-Net, the loss, Adam's step size, the seed.
  InputKind input = InputKind::kCoded;  // coded (Codedphasecam-*) or aif (rgb/) input.
  std::string coded_folder;             // A Codedphasecam-* folder name; empty: each one's only.
  int batch = 3;                        // Samples per step (the paper's 3).
  int epochs = 80;                      // Passes over the training samples (the paper's 80).
  bool flip = true;                     // Flip each sample left-right with probability 1/2.
  std::array<int, 2> size = {0, 0};     // Crop width, height; 0 0: the data's own size.
  // Where the crop sits: false, the centre (the released code's); true, a new place per sample
  // and epoch (augmentation: more distinct samples per frame, and a net that must read local
  // cues such as the coded blur), while validation scores whole frames.
  bool random_crop = false;
  // Adam's step size over the epochs: constant (the paper's) or cosine, from net.learning_rate
  // down towards 0, so that the weights settle (in the quick bench profile they then fit the
  // training room closer and the unseen rooms worse: README).
  LearningRateSchedule lr_schedule = LearningRateSchedule::kConstant;
  // Photometric augmentation: each channel of each training input is scaled by its own gain,
  // drawn uniformly from [1 - jitter, 1 + jitter] per sample and epoch, then clipped to [0, 1]
  // (brightness and white balance change; a coded image's blur, which carries the depth, does
  // not). 0: none (the paper's). In [0, 1).
  double photometric_jitter = 0.0;
  // Throws naming the field unless batch >= 1, epochs >= 1, 0 <= photometric_jitter < 1, size is 0
  // 0 or two sides >= 16, random_crop has a size, coded_folder is empty or a
  // Codedphasecam-<D><Model> name, and as net does.
  void Check() const;
  // Every field, one line each: JSON keys (net's under "net."), help and flags.
  static OptionTable<TrainingOptions> Table();
};

// Validation figures of one epoch (NaN: not measured).
struct ValidationScores {
  double l1 = std::numeric_limits<double>::quiet_NaN();      // Mean |g - p|, metres.
  double l1_lt3 = std::numeric_limits<double>::quiet_NaN();  // The same where g < 3 m.
  double delta1 = std::numeric_limits<double>::quiet_NaN();  // Fraction with ratio < 1.25.
};

// {"l1", "l1_lt3", "delta1"}, NaN written as null (as log.csv's rows in last.pt's info).
nlohmann::json ValidationScoresJson(const ValidationScores& scores);

// Scores predictions frame by frame: the evaluator's depth metrics, passed in by apps (this
// target uses only core).
class DepthScorer {
 public:
  virtual ~DepthScorer() = default;
  // Adds one frame; context names it in errors.
  virtual void Add(const Image& gt_m, const Image& pred_m, const std::string& context) = 0;
  // The scores of the frames added since the last call, and starts again.
  virtual ValidationScores Take() = 0;
};

// Makes and reads nets: the libtorch module (depthnet_module.h) in the CLI, the net itself in
// tests.
struct DepthNetMaker {
  std::function<std::unique_ptr<DepthNet>(const DepthNetSpec&)> create;
  std::function<LoadedDepthNet(const std::filesystem::path&)> load;
};

// One row of log.csv.
struct EpochRecord {
  int epoch = 0;            // 1-based.
  double train_loss = 0.0;  // Mean of the epoch's batch losses.
  ValidationScores val;     // NaN without --val.
  bool best = false;        // best.pt holds this epoch's net.
};

struct TrainingRunSummary {
  std::vector<EpochRecord> log;  // Every epoch of the run, resumed ones included.
  int epochs_this_call = 0;      // Epochs trained by this call.
  int samples_per_epoch = 0;
  int64_t parameters = 0;
  double train_seconds = 0.0;        // This call's training steps (for samples per second).
  std::vector<double> step_seconds;  // Each step of this call: loading its batch, the step.
  double val_seconds = 0.0;
};

// What the caller sees while it runs.
struct TrainingHooks {
  bool progress_bar = false;                       // Draw core/progress.h's bar on stderr.
  std::function<void(const std::string&)> report;  // One line per epoch, if set.
};

// The run's file names.
inline constexpr char kRunConfigFile[] = "config.json";
inline constexpr char kRunLogFile[] = "log.csv";
inline constexpr char kRunLastModel[] = "last.pt";
inline constexpr char kRunBestModel[] = "best.pt";

// Starts a run in run_dir (which must not hold one: an error names last.pt and --resume) on the
// training folders data and the validation folders val. Every folder is listed and checked
// before the first step (training_data.h's errors, and a crop larger than a folder's frames, or
// training folders of different sizes without a crop). Then trains options.epochs epochs.
TrainingRunSummary StartTraining(const TrainingOptions& options,
                                 const std::vector<std::filesystem::path>& data,
                                 const std::vector<std::filesystem::path>& val,
                                 const std::filesystem::path& run_dir, const DepthNetMaker& maker,
                                 DepthScorer* scorer, const TrainingHooks& hooks);

// Continues the run in run_dir from last.pt (net and Adam's state) with its config.json, up to
// epochs in all (0: the config's). Throws naming the file if the run's files are missing or do
// not match each other.
TrainingRunSummary ResumeTraining(const std::filesystem::path& run_dir, int epochs,
                                  const DepthNetMaker& maker, DepthScorer* scorer,
                                  const TrainingHooks& hooks);

// Adam's step size in epoch (0-based) of options.epochs under options.lr_schedule (above).
double EpochLearningRate(const TrainingOptions& options, int epoch);

// The order of count samples in epoch (0-based) and each one's flip, from the seed alone.
std::vector<std::pair<int, bool>> EpochPlan(size_t count, uint64_t seed, int epoch, bool flip);

// The random crop places (TrainingOptions::random_crop) of the count samples of epoch, in
// EpochPlan's order, from the seed alone; a stream apart from EpochPlan's, so that turning
// random_crop on leaves the order and the flips as they were.
std::vector<CropPlace> CropPlan(size_t count, uint64_t seed, int epoch);

// The photometric gains (TrainingOptions::photometric_jitter) of the count samples of epoch, in
// EpochPlan's order, one per channel of channels, each in [1 - jitter, 1 + jitter], from the
// seed alone; a stream apart from EpochPlan's and CropPlan's.
std::vector<std::vector<float>> GainPlan(size_t count, int channels, double jitter, uint64_t seed,
                                         int epoch);

// Scales each channel c of image by gains[c] and clips to [0, 1].
void ApplyGains(const std::vector<float>& gains, Image* image);

}  // namespace codedvo::depthnet
