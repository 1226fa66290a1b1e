// Training and inference of the U-Net on a TrainingSet (training_data.h), in libtorch on the
// CPU (or wherever libtorch's default device is): the released code's loop (trainer.py) with
// Adam, batches of `batch` samples in a seeded shuffled order, and horizontal flips. Includes
// torch/torch.h: only for the depth net's .cc files and tests.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include <torch/torch.h>

#include "evaluator/depthnet/depth_losses.h"
#include "evaluator/depthnet/torch_unet.h"
#include "evaluator/depthnet/training_data.h"

namespace codedvo::depthnet {

// A sample as tensors: input 3 x H x W in [0, 1] (the file's code values / 255 or / 65535),
// depth 1 x H x W in metres (0 where invalid). Throws naming the file.
struct SampleTensors {
  torch::Tensor input, depth_m;
};
SampleTensors LoadSample(const TrainingSample& sample);

struct TrainerOptions {
  UNetOptions unet;
  DepthLossOptions loss;
  int batch = 3;                // Samples per step (the paper's 3).
  double learning_rate = 1e-4;  // Adam's step size (the paper's 1e-4).
  bool flip = true;             // Flip each sample left-right with probability 1/2.
  uint64_t seed = 0;            // The net's initial weights, the order and the flips.
  // Throws naming the field unless batch >= 1 and learning_rate > 0, and as unet and loss do.
  void Check() const;
};

// One net being trained, with its optimiser.
class Trainer {
 public:
  explicit Trainer(const TrainerOptions& options);
  // One pass over the samples (loaded once by the caller, see LoadSample) in this epoch's
  // seeded order; returns the mean of the batches' losses. progress(done, total, loss) after
  // each batch, if given.
  double TrainEpoch(const std::vector<SampleTensors>& samples,
                    const std::function<void(int, int, double)>& progress = {});
  // The net's depth for input (3 x H x W in [0, 1], any size), 1 x H x W metres, in eval mode.
  torch::Tensor Predict(const torch::Tensor& input);
  UNet& net() { return net_; }
  int epochs_done() const { return epochs_done_; }

 private:
  TrainerOptions options_;
  UNet net_;
  torch::optim::Adam optimiser_;
  int epochs_done_ = 0;
};

}  // namespace codedvo::depthnet
