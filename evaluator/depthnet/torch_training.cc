// The depth net in libtorch; see torch_training.h.
#include "evaluator/depthnet/torch_training.h"

#include "evaluator/depthnet/torch_factory.h"

#include <fstream>
#include <string>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/json_fields.h"

namespace codedvo::depthnet {
namespace {

namespace fs = std::filesystem;

constexpr char kInfoKey[] = "info";
constexpr char kOptimiserKey[] = "optimizer";

// N x C x H x W of inputs (each H x W x C, one size); throws naming both sizes otherwise.
void CheckSameSize(const std::vector<const Image*>& images) {
  Ensure(!images.empty(), "depth net: an empty batch");
  for (const Image* image : images)
    if (image->width != images[0]->width || image->height != images[0]->height ||
        image->channels != images[0]->channels)
      throw Error("depth net: a batch mixes sizes (" + std::to_string(images[0]->width) + "x" +
                  std::to_string(images[0]->height) + " and " + std::to_string(image->width) + "x" +
                  std::to_string(image->height) + ")");
}

std::vector<const Image*> Pointers(const std::vector<Image>& images) {
  std::vector<const Image*> pointers;
  for (const Image& image : images)
    pointers.push_back(&image);
  return pointers;
}

// net moved to device, its 4-D weights in channels-last (NHWC) layout: oneDNN's CPU
// convolutions, forward and backward, run ~25 % faster on it (measured on the width-64 net,
// batch 3 at 320x240, 2 threads). Adam's moments take their parameter's layout.
UNet OnDevice(UNet net, const torch::Device& device) {
  torch::NoGradGuard no_grad;
  net->to(device);
  for (torch::Tensor& p : net->parameters())
    if (p.dim() == 4) p.set_data(p.contiguous(torch::MemoryFormat::ChannelsLast));
  return net;
}

// Adam's state per parameter, keyed by the parameter's index. libtorch's own Adam::save keys it
// by the parameters' addresses, in a hash map's order, so the same state would give other bytes
// in every run.
std::string AdamStateKey(const torch::Tensor& p) {
  return c10::guts::to_string(p.unsafeGetTensorImpl());
}

void WriteAdam(torch::optim::Adam& adam, const std::vector<torch::Tensor>& parameters,
               torch::serialize::OutputArchive* archive) {
  for (size_t i = 0; i < parameters.size(); ++i) {
    const auto found = adam.state().find(AdamStateKey(parameters[i]));
    if (found == adam.state().end()) continue;  // No step yet.
    const auto& state = static_cast<const torch::optim::AdamParamState&>(*found->second);
    const std::string key = std::to_string(i) + ".";
    archive->write(key + "step", c10::IValue(state.step()));
    archive->write(key + "exp_avg", state.exp_avg(), true);
    archive->write(key + "exp_avg_sq", state.exp_avg_sq(), true);
  }
}

void ReadAdam(torch::serialize::InputArchive& archive, const std::vector<torch::Tensor>& parameters,
              torch::optim::Adam* adam) {
  adam->state().clear();
  for (size_t i = 0; i < parameters.size(); ++i) {
    const std::string key = std::to_string(i) + ".";
    c10::IValue step;
    if (!archive.try_read(key + "step", step)) continue;
    auto state = std::make_unique<torch::optim::AdamParamState>();
    state->step(step.toInt());
    torch::Tensor exp_avg, exp_avg_sq;
    archive.read(key + "exp_avg", exp_avg, true);
    archive.read(key + "exp_avg_sq", exp_avg_sq, true);
    const auto layout = parameters[i].suggest_memory_format();
    state->exp_avg(exp_avg.contiguous(layout));
    state->exp_avg_sq(exp_avg_sq.contiguous(layout));
    adam->state()[AdamStateKey(parameters[i])] = std::move(state);
  }
}

}  // namespace

torch::Device DepthNetDevice() {
  return torch::cuda::is_available() ? torch::Device(torch::kCUDA) : torch::Device(torch::kCPU);
}

torch::Tensor ImagesToTensor(const std::vector<const Image*>& images) {
  CheckSameSize(images);
  std::vector<torch::Tensor> tensors;
  for (const Image* image : images)
    tensors.push_back(torch::from_blob(const_cast<float*>(image->pixels.data()),
                                       {image->height, image->width, image->channels},
                                       torch::kFloat)
                          .permute({2, 0, 1}));
  return torch::stack(tensors).contiguous();  // A copy: the images may go.
}

std::vector<Image> TensorToImages(const torch::Tensor& batch) {
  const torch::Tensor cpu = batch.to(torch::kCPU, torch::kFloat).contiguous();
  std::vector<Image> images;
  for (int64_t n = 0; n < cpu.size(0); ++n) {
    Image image(static_cast<int>(cpu.size(3)), static_cast<int>(cpu.size(2)), 1);
    std::copy_n(cpu[n].data_ptr<float>(), image.pixels.size(), image.pixels.data());
    images.push_back(std::move(image));
  }
  return images;
}

TorchDepthNet::TorchDepthNet(const DepthNetSpec& spec)
    : spec_((spec.Check(), spec)),
      device_(DepthNetDevice()),
      net_((torch::manual_seed(spec.seed), OnDevice(UNet(spec.unet), device_))),
      optimiser_(net_->parameters(), torch::optim::AdamOptions(spec.learning_rate)) {}

double TorchDepthNet::TrainStep(const std::vector<const NetSample*>& batch) {
  std::vector<const Image*> inputs, depths;
  for (const NetSample* s : batch) {
    inputs.push_back(&s->input);
    depths.push_back(&s->depth_m);
  }
  folded_.reset();
  net_->train();
  optimiser_.zero_grad();
  const torch::Tensor prediction = ForwardPadded(
      net_, ImagesToTensor(inputs).to(device_).contiguous(torch::MemoryFormat::ChannelsLast));
  const torch::Tensor loss =
      DepthLossTensor(prediction, ImagesToTensor(depths).to(device_), spec_.loss);
  loss.backward();
  optimiser_.step();
  return loss.item<double>();
}

void TorchDepthNet::SetLearningRate(double learning_rate) {
  for (torch::optim::OptimizerParamGroup& group : optimiser_.param_groups())
    static_cast<torch::optim::AdamOptions&>(group.options()).lr(learning_rate);
}

std::vector<Image> TorchDepthNet::Predict(const std::vector<Image>& inputs) {
  c10::InferenceMode inference;
  if (!folded_) folded_.emplace(*net_);
  const FoldedUNet& folded = *folded_;
  return TensorToImages(ForwardPadded([&](const torch::Tensor& x) { return folded.Forward(x); },
                                      ImagesToTensor(Pointers(inputs)).to(device_)));
}

std::vector<Image> TorchDepthNet::PredictUnfolded(const std::vector<Image>& inputs) {
  torch::NoGradGuard no_grad;
  net_->eval();
  return TensorToImages(ForwardPadded(net_, ImagesToTensor(Pointers(inputs)).to(device_)));
}

void TorchDepthNet::Save(const fs::path& file, const nlohmann::json& info, bool with_optimiser) {
  torch::serialize::OutputArchive archive;
  net_->save(archive);
  archive.write(kInfoKey, c10::IValue(info.dump()));
  if (with_optimiser) {
    torch::serialize::OutputArchive optimiser;
    WriteAdam(optimiser_, net_->parameters(), &optimiser);
    archive.write(kOptimiserKey, optimiser);
  }
  // Through a writer, not save_to(path): the archive's entries are named after the file it is
  // saved to, and the temporary's name would make every file's bytes differ.
  WriteFileAtomically(file, [&](const fs::path& temp) {
    std::ofstream out(temp, std::ios::binary);
    archive.save_to([&out](const void* data, size_t size) -> size_t {
      out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
      return out ? size : 0;
    });
    out.close();
    if (!out) ThrowFileError(file, "cannot write the model");
  });
}

int64_t TorchDepthNet::ParameterCount() const {
  return TrainableParameterCount(*net_);
}

bool TorchDepthNet::Read(torch::serialize::InputArchive& archive) {
  folded_.reset();
  net_->load(archive);
  net_ = OnDevice(net_, device_);
  torch::serialize::InputArchive optimiser;
  if (!archive.try_read(kOptimiserKey, optimiser)) return false;
  ReadAdam(optimiser, net_->parameters(), &optimiser_);
  return true;
}

LoadedDepthNet LoadTorchDepthNet(const fs::path& file) {
  LoadedDepthNet loaded;
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(file.string(), DepthNetDevice());
    c10::IValue info;
    if (!archive.try_read(kInfoKey, info) || !info.isString())
      ThrowFileError(file, "not a codedvo depth-net model (no info record)");
    loaded.info = ParseJsonText(info.toStringRef(), file.string());
    if (!loaded.info.contains(kDepthNetSpecKey))
      ThrowFileError(file, "not a codedvo depth-net model (its info has no net)");
    auto net = std::make_unique<TorchDepthNet>(
        DepthNetSpec::FromJson(loaded.info[kDepthNetSpecKey], file.string()));
    loaded.had_optimiser = net->Read(archive);
    loaded.net = std::move(net);
  } catch (const c10::Error& e) {
    ThrowFileError(file, "cannot read the model: " + OneLine(e.what_without_backtrace()));
  }
  return loaded;
}

namespace {

void SetThreads(int threads) {
  if (threads > 0) torch::set_num_threads(threads);
}

}  // namespace

std::unique_ptr<DepthNet> CreateTorchDepthNet(const DepthNetSpec& spec, int threads) {
  SetThreads(threads);
  return std::make_unique<TorchDepthNet>(spec);
}

LoadedDepthNet LoadTorchDepthNet(const fs::path& file, int threads) {
  SetThreads(threads);
  return LoadTorchDepthNet(file);
}

}  // namespace codedvo::depthnet
