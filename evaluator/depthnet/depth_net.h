// The depth net as the rest of the toolkit sees it, without libtorch: a U-Net with its Adam
// optimiser behind an interface, implemented in the libtorch module (torch_depth_net.h) and
// reached through depthnet_module.h. Images cross the interface as core Images:
//   input  H x W x input_channels, values in [0, 1] (the file's code values / 255 or / 65535);
//   depth  H x W x 1, metres, 0 where invalid.
// The training loop, the files of a run and prediction (training_run.h, prediction.h) are
// written against this interface, so they build and are tested without libtorch too.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/image.h"
#include "core/option_table.h"
#include "evaluator/depthnet/depth_losses.h"
#include "evaluator/depthnet/unet.h"

namespace codedvo::depthnet {

// A sample as the net sees it (above).
struct NetSample {
  Image input;    // H x W x input_channels in [0, 1].
  Image depth_m;  // H x W x 1, metres, 0 where invalid.
};

// What builds a net and its optimiser.
struct DepthNetSpec {
  UNetOptions unet;
  DepthLossOptions loss;
  double learning_rate = 1e-4;  // Adam's step size (the paper's 1e-4).
  uint64_t seed = 0;            // The initial weights (torch's generator, seeded by it).
  // Throws naming the field unless learning_rate > 0, and as unet and loss do.
  void Check() const;
  // Every field: unet.*, loss.*, learning_rate (flag --lr), seed.
  static OptionTable<DepthNetSpec> Table();
  // {"unet": {...}, "loss": {...}, "learning_rate", "seed"}, and back: FromJson throws Error
  // naming context and the key for a bad or unknown key, and as Check() does.
  nlohmann::json ToJson() const;
  static DepthNetSpec FromJson(const nlohmann::json& json, const std::string& context);
};

// One net with its optimiser.
class DepthNet {
 public:
  virtual ~DepthNet() = default;
  // One Adam step on batch (every sample the same size, input_channels channels); returns the
  // batch's loss (depth_losses.h, one divisor for the batch's valid pixels pooled). Throws naming
  // the sizes when samples differ.
  virtual double TrainStep(const std::vector<const NetSample*>& batch) = 0;
  // Adam's step size for the steps that follow (the training loop's schedule sets it per
  // epoch); learning_rate > 0.
  virtual void SetLearningRate(double learning_rate) = 0;
  // Metric depth (H x W x 1) of each input (any size; the net pads to multiples of 16 and crops
  // back), in eval mode, without autograd, with BatchNorm folded into the convolutions. Inputs
  // of one size are run as one batch.
  virtual std::vector<Image> Predict(const std::vector<Image>& inputs) = 0;
  // Writes the weights and buffers, the optimiser's state (if with_optimiser) and info (any
  // JSON, kept as text) to file, atomically.
  virtual void Save(const std::filesystem::path& file, const nlohmann::json& info,
                    bool with_optimiser) = 0;
  // The trainable parameter count (UNetParameterCount of the spec's unet).
  virtual int64_t ParameterCount() const = 0;
};

// A net read back from a file written by DepthNet::Save.
struct LoadedDepthNet {
  std::unique_ptr<DepthNet> net;
  nlohmann::json info;         // As saved.
  bool had_optimiser = false;  // The file held the optimiser's state, now restored.
};

// The key of Save's info under which the spec lives; Load builds the net from it.
inline constexpr char kDepthNetSpecKey[] = "net";

}  // namespace codedvo::depthnet
