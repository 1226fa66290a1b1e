// The U-Net's training loop and inference; see torch_training.h.
#include "evaluator/depthnet/torch_training.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <string>

#include "core/depth_io.h"
#include "core/error.h"
#include "core/image_io.h"

namespace codedvo::depthnet {
namespace {

// H x W x C float pixels -> C x H x W tensor (a copy).
torch::Tensor ChannelsFirst(const Image& image) {
  return torch::from_blob(const_cast<float*>(image.pixels.data()),
                          {image.height, image.width, image.channels}, torch::kFloat)
      .permute({2, 0, 1})
      .contiguous();
}

// The order of the samples in epoch `epoch` and each one's flip, from the seed alone.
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

}  // namespace

SampleTensors LoadSample(const TrainingSample& sample) {
  const Image image = ReadImage(sample.image);
  if (image.channels != 3)
    ThrowFileError(sample.image, "the input image must have 3 channels (RGB), found " +
                                     std::to_string(image.channels));
  Image depth = ReadDepth(sample.depth, sample.depth_scale);
  for (float& d : depth.pixels)
    if (!std::isfinite(d) || d < 0.0f) d = 0.0f;  // Invalid: left out of the loss.
  if (depth.width != image.width || depth.height != image.height)
    ThrowFileError(sample.depth, "depth size differs from its image " + sample.image.string());
  return {ChannelsFirst(image), ChannelsFirst(depth)};
}

void TrainerOptions::Check() const {
  unet.Check();
  loss.Check();
  Ensure(batch >= 1, "trainer options: batch must be >= 1, got " + std::to_string(batch));
  Ensure(std::isfinite(learning_rate) && learning_rate > 0,
         "trainer options: learning_rate must be positive, got " + NumberText(learning_rate));
}

Trainer::Trainer(const TrainerOptions& options)
    : options_((options.Check(), options)),
      net_((torch::manual_seed(options.seed), UNet(options.unet))),
      optimiser_(net_->parameters(), torch::optim::AdamOptions(options.learning_rate)) {}

double Trainer::TrainEpoch(const std::vector<SampleTensors>& samples,
                           const std::function<void(int, int, double)>& progress) {
  Ensure(!samples.empty(), "training: no samples");
  net_->train();
  const auto plan = EpochPlan(samples.size(), options_.seed, epochs_done_, options_.flip);
  const int batches = static_cast<int>((plan.size() + options_.batch - 1) / options_.batch);
  double total = 0.0;
  for (int b = 0; b < batches; ++b) {
    std::vector<torch::Tensor> inputs, depths;
    for (size_t i = b * options_.batch; i < std::min(plan.size(), size_t(b + 1) * options_.batch);
         ++i) {
      const auto& [index, flipped] = plan[i];
      const SampleTensors& s = samples[index];
      inputs.push_back(flipped ? s.input.flip({2}) : s.input);
      depths.push_back(flipped ? s.depth_m.flip({2}) : s.depth_m);
    }
    optimiser_.zero_grad();
    const torch::Tensor prediction = ForwardPadded(net_, torch::stack(inputs));
    const torch::Tensor loss = DepthLossTensor(prediction, torch::stack(depths), options_.loss);
    loss.backward();
    optimiser_.step();
    const double value = loss.item<double>();
    total += value;
    if (progress) progress(b + 1, batches, value);
  }
  ++epochs_done_;
  return total / batches;
}

torch::Tensor Trainer::Predict(const torch::Tensor& input) {
  torch::NoGradGuard no_grad;
  net_->eval();
  return ForwardPadded(net_, input.unsqueeze(0)).squeeze(0);
}

}  // namespace codedvo::depthnet
