// The depth net in libtorch (evaluator/depthnet/torch_training.h) through the training run of
// training_run.h: a tiny net overfits a synthetic coded sequence on the CPU, a seed repeats a
// run byte for byte, a resumed run (Adam's state restored) equals an uninterrupted one, saved
// nets predict what they did, and the BatchNorm-folded prediction equals the module's own.
#include "evaluator/depthnet/torch_training.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "core/atomic_file.h"
#include "core/depth_io.h"
#include "core/image_io.h"
#include "core/sequence_folder.h"
#include "evaluator/depthnet/training_run.h"
#include "tests/core/test_dir.h"
#include "tests/test_util.h"

namespace codedvo::depthnet {
namespace {

namespace fs = std::filesystem;

DepthNetMaker TorchMaker() {
  DepthNetMaker maker;
  maker.create = [](const DepthNetSpec& spec) { return std::make_unique<TorchDepthNet>(spec); };
  maker.load = [](const fs::path& file) { return LoadTorchDepthNet(file); };
  return maker;
}

// A synthetic coded sequence of 32x32 frames: a fronto-parallel plane at 1..4 m behind a
// nearer square, "coded" by a box blur of radius round(d - 1) pixels (a stand-in for the phase
// mask's depth-dependent PSF) of a striped texture.
void WriteCodedSequence(const fs::path& root, int frames) {
  for (int i = 0; i < frames; ++i) {
    const float plane_m = 1.0f + 3.0f * i / std::max(1, frames - 1);
    Image depth(32, 32, 1, plane_m), sharp(32, 32, 3), coded(32, 32, 3);
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x) {
        if (x >= 8 + i && x < 20 + i && y >= 10 && y < 22) depth.At(x, y) = 1.2f;
        for (int c = 0; c < 3; ++c)
          sharp.At(x, y, c) = ((x / 2 + y / 3 + c) % 2) ? 0.8f : 0.2f;
      }
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x) {
        const int r = static_cast<int>(std::lround(depth.At(x, y) - 1.0f));
        for (int c = 0; c < 3; ++c) {
          float sum = 0;
          int n = 0;
          for (int dy = -r; dy <= r; ++dy)
            for (int dx = -r; dx <= r; ++dx) {
              const int sx = std::clamp(x + dx, 0, 31), sy = std::clamp(y + dy, 0, 31);
              sum += sharp.At(sx, sy, c), ++n;
            }
          coded.At(x, y, c) = sum / n;
        }
      }
    const std::string stem = FrameStem(i);
    WriteImage(root / "rgb" / (stem + ".png"), sharp);
    WriteImage(root / "Codedphasecam-27Layered" / (stem + ".png"), coded);
    WriteDepth(root / "depth" / (stem + ".exr"), depth, 5000.0);
  }
}

TrainingOptions Tiny(int epochs, uint64_t seed) {
  TrainingOptions o;
  o.net.unet.width = 4;
  o.net.learning_rate = 1e-2;
  o.net.loss.kind = LossKind::kL1;
  o.net.seed = seed;
  o.batch = 2;
  o.epochs = epochs;
  return o;
}

TEST(TorchTraining, ImagesBecomeChannelsFirstBatchesAndBack) {
  Image a(3, 2, 3), b(3, 2, 3, 1.0f);
  a.At(2, 1, 1) = 0.5f;
  const torch::Tensor t = ImagesToTensor({&a, &b});
  EXPECT_EQ(t.sizes(), (std::vector<int64_t>{2, 3, 2, 3}));
  EXPECT_EQ(t[0][1][1][2].item<float>(), 0.5f);
  EXPECT_EQ(t[1][2][0][0].item<float>(), 1.0f);
  const std::vector<Image> back = TensorToImages(t.slice(1, 1, 2));
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].channels, 1);
  EXPECT_EQ(back[0].At(2, 1), 0.5f);
  Image c(4, 2, 3);
  EXPECT_EQ(testing::ErrorOf([&] {
              ImagesToTensor({&a, &c});
            }),
            "depth net: a batch mixes sizes (3x2 and 4x2)");
}

TEST(TorchTraining, ATinyNetOverfitsASyntheticCodedSequenceWithinAMinute) {
  torch::set_num_threads(1);
  testing::TempDir dir;
  WriteCodedSequence(dir.path() / "seq", 6);
  const auto start = std::chrono::steady_clock::now();
  // One batch of all six frames, unflipped: plain gradient descent on a fixed set.
  TrainingOptions o = Tiny(150, 1);
  o.net.unet.width = 8;
  o.net.learning_rate = 3e-3;
  o.batch = 6;
  o.flip = false;
  const TrainingRunSummary s =
      StartTraining(o, {dir.path() / "seq"}, {}, dir.path() / "run", TorchMaker(), nullptr, {});
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double first = s.log.front().train_loss, last = s.log.back().train_loss;
  EXPECT_LE(last, first / 10.0) << first << " -> " << last;
  EXPECT_LT(seconds, 60.0);
  // The net tells the square at 1.2 m from a plane at 4 m in a frame it trained on.
  LoadedDepthNet best = LoadTorchDepthNet(dir.path() / "run" / "best.pt");
  const Image coded = ReadImage(dir.path() / "seq" / "Codedphasecam-27Layered" / "000005.png");
  const Image depth = best.net->Predict({coded})[0];
  EXPECT_NEAR(depth.At(18, 16), 1.2f, 0.4f);
  EXPECT_NEAR(depth.At(28, 4), 4.0f, 0.6f);
}

TEST(TorchTraining, TheSameSeedAndThreadsWriteTheSameBytesAndResumingChangesNothing) {
  torch::set_num_threads(1);
  testing::TempDir dir;
  WriteCodedSequence(dir.path() / "seq", 3);
  const fs::path seq = dir.path() / "seq";
  const DepthNetMaker maker = TorchMaker();
  StartTraining(Tiny(2, 5), {seq}, {}, dir.path() / "a", maker, nullptr, {});
  StartTraining(Tiny(2, 5), {seq}, {}, dir.path() / "b", maker, nullptr, {});
  StartTraining(Tiny(2, 6), {seq}, {}, dir.path() / "c", maker, nullptr, {});
  StartTraining(Tiny(1, 5), {seq}, {}, dir.path() / "d", maker, nullptr, {});
  ResumeTraining(dir.path() / "d", 2, maker, nullptr, {});
  const std::string a = ReadTextFile(dir.path() / "a" / "last.pt");
  EXPECT_GT(a.size(), 10000u);
  EXPECT_EQ(a, ReadTextFile(dir.path() / "b" / "last.pt"));
  EXPECT_NE(a, ReadTextFile(dir.path() / "c" / "last.pt"));
  EXPECT_EQ(a, ReadTextFile(dir.path() / "d" / "last.pt"));
  EXPECT_EQ(ReadTextFile(dir.path() / "a" / "log.csv"), ReadTextFile(dir.path() / "d" / "log.csv"));
}

TEST(TorchTraining, ASavedNetPredictsWhatItDid) {
  torch::set_num_threads(1);
  testing::TempDir dir;
  DepthNetSpec spec;
  spec.unet.width = 4;
  TorchDepthNet net(spec);
  NetSample sample{Image(20, 18, 3, 0.3f), Image(20, 18, 1, 2.0f)};
  net.TrainStep({&sample});
  const Image input(20, 18, 3, 0.7f);
  const std::vector<Image> before = net.Predict({input});
  net.Save(dir.path() / "m.pt", {{"net", spec.ToJson()}, {"note", "x"}}, false);
  LoadedDepthNet loaded = LoadTorchDepthNet(dir.path() / "m.pt");
  EXPECT_FALSE(loaded.had_optimiser);
  EXPECT_EQ(loaded.info["note"], "x");
  EXPECT_EQ(loaded.net->Predict({input})[0].pixels, before[0].pixels);
  EXPECT_EQ(loaded.net->ParameterCount(), UNetParameterCount(spec.unet));
  WriteTextFileAtomically(dir.path() / "bad.pt", "not a model");
  EXPECT_NE(testing::ErrorOf([&] {
              LoadTorchDepthNet(dir.path() / "bad.pt");
            }).find("bad.pt: cannot read the model"),
            std::string::npos);
}

TEST(TorchTraining, FoldedBatchNormPredictsAsTheModuleInEvalMode) {
  torch::set_num_threads(1);
  DepthNetSpec spec;
  spec.unet.width = 8;
  TorchDepthNet net(spec);
  {  // Running statistics and affine terms far from their initial 0, 1.
    torch::NoGradGuard no_grad;
    torch::manual_seed(11);
    for (auto& item : net.net()->named_buffers())
      if (item.key().find("running_mean") != std::string::npos)
        item.value().uniform_(-0.5, 0.5);
      else if (item.key().find("running_var") != std::string::npos)
        item.value().uniform_(0.2, 2.0);
    for (auto& item : net.net()->named_parameters())
      if (item.key().find(".bias") != std::string::npos) item.value().uniform_(-0.2, 0.2);
  }
  Image input(40, 30, 3);  // Padded to 48 x 32 inside.
  for (size_t i = 0; i < input.pixels.size(); ++i)
    input.pixels[i] = static_cast<float>((i * 37) % 101) / 100.0f;
  const Image folded = net.Predict({input})[0];
  const Image plain = net.PredictUnfolded({input})[0];
  ASSERT_EQ(folded.pixels.size(), plain.pixels.size());
  double max_diff = 0, max_value = 0;
  for (size_t i = 0; i < plain.pixels.size(); ++i) {
    max_diff = std::max(max_diff, double(std::abs(folded.pixels[i] - plain.pixels[i])));
    max_value = std::max(max_value, double(std::abs(plain.pixels[i])));
  }
  EXPECT_LT(max_diff, 1e-5) << "largest output " << max_value;
  EXPECT_GT(max_value, 1e-3);
}

TEST(TorchTraining, SetLearningRateSetsAdamsStepSize) {
  torch::set_num_threads(1);
  DepthNetSpec spec;
  spec.unet.width = 4;
  spec.learning_rate = 1e-2;
  TorchDepthNet net(spec);
  std::vector<torch::Tensor> before;
  for (const torch::Tensor& p : net.net()->parameters())
    before.push_back(p.detach().clone());
  NetSample sample{Image(32, 32, 3), Image(32, 32, 1, 2.0f)};
  for (size_t i = 0; i < sample.input.pixels.size(); ++i)
    sample.input.pixels[i] = static_cast<float>((i * 37) % 101) / 100.0f;
  net.SetLearningRate(1e-5);
  net.TrainStep({&sample});
  // Adam's first step moves each weight by lr g / (|g| + eps): at most lr, and lr where the
  // gradient is far above eps, so the largest move is the rate set, not the spec's 1e-2 (up to
  // float rounding of the weights).
  double largest = 0;
  const std::vector<torch::Tensor> after = net.net()->parameters();
  for (size_t i = 0; i < after.size(); ++i)
    largest = std::max(largest, (after[i] - before[i]).abs().max().item<double>());
  EXPECT_LE(largest, 1.01e-5);
  EXPECT_GE(largest, 0.99e-5);
}

}  // namespace
}  // namespace codedvo::depthnet
