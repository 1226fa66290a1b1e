// The depth net's libtorch module (codedvo_depthnet_module.so): the entry points that
// depthnet_module.h looks up, over torch_training.h's TorchDepthNet.
#include <torch/torch.h>

#include "evaluator/depthnet/depthnet_module.h"
#include "evaluator/depthnet/torch_training.h"

namespace {

void SetThreads(int threads) {
  if (threads > 0) torch::set_num_threads(threads);
}

}  // namespace

extern "C" {

__attribute__((visibility("default"))) int codedvo_depthnet_abi() {
  return codedvo::depthnet::kDepthNetModuleAbi;
}

__attribute__((visibility("default"))) void codedvo_depthnet_create(
    const codedvo::depthnet::DepthNetSpec& spec, int threads,
    std::unique_ptr<codedvo::depthnet::DepthNet>* net) {
  SetThreads(threads);
  *net = std::make_unique<codedvo::depthnet::TorchDepthNet>(spec);
}

__attribute__((visibility("default"))) void codedvo_depthnet_load(
    const std::filesystem::path& file, int threads, codedvo::depthnet::LoadedDepthNet* loaded) {
  SetThreads(threads);
  *loaded = codedvo::depthnet::LoadTorchDepthNet(file);
}

}  // extern "C"

// The entry points have the types the loader calls them through.
static_assert(std::is_same_v<decltype(codedvo_depthnet_abi), codedvo::depthnet::ModuleAbiFunction>);
static_assert(
    std::is_same_v<decltype(codedvo_depthnet_create), codedvo::depthnet::ModuleCreateFunction>);
static_assert(
    std::is_same_v<decltype(codedvo_depthnet_load), codedvo::depthnet::ModuleLoadFunction>);
