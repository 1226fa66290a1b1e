// The depth net's training runs and predictions without libtorch
// (evaluator/depthnet/training_run.h, prediction.h), with a stand-in net: the epoch plan, crops
// and flips, the run's files and best.pt's choice, a resumed run equal to an uninterrupted one,
// the bad inputs found before the first step, and the prediction folders and files.
#include "evaluator/depthnet/training_run.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <set>

#include "core/atomic_file.h"
#include "core/depth_io.h"
#include "core/image_io.h"
#include "core/json_fields.h"
#include "core/sequence_folder.h"
#include "evaluator/depthnet/prediction.h"
#include "tests/core/test_dir.h"
#include "tests/test_util.h"

namespace codedvo::depthnet {
namespace {

namespace fs = std::filesystem;
using testing::ErrorOf;

// A net of one number, the depth it predicts everywhere, moved halfway to each batch's mean
// depth by a step; its loss is the batch's mean |d - value| over valid pixels. Its files are
// JSON: the value, the info, and whether the "optimiser" (the step count) was saved.
class ConstantNet final : public DepthNet {
 public:
  double value = 0.0;
  int steps = 0;
  std::vector<int> batch_sizes;
  std::shared_ptr<std::vector<double>> learning_rates;      // If set, each SetLearningRate call's.
  std::shared_ptr<std::vector<std::vector<float>>> inputs;  // If set, each input's pixel (0, 0).

  double TrainStep(const std::vector<const NetSample*>& batch) override {
    double sum = 0, error = 0;
    int count = 0;
    for (const NetSample* s : batch) {
      if (inputs)
        inputs->push_back({s->input.At(0, 0, 0), s->input.At(0, 0, 1), s->input.At(0, 0, 2)});
    }
    for (const NetSample* s : batch)
      for (float d : s->depth_m.pixels)
        if (d > 0) sum += d, error += std::abs(d - value), ++count;
    value += 0.5 * (sum / count - value);
    ++steps;
    batch_sizes.push_back(static_cast<int>(batch.size()));
    return error / count;
  }
  void SetLearningRate(double learning_rate) override {
    if (learning_rates) learning_rates->push_back(learning_rate);
  }
  std::vector<Image> Predict(const std::vector<Image>& inputs) override {
    std::vector<Image> out;
    for (const Image& in : inputs)
      out.push_back(Image(in.width, in.height, 1, static_cast<float>(value - in.At(0, 0, 0))));
    return out;
  }
  void Save(const fs::path& file, const nlohmann::json& info, bool with_optimiser) override {
    nlohmann::json j = {{"value", value}, {"info", info}};
    if (with_optimiser) j["steps"] = steps;
    WriteTextFileAtomically(file, j.dump());
  }
  int64_t ParameterCount() const override { return 1; }
};

DepthNetMaker ConstantMaker() {
  DepthNetMaker maker;
  maker.create = [](const DepthNetSpec&) { return std::make_unique<ConstantNet>(); };
  maker.load = [](const fs::path& file) {
    const nlohmann::json j = ReadJsonFile(file.string());
    auto net = std::make_unique<ConstantNet>();
    net->value = j.at("value");
    LoadedDepthNet loaded;
    loaded.had_optimiser = j.contains("steps");
    if (loaded.had_optimiser) net->steps = j.at("steps");
    loaded.info = j.at("info");
    loaded.net = std::move(net);
    return loaded;
  };
  return maker;
}

// Scores from a script, one per epoch, recording what it was given.
class ScriptedScorer final : public DepthScorer {
 public:
  std::vector<double> l1_lt3, l1;  // l1: 1 if empty.
  int frames = 0, takes = 0;
  std::set<int> widths;  // Of the frames scored.
  void Add(const Image& gt, const Image& pred, const std::string&) override {
    EXPECT_EQ(gt.width, pred.width);
    widths.insert(gt.width);
    ++frames;
  }
  ValidationScores Take() override {
    ValidationScores s;
    s.l1 = l1.empty() ? 1.0 : l1.at(takes);
    s.l1_lt3 = l1_lt3.at(takes++);
    s.delta1 = 0.5;
    return s;
  }
};

// A sequence folder of `frames` w x h frames: rgb/, one coded folder, depth/ EXR with depth
// 1 + frame / 4 m.
void WriteSequence(const fs::path& root, int frames, int w = 24, int h = 20) {
  for (int i = 0; i < frames; ++i) {
    const std::string stem = FrameStem(i);
    WriteImage(root / "rgb" / (stem + ".png"), Image(w, h, 3, 0.5f));
    WriteImage(root / "Codedphasecam-27Layered" / (stem + ".png"), Image(w, h, 3, 0.25f));
    WriteDepth(root / "depth" / (stem + ".exr"), Image(w, h, 1, 1.0f + i / 4.0f), 5000.0);
  }
}

TrainingOptions Options(int epochs) {
  TrainingOptions o;
  o.epochs = epochs;
  o.batch = 2;
  o.net.seed = 3;
  return o;
}

TEST(TrainingRun, EpochPlansArePermutationsFromTheSeedAndEpochAlone) {
  const auto a = EpochPlan(50, 7, 2, true);
  EXPECT_EQ(a, EpochPlan(50, 7, 2, true));
  EXPECT_NE(a, EpochPlan(50, 7, 3, true));
  EXPECT_NE(a, EpochPlan(50, 8, 2, true));
  std::set<int> indices;
  int flips = 0;
  for (const auto& [index, flip] : a)
    indices.insert(index), flips += flip;
  EXPECT_EQ(indices.size(), 50u);
  EXPECT_EQ(*indices.rbegin(), 49);
  EXPECT_GT(flips, 10);
  EXPECT_LT(flips, 40);
  for (const auto& [index, flip] : EpochPlan(50, 7, 2, false))
    EXPECT_FALSE(flip);
}

TEST(TrainingRun, CropsAreCentredAsTorchvisionsAndFlipsMirror) {
  Image image(7, 6, 1);
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 7; ++x)
      image.At(x, y) = 10.0f * y + x;
  // left = round(3 / 2) = 2 (half to even), top = round(3 / 2) = 2.
  const Image crop = CenterCrop(image, 4, 3, "f");
  EXPECT_EQ(crop.width, 4);
  EXPECT_EQ(crop.At(0, 0), 22.0f);
  EXPECT_EQ(crop.At(3, 2), 45.0f);
  // left = round(5 / 2) = 2, top = round(1 / 2) = 0.
  EXPECT_EQ(CenterCrop(image, 2, 5, "f").At(0, 0), 2.0f);
  EXPECT_EQ(CenterCrop(image, 0, 0, "f").pixels, image.pixels);
  EXPECT_EQ(ErrorOf([&] { CenterCrop(image, 8, 6, "f.png"); }),
            "f.png: 7x6 is smaller than the crop 8x6 (--size)");
  FlipLeftRight(&image);
  EXPECT_EQ(image.At(0, 1), 16.0f);
  EXPECT_EQ(image.At(6, 1), 10.0f);
  EXPECT_EQ(image.At(3, 1), 13.0f);
}

TEST(TrainingRun, CropsSitWhereTheirPlaceSays) {
  Image image(7, 6, 1);
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 7; ++x)
      image.At(x, y) = 10.0f * y + x;
  EXPECT_EQ(Crop(image, 4, 3, {0.0, 0.0}, "f").At(0, 0), 0.0f);
  EXPECT_EQ(Crop(image, 4, 3, {1.0, 1.0}, "f").At(0, 0), 33.0f);  // left 3, top 3.
  EXPECT_EQ(Crop(image, 4, 3, {1.0, 1.0}, "f").At(3, 2), 56.0f);  // The last pixel.
  EXPECT_EQ(Crop(image, 4, 3, {0.4, 0.9}, "f").At(0, 0), 31.0f);  // round 1.2, round 2.7.
  EXPECT_EQ(Crop(image, 4, 3, {}, "f").pixels, CenterCrop(image, 4, 3, "f").pixels);
}

TEST(TrainingRun, RandomCropPlacesComeFromTheSeedAndEpochAndSpreadOverTheFrame) {
  const auto a = CropPlan(200, 7, 2);
  ASSERT_EQ(a.size(), 200u);
  int left_low = 0, left_high = 0, top_low = 0, top_high = 0;
  for (const CropPlace& p : a) {
    ASSERT_GE(p.left, 0.0);
    ASSERT_LT(p.left, 1.0);
    ASSERT_GE(p.top, 0.0);
    ASSERT_LT(p.top, 1.0);
    left_low += p.left < 0.25;
    left_high += p.left > 0.75;
    top_low += p.top < 0.25;
    top_high += p.top > 0.75;
  }
  // Uniform: about 50 of 200 in each quarter.
  for (int count : {left_low, left_high, top_low, top_high}) {
    EXPECT_GT(count, 25);
    EXPECT_LT(count, 75);
  }
  const auto b = CropPlan(200, 7, 2);
  const auto c = CropPlan(200, 7, 3);
  const auto d = CropPlan(200, 8, 2);
  EXPECT_EQ(a[5].left, b[5].left);
  EXPECT_EQ(a[5].top, b[5].top);
  EXPECT_NE(a[5].left, c[5].left);
  EXPECT_NE(a[5].left, d[5].left);
}

TEST(TrainingRun, RandomCropsTrainOnPartsOfFramesAndValidateOnWholeOnes) {
  testing::TempDir dir;
  WriteSequence(dir.path() / "train", 4);
  WriteSequence(dir.path() / "val", 2);
  ScriptedScorer scorer;
  scorer.l1_lt3 = {0.5, 0.4};
  TrainingOptions o = Options(2);
  o.size = {16, 16};
  o.random_crop = true;
  StartTraining(o, {dir.path() / "train"}, {dir.path() / "val"}, dir.path() / "run",
                ConstantMaker(), &scorer, {});
  EXPECT_EQ(scorer.widths, std::set<int>{24});  // Whole 24 x 20 frames, not 16 x 16 crops.
  o.size = {0, 0};
  EXPECT_EQ(ErrorOf([&] { o.Check(); }),
            "training options: random_crop needs a crop size (size, --size WxH)");
}

TEST(TrainingRun, WritesTheRunsFilesAndKeepsTheBestEpoch) {
  testing::TempDir dir;
  WriteSequence(dir.path() / "train", 5);
  WriteSequence(dir.path() / "val", 3);
  ScriptedScorer scorer;
  scorer.l1_lt3 = {0.5, 0.3, 0.4};
  std::vector<std::string> lines;
  TrainingHooks hooks;
  hooks.report = [&](const std::string& line) { lines.push_back(line); };
  TrainingOptions o = Options(3);
  o.size = {16, 16};
  const fs::path run = dir.path() / "run";
  const TrainingRunSummary s = StartTraining(o, {dir.path() / "train"}, {dir.path() / "val"}, run,
                                             ConstantMaker(), &scorer, hooks);
  EXPECT_EQ(s.epochs_this_call, 3);
  EXPECT_EQ(s.samples_per_epoch, 5);
  EXPECT_EQ(scorer.frames, 9);
  EXPECT_EQ(scorer.widths, std::set<int>{16});  // Centre crops, as trained.
  ASSERT_EQ(s.log.size(), 3u);
  EXPECT_TRUE(s.log[0].best);
  EXPECT_TRUE(s.log[1].best);
  EXPECT_FALSE(s.log[2].best);
  const nlohmann::json config = ReadJsonFile((run / "config.json").string());
  EXPECT_EQ(config["options"]["net"]["loss"]["normalisation"], "weights");
  EXPECT_EQ(config["options"]["input"], "coded");
  EXPECT_EQ(config["options"]["size"], nlohmann::json({16, 16}));
  EXPECT_EQ(config["data"][0], (dir.path() / "train").string());
  EXPECT_EQ(config["parameters"], 1);
  const std::string log = ReadTextFile(run / "log.csv");
  EXPECT_EQ(log.substr(0, log.find('\n')),
            "epoch,train_loss,val_l1_m,val_l1_lt3_m,val_delta1,best");
  EXPECT_NE(log.find("\n2,"), std::string::npos);
  EXPECT_NE(log.find(",1,0.3,0.5,1\n"), std::string::npos) << log;  // Epoch 2.
  EXPECT_NE(log.find(",1,0.4,0.5,0\n"), std::string::npos) << log;  // Epoch 3.
  // best.pt is epoch 2's net, without the optimiser; last.pt is epoch 3's, with it.
  const nlohmann::json best = ReadJsonFile((run / "best.pt").string());
  const nlohmann::json last = ReadJsonFile((run / "last.pt").string());
  EXPECT_EQ(best["info"]["epochs_done"], 2);
  EXPECT_FALSE(best.contains("steps"));
  EXPECT_EQ(last["info"]["epochs_done"], 3);
  EXPECT_EQ(last["steps"], 9);  // 3 batches of 2, 2, 1 per epoch.
  EXPECT_EQ(last["info"]["input"], "coded");
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[1].substr(0, 12), "epoch 2/3: l");
  EXPECT_NE(lines[1].find("l1<3m 0.3000 m"), std::string::npos) << lines[1];
  EXPECT_NE(lines[1].find("(best)"), std::string::npos);
  // A second start into the same folder is refused.
  EXPECT_NE(ErrorOf([&] {
              StartTraining(o, {dir.path() / "train"}, {}, run, ConstantMaker(), &scorer, hooks);
            }).find("last.pt: the run folder holds a run already: continue it with --resume"),
            std::string::npos);
}

TEST(TrainingRun, UntilAnEpochCanBeScoredBestPtFollowsTheLatest) {
  testing::TempDir dir;
  WriteSequence(dir.path() / "train", 2);
  WriteSequence(dir.path() / "val", 1);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  ScriptedScorer scorer;
  scorer.l1_lt3 = {nan, nan, nan, nan, nan};
  scorer.l1 = {nan, nan, 0.7, nan, 0.8};  // No valid pixel in epochs 1, 2 and 4.
  const TrainingRunSummary s =
      StartTraining(Options(5), {dir.path() / "train"}, {dir.path() / "val"}, dir.path() / "run",
                    ConstantMaker(), &scorer, {});
  std::vector<bool> best;
  for (const EpochRecord& r : s.log)
    best.push_back(r.best);
  EXPECT_EQ(best, (std::vector<bool>{true, true, true, false, false}));
  EXPECT_EQ(ReadJsonFile((dir.path() / "run" / "best.pt").string())["info"]["epochs_done"], 3);
}

TEST(TrainingRun, AResumedRunWritesWhatAnUninterruptedOneDoes) {
  testing::TempDir dir;
  WriteSequence(dir.path() / "train", 5);
  const DepthNetMaker maker = ConstantMaker();
  StartTraining(Options(4), {dir.path() / "train"}, {}, dir.path() / "whole", maker, nullptr, {});
  StartTraining(Options(2), {dir.path() / "train"}, {}, dir.path() / "parts", maker, nullptr, {});
  const TrainingRunSummary s = ResumeTraining(dir.path() / "parts", 4, maker, nullptr, {});
  EXPECT_EQ(s.epochs_this_call, 2);
  EXPECT_EQ(s.log.size(), 4u);
  for (const char* file : {"log.csv", "last.pt", "best.pt", "config.json"})
    EXPECT_EQ(ReadTextFile(dir.path() / "whole" / file), ReadTextFile(dir.path() / "parts" / file))
        << file;
  // Without validation every epoch is the best so far.
  EXPECT_TRUE(s.log[3].best);
}

TEST(TrainingRun, TheCosineScheduleFallsFromTheLearningRateTowardsZero) {
  TrainingOptions o = Options(4);
  o.net.learning_rate = 0.01;
  for (int e = 0; e < 4; ++e)
    EXPECT_EQ(EpochLearningRate(o, e), 0.01) << e;  // constant, the default.
  o.lr_schedule = LearningRateSchedule::kCosine;
  // lr0 (1 + cos(pi e / 4)) / 2: 1, (2 + sqrt 2) / 4, 1/2, (2 - sqrt 2) / 4 of lr0.
  EXPECT_DOUBLE_EQ(EpochLearningRate(o, 0), 0.01);
  EXPECT_DOUBLE_EQ(EpochLearningRate(o, 1), 0.01 * (2 + std::sqrt(2.0)) / 4);
  EXPECT_DOUBLE_EQ(EpochLearningRate(o, 2), 0.005);
  EXPECT_DOUBLE_EQ(EpochLearningRate(o, 3), 0.01 * (2 - std::sqrt(2.0)) / 4);
  EXPECT_EQ(TrainingOptions::Table().ToJson(o)["lr_schedule"], "cosine");
  TrainingOptions read;
  TrainingOptions::Table().ReadJson({{"lr_schedule", "cosine"}}, "t.json", &read);
  EXPECT_EQ(read.lr_schedule, LearningRateSchedule::kCosine);
  EXPECT_NE(ErrorOf([&] {
              TrainingOptions::Table().ReadJson({{"lr_schedule", "step"}}, "t.json", &read);
            }).find("'step' is not one of constant, cosine"),
            std::string::npos);
}

TEST(TrainingRun, EachEpochTrainsAtItsScheduledRateAlsoWhenResumed) {
  testing::TempDir dir;
  WriteSequence(dir.path() / "train", 3);
  auto rates = std::make_shared<std::vector<double>>();
  DepthNetMaker maker = ConstantMaker();
  const auto load = maker.load;
  maker.create = [rates](const DepthNetSpec&) {
    auto net = std::make_unique<ConstantNet>();
    net->learning_rates = rates;
    return net;
  };
  maker.load = [rates, load](const fs::path& file) {
    LoadedDepthNet loaded = load(file);
    static_cast<ConstantNet&>(*loaded.net).learning_rates = rates;
    return loaded;
  };
  TrainingOptions o = Options(4);
  o.net.learning_rate = 0.01;
  o.lr_schedule = LearningRateSchedule::kCosine;
  StartTraining(o, {dir.path() / "train"}, {}, dir.path() / "run", maker, nullptr, {});
  ASSERT_EQ(rates->size(), 4u);  // Once per epoch, before its steps.
  for (int e = 0; e < 4; ++e)
    EXPECT_EQ((*rates)[e], EpochLearningRate(o, e)) << e;
  // Resumed at epoch 3 of 6: the schedule of 6 epochs from there on.
  rates->clear();
  o.epochs = 6;
  ResumeTraining(dir.path() / "run", 6, maker, nullptr, {});
  EXPECT_EQ(*rates, (std::vector<double>{EpochLearningRate(o, 4), EpochLearningRate(o, 5)}));
}

TEST(TrainingRun, GainsComeFromTheSeedAndEpochWithinTheJitterAndClip) {
  const auto a = GainPlan(200, 3, 0.3, 7, 2);
  EXPECT_EQ(GainPlan(200, 3, 0.3, 7, 2), a);
  EXPECT_NE(GainPlan(200, 3, 0.3, 7, 3), a);
  EXPECT_NE(GainPlan(200, 3, 0.3, 8, 2), a);
  double low = 2, high = 0;
  for (const std::vector<float>& g : a) {
    ASSERT_EQ(g.size(), 3u);
    EXPECT_NE(g[0], g[1]);  // Each channel its own gain.
    for (float v : g)
      low = std::min(low, double(v)), high = std::max(high, double(v));
  }
  EXPECT_GE(low, 0.7f);
  EXPECT_LE(high, 1.3f);
  EXPECT_LT(low, 0.72);  // 600 draws reach both ends.
  EXPECT_GT(high, 1.28);
  Image image(2, 1, 3, 0.5f);
  image.At(1, 0, 2) = 0.9f;
  ApplyGains({0.5f, 1.0f, 1.5f}, &image);
  EXPECT_EQ(image.pixels, (std::vector<float>{0.25f, 0.5f, 0.75f, 0.25f, 0.5f, 1.0f}));
  EXPECT_NE(ErrorOf([&] { ApplyGains({1.0f}, &image); }).find("1 gains for an image of 3"),
            std::string::npos);
}

TEST(TrainingRun, PhotometricJitterScalesTheInputsAloneInThePlansOrder) {
  testing::TempDir dir;
  WriteSequence(dir.path() / "train", 5);
  auto inputs = std::make_shared<std::vector<std::vector<float>>>();
  DepthNetMaker maker = ConstantMaker();
  maker.create = [inputs](const DepthNetSpec&) {
    auto net = std::make_unique<ConstantNet>();
    net->inputs = inputs;
    return net;
  };
  TrainingOptions o = Options(2);
  o.photometric_jitter = 0.5;
  StartTraining(o, {dir.path() / "train"}, {}, dir.path() / "jitter", maker, nullptr, {});
  ASSERT_EQ(inputs->size(), 10u);
  const float coded = 64 / 255.0f;  // WriteSequence's coded images, 0.25 as 8 bits.
  for (int epoch = 0; epoch < 2; ++epoch) {
    const auto gains = GainPlan(5, 3, 0.5, o.net.seed, epoch);
    for (int i = 0; i < 5; ++i)
      for (int c = 0; c < 3; ++c)
        EXPECT_FLOAT_EQ((*inputs)[epoch * 5 + i][c], coded * gains[i][c]) << epoch << " " << i;
  }
  // The depths, the order and so the net are those of a run without jitter.
  StartTraining(Options(2), {dir.path() / "train"}, {}, dir.path() / "plain", ConstantMaker(),
                nullptr, {});
  EXPECT_EQ(ReadJsonFile((dir.path() / "jitter" / "last.pt").string())["value"],
            ReadJsonFile((dir.path() / "plain" / "last.pt").string())["value"]);
  o.photometric_jitter = 1.0;
  EXPECT_NE(ErrorOf([&] { o.Check(); }).find("photometric_jitter must be in [0, 1), got 1"),
            std::string::npos);
}

TEST(TrainingRun, AModelSavedBeforeAnOptionExistedResumesWithItsDefault) {
  testing::TempDir dir;
  WriteSequence(dir.path() / "train", 2);
  const fs::path run = dir.path() / "run";
  StartTraining(Options(1), {dir.path() / "train"}, {}, run, ConstantMaker(), nullptr, {});
  // As written before lr_schedule was an option: neither file names it.
  nlohmann::json last = ReadJsonFile((run / "last.pt").string());
  nlohmann::json config = ReadJsonFile((run / "config.json").string());
  ASSERT_EQ(last["info"]["options"].erase("lr_schedule"), 1u);
  ASSERT_EQ(config["options"].erase("lr_schedule"), 1u);
  WriteTextFileAtomically(run / "last.pt", last.dump());
  WriteTextFileAtomically(run / "config.json", config.dump());
  EXPECT_EQ(ResumeTraining(run, 2, ConstantMaker(), nullptr, {}).log.size(), 2u);
  // Another value than the model's is still refused.
  config["options"]["lr_schedule"] = "cosine";
  WriteTextFileAtomically(run / "config.json", config.dump());
  EXPECT_NE(ErrorOf([&] {
              ResumeTraining(run, 3, ConstantMaker(), nullptr, {});
            }).find("was trained with other options than"),
            std::string::npos);
}

TEST(TrainingRun, BadInputIsFoundBeforeTheFirstStep) {
  testing::TempDir dir;
  WriteSequence(dir.path() / "a", 3, 24, 20);
  WriteSequence(dir.path() / "b", 2, 32, 20);
  fs::create_directories(dir.path() / "empty");
  int created = 0;
  DepthNetMaker maker = ConstantMaker();
  maker.create = [&created](const DepthNetSpec&) {
    ++created;
    return std::make_unique<ConstantNet>();
  };
  auto start = [&](const TrainingOptions& o, std::vector<fs::path> data,
                   std::vector<fs::path> val) {
    return ErrorOf([&] { StartTraining(o, data, val, dir.path() / "run", maker, nullptr, {}); });
  };
  const fs::path a = dir.path() / "a", b = dir.path() / "b";
  EXPECT_NE(start(Options(1), {a, b}, {})
                .find(b.string() + ": frames are 32x20 but " + a.string() +
                      "'s are 24x20: crop both with --size WxH"),
            std::string::npos);
  TrainingOptions crop = Options(1);
  crop.size = {24, 24};
  EXPECT_EQ(start(crop, {a}, {}), a.string() + ": frames are 24x20, smaller than --size 24x24");
  EXPECT_NE(start(Options(1), {a}, {dir.path() / "empty"}).find("empty"), std::string::npos);
  EXPECT_EQ(start(Options(1), {}, {}), "training: no training folder (--data)");
  fs::remove(a / "Codedphasecam-27Layered" / "000001.png");
  EXPECT_EQ(start(Options(1), {a}, {}), (a / "Codedphasecam-27Layered" / "000001.png").string() +
                                            ": the frame's coded image is missing");
  EXPECT_EQ(created, 0);
  EXPECT_FALSE(fs::exists(dir.path() / "run"));
  EXPECT_NE(ErrorOf([&] {
              ResumeTraining(dir.path() / "run", 0, maker, nullptr, {});
            }).find("config.json: not found: nothing to resume"),
            std::string::npos);
}

TEST(Prediction, FramesComeFromTheModelsInputFolderOrAPlainFolder) {
  testing::TempDir dir;
  WriteSequence(dir.path() / "seq", 3);
  PredictionFrames coded = ListPredictionFrames(dir.path() / "seq", InputKind::kCoded, "");
  EXPECT_TRUE(coded.sequence_folder);
  EXPECT_EQ(coded.folder, dir.path() / "seq" / "Codedphasecam-27Layered");
  EXPECT_EQ(coded.stems, (std::vector<std::string>{"000000", "000001", "000002"}));
  EXPECT_EQ(ListPredictionFrames(dir.path() / "seq", InputKind::kAif, "").folder,
            dir.path() / "seq" / "rgb");
  const fs::path plain = dir.path() / "plain";
  for (const char* stem : {"10", "9", "100"})
    WriteImage(plain / (std::string(stem) + ".png"), Image(8, 8, 3, 0.5f));
  PredictionFrames frames = ListPredictionFrames(plain, InputKind::kCoded, "");
  EXPECT_FALSE(frames.sequence_folder);
  EXPECT_EQ(frames.stems, (std::vector<std::string>{"9", "10", "100"}));
  WriteImage(plain / "9.exr", Image(8, 8, 3, 0.5f));
  EXPECT_NE(ErrorOf([&] {
              ListPredictionFrames(plain, InputKind::kCoded, "");
            }).find(": two images of frame 9"),
            std::string::npos);
  fs::remove(plain / "9.exr");
  WriteImage(plain / "11.png", Image(8, 8, 1, 0.5f));
  EXPECT_EQ(ErrorOf([&] { ListPredictionFrames(plain, InputKind::kCoded, ""); }),
            (plain / "11.png").string() + ": the net's input must have 3 channels (RGB), found 1");
  fs::create_directories(dir.path() / "none");
  EXPECT_EQ(
      ErrorOf([&] { ListPredictionFrames(dir.path() / "none", InputKind::kCoded, ""); }),
      (dir.path() / "none").string() + ": no images (.png, .exr, .jpg, .npy) to predict from");
}

TEST(Prediction, WritesExrAndPngDepthPerFrameWithNegativeAsInvalid) {
  testing::TempDir dir;
  const fs::path plain = dir.path() / "plain";
  WriteImage(plain / "a.png", Image(8, 6, 3, 0.0f));
  WriteImage(plain / "b.png", Image(8, 6, 3, 0.6f));
  WriteImage(plain / "c.png", Image(10, 6, 3, 0.2f));
  ConstantNet net;
  net.value = 0.5;
  std::vector<int> progress;
  PredictFrames(net, ListPredictionFrames(plain, InputKind::kAif, ""), dir.path() / "out", 4,
                [&](int done) { progress.push_back(done); });
  EXPECT_EQ(progress, (std::vector<int>{2, 3}));  // c is another size: its own batch.
  EXPECT_FLOAT_EQ(ReadDepth(dir.path() / "out" / "a.exr", 1).At(3, 3), 0.5f);
  EXPECT_EQ(ReadDepth(dir.path() / "out" / "a.png", 5000).At(3, 3), 0.5f);
  EXPECT_EQ(ReadDepth(dir.path() / "out" / "b.exr", 1).At(3, 3), 0.0f);  // 0.5 - 0.6 < 0.
  const Image c = ReadDepth(dir.path() / "out" / "c.png", 5000);
  EXPECT_EQ(c.width, 10);
  EXPECT_NEAR(c.At(0, 0), 0.3f, 1e-4);
}

}  // namespace
}  // namespace codedvo::depthnet
