// The U-Net's training loop (evaluator/depthnet/torch_training.h): samples loaded as tensors,
// a small net that learns a depth that its input shows, and seeded runs that repeat exactly.
#include "evaluator/depthnet/torch_training.h"

#include <gtest/gtest.h>

#include "core/depth_io.h"
#include "core/image_io.h"
#include "tests/core/test_dir.h"

namespace codedvo::depthnet {
namespace {

TEST(TorchTraining, SamplesLoadAsChannelsFirstTensorsInMetres) {
  testing::TempDir dir;
  Image image(5, 4, 3);
  for (int x = 0; x < 5; ++x)
    image.At(x, 2, 1) = x / 4.0f;
  WriteImage(dir.path() / "rgb.png", image);
  WriteDepth(dir.path() / "depth.png", Image(5, 4, 1, 2.5f), 1000.0);
  TrainingSample sample;
  sample.image = dir.path() / "rgb.png";
  sample.depth = dir.path() / "depth.png";
  sample.depth_scale = 1000.0;
  const SampleTensors t = LoadSample(sample);
  EXPECT_EQ(t.input.sizes(), (std::vector<int64_t>{3, 4, 5}));
  EXPECT_EQ(t.depth_m.sizes(), (std::vector<int64_t>{1, 4, 5}));
  EXPECT_FLOAT_EQ(t.input[1][2][3].item<float>(), 191.0f / 255.0f);  // round(0.75 x 255).
  EXPECT_FLOAT_EQ(t.input[0][2][3].item<float>(), 0.0f);
  EXPECT_FLOAT_EQ(t.depth_m[0][1][1].item<float>(), 2.5f);
}

// Depth 1..4 m that the input shows as its brightness, with a stripe pattern.
std::vector<SampleTensors> Synthetic() {
  std::vector<SampleTensors> samples;
  for (int i = 0; i < 4; ++i) {
    const torch::Tensor depth =
        torch::linspace(1.0, 4.0, 16).reshape({1, 1, 16}).expand({1, 16, 16});
    const torch::Tensor d = (i % 2 ? depth : depth.flip({2})).contiguous();
    const torch::Tensor input = ((d - 1.0) / 3.0).expand({3, 16, 16}).contiguous();
    samples.push_back({input, d});
  }
  return samples;
}

TrainerOptions Small(uint64_t seed) {
  TrainerOptions options;
  options.unet.width = 4;
  options.batch = 2;
  options.learning_rate = 1e-2;
  options.seed = seed;
  return options;
}

TEST(TorchTraining, ASmallNetLearnsTheDepthItsInputShows) {
  torch::set_num_threads(1);
  Trainer trainer(Small(1));
  const std::vector<SampleTensors> samples = Synthetic();
  const double first = trainer.TrainEpoch(samples);
  double last = first;
  for (int epoch = 1; epoch < 40; ++epoch)
    last = trainer.TrainEpoch(samples);
  EXPECT_EQ(trainer.epochs_done(), 40);
  EXPECT_LT(last, 0.2 * first) << first << " -> " << last;
  const torch::Tensor predicted = trainer.Predict(samples[1].input);
  EXPECT_EQ(predicted.sizes(), (std::vector<int64_t>{1, 16, 16}));
  const double l1 = (predicted - samples[1].depth_m).abs().mean().item<double>();
  EXPECT_LT(l1, 0.5);
}

TEST(TorchTraining, TheSameSeedRepeatsTheRunExactly) {
  torch::set_num_threads(1);
  const std::vector<SampleTensors> samples = Synthetic();
  std::vector<double> losses[3];
  torch::Tensor predictions[3];
  for (int run = 0; run < 3; ++run) {
    Trainer trainer(Small(run < 2 ? 7 : 8));
    for (int epoch = 0; epoch < 3; ++epoch)
      losses[run].push_back(trainer.TrainEpoch(samples));
    predictions[run] = trainer.Predict(samples[0].input);
  }
  EXPECT_EQ(losses[0], losses[1]);
  EXPECT_TRUE(torch::equal(predictions[0], predictions[1]));
  EXPECT_NE(losses[0], losses[2]);
}

}  // namespace
}  // namespace codedvo::depthnet
