// The depth net's libtorch module (codedvo_depthnet_module.so): the entry points that
// depthnet_module.h looks up, over torch_training.h's TorchDepthNet (through torch_factory.h,
// so that this file does not include torch/torch.h).
#include <type_traits>

#include "evaluator/depthnet/depthnet_module.h"
#include "evaluator/depthnet/torch_factory.h"

extern "C" {

__attribute__((visibility("default"))) int codedvo_depthnet_abi() {
  return codedvo::depthnet::kDepthNetModuleAbi;
}

__attribute__((visibility("default"))) void codedvo_depthnet_create(
    const codedvo::depthnet::DepthNetSpec& spec, int threads,
    std::unique_ptr<codedvo::depthnet::DepthNet>* net) {
  *net = codedvo::depthnet::CreateTorchDepthNet(spec, threads);
}

__attribute__((visibility("default"))) void codedvo_depthnet_load(
    const std::filesystem::path& file, int threads, codedvo::depthnet::LoadedDepthNet* loaded) {
  *loaded = codedvo::depthnet::LoadTorchDepthNet(file, threads);
}

}  // extern "C"

// The entry points have the types the loader calls them through.
static_assert(std::is_same_v<decltype(codedvo_depthnet_abi), codedvo::depthnet::ModuleAbiFunction>);
static_assert(
    std::is_same_v<decltype(codedvo_depthnet_create), codedvo::depthnet::ModuleCreateFunction>);
static_assert(
    std::is_same_v<decltype(codedvo_depthnet_load), codedvo::depthnet::ModuleLoadFunction>);
