// The depth net's training runs; see training_run.h.
#include "evaluator/depthnet/training_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/json_fields.h"
#include "core/progress.h"
#include "core/sequence_folder.h"

namespace codedvo::depthnet {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr char kRunFormat[] = "codedvo depth-net run 1";

std::string SizeText(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

// NaN as null, as nlohmann writes it; and back.
json Number(double value) {
  return std::isfinite(value) ? json(value) : json(nullptr);
}
double NumberOrNaN(const json& value) {
  return value.is_number() ? value.get<double>() : std::numeric_limits<double>::quiet_NaN();
}

json LogJson(const std::vector<EpochRecord>& log) {
  json rows = json::array();
  for (const EpochRecord& r : log)
    rows.push_back({{"epoch", r.epoch},
                    {"train_loss", Number(r.train_loss)},
                    {"val", ValidationScoresJson(r.val)},
                    {"best", r.best}});
  return rows;
}

std::vector<EpochRecord> LogFromJson(const json& rows) {
  std::vector<EpochRecord> log;
  for (const json& row : rows) {
    EpochRecord r;
    r.epoch = row.at("epoch").get<int>();
    r.train_loss = NumberOrNaN(row.at("train_loss"));
    r.val.l1 = NumberOrNaN(row.at("val").at("l1"));
    r.val.l1_lt3 = NumberOrNaN(row.at("val").at("l1_lt3"));
    r.val.delta1 = NumberOrNaN(row.at("val").at("delta1"));
    r.best = row.at("best").get<bool>();
    log.push_back(r);
  }
  return log;
}

std::string CsvNumber(double value) {
  if (!std::isfinite(value)) return "nan";
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", value);
  return text;
}

std::string LogCsv(const std::vector<EpochRecord>& log) {
  std::string csv = "epoch,train_loss,val_l1_m,val_l1_lt3_m,val_delta1,best\n";
  for (const EpochRecord& r : log)
    csv += std::to_string(r.epoch) + "," + CsvNumber(r.train_loss) + "," + CsvNumber(r.val.l1) +
           "," + CsvNumber(r.val.l1_lt3) + "," + CsvNumber(r.val.delta1) + "," +
           (r.best ? "1" : "0") + "\n";
  return csv;
}

// The figure best.pt minimises: l1 < 3 m, or l1 where that is undefined.
double BestScore(const ValidationScores& s) {
  return std::isfinite(s.l1_lt3) ? s.l1_lt3 : s.l1;
}

std::vector<std::string> PathStrings(const std::vector<fs::path>& paths) {
  std::vector<std::string> strings;
  for (const fs::path& p : paths)
    strings.push_back(p.string());
  return strings;
}

// A run's state: its options, its folders' samples, the net and the log so far.
struct Run {
  fs::path dir;
  TrainingOptions options;
  std::vector<fs::path> data_dirs, val_dirs;
  std::vector<TrainingSet> data, val;
  std::unique_ptr<DepthNet> net;
  std::vector<EpochRecord> log;
};

json ConfigJson(const Run& run) {
  return {{"format", kRunFormat},
          {"options", TrainingOptions::Table().ToJson(run.options)},
          {"data", PathStrings(run.data_dirs)},
          {"val", PathStrings(run.val_dirs)},
          {"parameters", run.net->ParameterCount()}};
}

// What last.pt and best.pt carry besides the weights: the spec Load builds the net from, the
// input kind and crop prediction needs, and the log (log.csv is written from it).
json ModelInfo(const Run& run) {
  return {{"format", kRunFormat},
          {kDepthNetSpecKey, run.options.net.ToJson()},
          {"input", EnumName(kInputKindNames, run.options.input)},
          {"size", run.options.size},
          {"epochs_done", static_cast<int>(run.log.size())},
          {"options", TrainingOptions::Table().ToJson(run.options)},
          {"log", LogJson(run.log)}};
}

// Lists every folder, then checks the crop against each and the training sizes against
// each other, so that no problem waits until the first step.
std::vector<TrainingSet> ListSets(const std::vector<fs::path>& dirs, const TrainingOptions& o,
                                  bool training) {
  std::vector<TrainingSet> sets;
  for (const fs::path& dir : dirs) {
    TrainingSet set = ListTrainingSet(dir, o.input, o.coded_folder);
    if (o.size[0] > 0 && (o.size[0] > set.width || o.size[1] > set.height))
      ThrowFileError(dir, "frames are " + SizeText(set.width, set.height) +
                              ", smaller than --size " + SizeText(o.size[0], o.size[1]));
    if (training && o.size[0] == 0 && !sets.empty() &&
        (set.width != sets[0].width || set.height != sets[0].height))
      ThrowFileError(dir, "frames are " + SizeText(set.width, set.height) + " but " +
                              sets[0].root.string() + "'s are " +
                              SizeText(sets[0].width, sets[0].height) +
                              ": crop both with --size WxH");
    sets.push_back(std::move(set));
  }
  return sets;
}

// The scores of the net on the validation sets, in batches of options.batch frames.
ValidationScores Validate(const Run& run, DepthScorer* scorer) {
  if (run.val.empty() || !scorer) return {};
  // Random crops train the net on parts of frames; it is scored on whole ones.
  const bool whole = run.options.random_crop;
  const int w = whole ? 0 : run.options.size[0], h = whole ? 0 : run.options.size[1];
  for (const TrainingSet& set : run.val)
    for (size_t first = 0; first < set.samples.size(); first += run.options.batch) {
      const size_t end = std::min(set.samples.size(), first + run.options.batch);
      std::vector<NetSample> samples;
      std::vector<Image> inputs;
      for (size_t i = first; i < end; ++i) {
        samples.push_back(LoadNetSample(set.samples[i], w, h));
        inputs.push_back(samples.back().input);
      }
      const std::vector<Image> predicted = run.net->Predict(inputs);
      for (size_t i = first; i < end; ++i)
        scorer->Add(samples[i - first].depth_m, predicted[i - first],
                    set.samples[i].image.string());
    }
  return scorer->Take();
}

std::string EpochLine(const EpochRecord& r, int epochs, bool validated) {
  char text[256];
  std::snprintf(text, sizeof text, "epoch %d/%d: loss %.5g", r.epoch, epochs, r.train_loss);
  std::string line = text;
  if (validated) {
    std::snprintf(text, sizeof text, "; val l1 %.4f m, l1<3m %.4f m, delta1 %.4f", r.val.l1,
                  r.val.l1_lt3, r.val.delta1);
    line += text;
  }
  return line + (r.best ? " (best)" : "");
}

// Writes the epoch's files: best.pt when it is the best so far, last.pt, then log.csv (from
// last.pt's log), each atomically.
void SaveEpoch(Run& run) {
  const json info = ModelInfo(run);
  if (run.log.back().best) run.net->Save(run.dir / kRunBestModel, info, false);
  run.net->Save(run.dir / kRunLastModel, info, true);
  WriteTextFileAtomically(run.dir / kRunLogFile, LogCsv(run.log));
}

// An epoch's random draws, each from (seed, epoch) alone: the order and flips, the crop places
// and the photometric gains (empty without jitter).
struct EpochDraws {
  std::vector<std::pair<int, bool>> plan;
  std::vector<CropPlace> places;
  std::vector<std::vector<float>> gains;
};

EpochDraws DrawEpoch(const TrainingOptions& o, size_t count, int epoch) {
  EpochDraws d;
  d.plan = EpochPlan(count, o.net.seed, epoch, o.flip);
  d.places = o.random_crop ? CropPlan(count, o.net.seed, epoch)
                           : std::vector<CropPlace>(count);  // Every one at the centre.
  if (o.photometric_jitter > 0)
    d.gains = GainPlan(count, o.net.unet.input_channels, o.photometric_jitter, o.net.seed, epoch);
  return d;
}

// The samples at plan positions [begin, end), cropped, flipped and scaled as drawn.
std::vector<NetSample> LoadBatch(const std::vector<const TrainingSample*>& samples,
                                 const EpochDraws& d, size_t begin, size_t end,
                                 const TrainingOptions& o) {
  std::vector<NetSample> batch;
  for (size_t i = begin; i < end; ++i) {
    batch.push_back(LoadNetSample(*samples[d.plan[i].first], o.size[0], o.size[1], d.places[i]));
    if (d.plan[i].second) {
      FlipLeftRight(&batch.back().input);
      FlipLeftRight(&batch.back().depth_m);
    }
    if (!d.gains.empty()) ApplyGains(d.gains[i], &batch.back().input);
  }
  return batch;
}

TrainingRunSummary TrainEpochs(Run& run, DepthScorer* scorer, const TrainingHooks& hooks) {
  std::vector<const TrainingSample*> samples;
  for (const TrainingSet& set : run.data)
    for (const TrainingSample& s : set.samples)
      samples.push_back(&s);
  const TrainingOptions& o = run.options;
  const int batches = static_cast<int>((samples.size() + o.batch - 1) / o.batch);
  const int first_epoch = static_cast<int>(run.log.size());
  TrainingRunSummary summary;
  summary.samples_per_epoch = static_cast<int>(samples.size());
  summary.parameters = run.net->ParameterCount();
  ProgressBar bar("train", std::max(0, o.epochs - first_epoch) * batches, hooks.progress_bar);
  double best = std::numeric_limits<double>::infinity();
  for (const EpochRecord& r : run.log)
    if (r.best && !run.val.empty() && !std::isnan(BestScore(r.val))) best = BestScore(r.val);
  int64_t samples_done = 0;
  for (int epoch = first_epoch; epoch < o.epochs; ++epoch) {
    run.net->SetLearningRate(EpochLearningRate(o, epoch));
    const EpochDraws draws = DrawEpoch(o, samples.size(), epoch);
    double total = 0.0;
    for (int b = 0; b < batches; ++b) {
      const auto batch_start = std::chrono::steady_clock::now();
      const std::vector<NetSample> batch =
          LoadBatch(samples, draws, size_t(b) * o.batch,
                    std::min(samples.size(), size_t(b + 1) * o.batch), o);
      std::vector<const NetSample*> pointers;
      for (const NetSample& s : batch)
        pointers.push_back(&s);
      const double loss = run.net->TrainStep(pointers);
      total += loss;
      samples_done += static_cast<int64_t>(batch.size());
      summary.step_seconds.push_back(SecondsSince(batch_start));
      summary.train_seconds += summary.step_seconds.back();
      char status[128];
      std::snprintf(status, sizeof status, "epoch %d/%d, loss %.4g, %.2f samples/s", epoch + 1,
                    o.epochs, loss, samples_done / std::max(summary.train_seconds, 1e-9));
      bar.SetStatus(status);
      bar.Advance();
    }
    const auto val_start = std::chrono::steady_clock::now();
    EpochRecord record;
    record.epoch = epoch + 1;
    record.train_loss = total / batches;
    record.val = Validate(run, scorer);
    summary.val_seconds += SecondsSince(val_start);
    const double score = BestScore(record.val);
    // Without validation, or while no epoch could be scored (no valid pixel), the latest.
    record.best = run.val.empty() || score < best || (std::isnan(score) && std::isinf(best));
    if (record.best && !run.val.empty() && !std::isnan(score)) best = score;
    run.log.push_back(record);
    SaveEpoch(run);
    ++summary.epochs_this_call;
    if (hooks.report) hooks.report(EpochLine(record, o.epochs, !run.val.empty()));
  }
  summary.log = run.log;
  return summary;
}

}  // namespace

nlohmann::json ValidationScoresJson(const ValidationScores& s) {
  return {{"l1", Number(s.l1)}, {"l1_lt3", Number(s.l1_lt3)}, {"delta1", Number(s.delta1)}};
}

void TrainingOptions::Check() const {
  net.Check();
  Ensure(batch >= 1, "training options: batch must be >= 1, got " + std::to_string(batch));
  Ensure(epochs >= 1, "training options: epochs must be >= 1, got " + std::to_string(epochs));
  int layers = 0;
  std::string model;
  Ensure(coded_folder.empty() || ParseCodedFolderName(coded_folder, &layers, &model),
         "training options: coded_folder '" + coded_folder +
             "' is not of the form Codedphasecam-<D>Linear or Codedphasecam-<D>Layered");
  const bool no_crop = size[0] == 0 && size[1] == 0;
  Ensure(no_crop || (size[0] >= kUNetSizeMultiple && size[1] >= kUNetSizeMultiple),
         "training options: size must be 0 0 (no crop) or two sides of at least 16 pixels, got " +
             SizeText(size[0], size[1]));
  Ensure(!random_crop || !no_crop,
         "training options: random_crop needs a crop size (size, --size WxH)");
  Ensure(std::isfinite(photometric_jitter) && photometric_jitter >= 0 && photometric_jitter < 1,
         "training options: photometric_jitter must be in [0, 1), got " +
             NumberText(photometric_jitter));
}

OptionTable<TrainingOptions> TrainingOptions::Table() {
  using O = TrainingOptions;
  OptionTable<O> t;
  t.Include(
      DepthNetSpec::Table(), [](O& o) -> DepthNetSpec& { return o.net; }, "net.");
  t.AddEnum(
      "input", [](O& o) -> InputKind& { return o.input; }, kInputKindNames,
      "Net input: coded (a Codedphasecam-* folder) or aif (rgb/, the paper's AiF baseline)");
  t.Add("coded_folder", &O::coded_folder,
        "Codedphasecam-* folder to train on (default: each data folder's only one)");
  t.Add("batch", &O::batch, "Samples per step");
  t.Add("epochs", &O::epochs, "Passes over the training samples");
  t.Add("flip", &O::flip, "Flip samples left-right at random (augmentation)");
  t.Add("size", &O::size, "Crop width and height, pixels (0 0: the data's size)");
  t.Add("random_crop", &O::random_crop,
        "Crop each sample at a random place per epoch (augmentation); false: the centre");
  t.Add("photometric_jitter", &O::photometric_jitter,
        "Scale each input channel by a gain in [1 - jitter, 1 + jitter] per sample and epoch "
        "(augmentation; 0: none)");
  t.AddEnum(
      "lr_schedule", [](O& o) -> LearningRateSchedule& { return o.lr_schedule; },
      kLearningRateScheduleNames,
      "Step size over the epochs: constant, or cosine from the learning rate towards 0");
  return t;
}

double EpochLearningRate(const TrainingOptions& options, int epoch) {
  const double lr = options.net.learning_rate;
  if (options.lr_schedule == LearningRateSchedule::kConstant) return lr;
  const double pi = std::acos(-1.0);
  return 0.5 * lr * (1.0 + std::cos(pi * epoch / options.epochs));
}

std::vector<std::pair<int, bool>> EpochPlan(size_t count, uint64_t seed, int epoch, bool flip) {
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(epoch) + 1);
  std::vector<int> order(count);
  std::iota(order.begin(), order.end(), 0);
  for (size_t i = count; i > 1; --i)  // Fisher-Yates with our own draws: the same everywhere.
    std::swap(order[i - 1], order[rng() % i]);
  std::vector<std::pair<int, bool>> plan;
  for (int index : order)
    plan.push_back({index, flip && (rng() & 1)});
  return plan;
}

std::vector<CropPlace> CropPlan(size_t count, uint64_t seed, int epoch) {
  // A stream apart from EpochPlan's: its seed mixed with another odd constant.
  std::mt19937_64 rng(seed * 0xD1B54A32D192ED03ull + static_cast<uint64_t>(epoch) + 1);
  std::vector<CropPlace> places(count);
  for (CropPlace& p : places) {
    p.left = static_cast<double>(rng() >> 11) / static_cast<double>(1ull << 53);
    p.top = static_cast<double>(rng() >> 11) / static_cast<double>(1ull << 53);
  }
  return places;
}

std::vector<std::vector<float>> GainPlan(size_t count, int channels, double jitter, uint64_t seed,
                                         int epoch) {
  // A third stream: the seed mixed with a third odd constant.
  std::mt19937_64 rng(seed * 0x8CB92BA72F3D8DD7ull + static_cast<uint64_t>(epoch) + 1);
  std::vector<std::vector<float>> gains(count, std::vector<float>(channels));
  for (std::vector<float>& sample : gains)
    for (float& g : sample) {
      const double u = static_cast<double>(rng() >> 11) / static_cast<double>(1ull << 53);
      g = static_cast<float>(1.0 + jitter * (2.0 * u - 1.0));
    }
  return gains;
}

void ApplyGains(const std::vector<float>& gains, Image* image) {
  Ensure(static_cast<int>(gains.size()) == image->channels,
         "photometric gains: " + std::to_string(gains.size()) + " gains for an image of " +
             std::to_string(image->channels) + " channels");
  for (size_t i = 0; i < image->pixels.size(); ++i) {
    float& v = image->pixels[i];
    v = std::clamp(v * gains[i % gains.size()], 0.0f, 1.0f);
  }
}

TrainingRunSummary StartTraining(const TrainingOptions& options, const std::vector<fs::path>& data,
                                 const std::vector<fs::path>& val, const fs::path& run_dir,
                                 const DepthNetMaker& maker, DepthScorer* scorer,
                                 const TrainingHooks& hooks) {
  options.Check();
  if (data.empty()) throw Error("training: no training folder (--data)");
  if (fs::exists(run_dir / kRunLastModel))
    ThrowFileError(run_dir / kRunLastModel,
                   "the run folder holds a run already: continue it with --resume, or choose "
                   "another --out");
  Run run;
  run.dir = run_dir;
  run.options = options;
  run.data_dirs = data;
  run.val_dirs = val;
  run.data = ListSets(data, options, true);
  run.val = ListSets(val, options, false);
  CreateFolder(run_dir);
  run.net = maker.create(options.net);
  WriteTextFileAtomically(run_dir / kRunConfigFile, ConfigJson(run).dump(2) + "\n");
  return TrainEpochs(run, scorer, hooks);
}

TrainingRunSummary ResumeTraining(const fs::path& run_dir, int epochs, const DepthNetMaker& maker,
                                  DepthScorer* scorer, const TrainingHooks& hooks) {
  const fs::path config_file = run_dir / kRunConfigFile;
  if (!fs::exists(config_file)) ThrowFileError(config_file, "not found: nothing to resume");
  const json config = ReadJsonFile(config_file.string());
  Run run;
  run.dir = run_dir;
  try {
    if (config.at("format") != kRunFormat) throw Error("not a depth-net run's config");
    TrainingOptions::Table().ReadJson(config.at("options"), config_file.string(), &run.options);
    for (const json& d : config.at("data"))
      run.data_dirs.push_back(d.get<std::string>());
    for (const json& d : config.at("val"))
      run.val_dirs.push_back(d.get<std::string>());
  } catch (const json::exception& e) {
    ThrowFileError(config_file, std::string("malformed run config: ") + e.what());
  }
  if (epochs > 0) run.options.epochs = epochs;
  run.options.Check();
  LoadedDepthNet loaded = maker.load(run_dir / kRunLastModel);
  if (!loaded.had_optimiser)
    ThrowFileError(run_dir / kRunLastModel, "holds no optimiser state, so it cannot be resumed");
  // Options added since the model was saved take their defaults (the behaviour it had).
  json saved_options = TrainingOptions::Table().ToJson(TrainingOptions());
  saved_options.merge_patch(loaded.info.value("options", json::object()));
  json config_options = TrainingOptions::Table().ToJson(run.options);
  saved_options.erase("epochs");
  config_options.erase("epochs");
  if (saved_options != config_options)
    ThrowFileError(run_dir / kRunLastModel,
                   "was trained with other options than " + config_file.string() + " holds");
  try {
    run.log = LogFromJson(loaded.info.at("log"));
  } catch (const json::exception& e) {
    ThrowFileError(run_dir / kRunLastModel, std::string("malformed training log: ") + e.what());
  }
  run.net = std::move(loaded.net);
  run.data = ListSets(run.data_dirs, run.options, true);
  run.val = ListSets(run.val_dirs, run.options, false);
  WriteTextFileAtomically(config_file, ConfigJson(run).dump(2) + "\n");
  return TrainEpochs(run, scorer, hooks);
}

}  // namespace codedvo::depthnet
