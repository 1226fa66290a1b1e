// The DepthNet interface (depth_net.h) in libtorch: the U-Net of torch_unet.h with Adam, on the
// CPU (or a CUDA GPU, see DepthNetDevice). Training steps run the module as the released
// code does (trainer.py); prediction runs the BatchNorm-folded copy (FoldedUNet) in inference
// mode. Files: a libtorch archive of the module's parameters and buffers (its state_dict names),
// "info" (JSON text) and, for runs to resume, "optimizer" (Adam's moments and step counts).
// Includes torch/torch.h: only for the depth net's .cc files, the module and tests.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include <torch/torch.h>

#include "evaluator/depthnet/depth_net.h"
#include "evaluator/depthnet/torch_unet.h"

namespace codedvo::depthnet {

// Where the net runs: the first CUDA GPU when libtorch was built with CUDA and sees one, else
// the CPU. (Only the CPU is tested here.)
torch::Device DepthNetDevice();

// Images (H x W x C, all one size) as one N x C x H x W tensor, and back (N x 1 x H x W).
torch::Tensor ImagesToTensor(const std::vector<const Image*>& images);
std::vector<Image> TensorToImages(const torch::Tensor& batch);

class TorchDepthNet final : public DepthNet {
 public:
  // A fresh net, initialised from torch's generator seeded with spec.seed. Throws as
  // spec.Check().
  explicit TorchDepthNet(const DepthNetSpec& spec);
  double TrainStep(const std::vector<const NetSample*>& batch) override;
  void SetLearningRate(double learning_rate) override;
  std::vector<Image> Predict(const std::vector<Image>& inputs) override;
  void Save(const std::filesystem::path& file, const nlohmann::json& info,
            bool with_optimiser) override;
  int64_t ParameterCount() const override;

  // The module's own eval-mode forward, BatchNorm unfolded: what Predict must agree with.
  std::vector<Image> PredictUnfolded(const std::vector<Image>& inputs);
  // Reads the parameters and buffers from archive, and Adam's state if it holds one (then
  // returns true).
  bool Read(torch::serialize::InputArchive& archive);
  UNet& net() { return net_; }

 private:
  DepthNetSpec spec_;
  torch::Device device_;  // DepthNetDevice().
  UNet net_;
  torch::optim::Adam optimiser_;
  std::optional<FoldedUNet> folded_;  // Made by Predict, dropped by TrainStep and Read.
};

// A file written by TorchDepthNet::Save. Throws naming the file if it is not one.
LoadedDepthNet LoadTorchDepthNet(const std::filesystem::path& file);

}  // namespace codedvo::depthnet
