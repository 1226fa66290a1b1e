// The libtorch depth net made and read without torch/torch.h in the caller's translation unit:
// what the module's entry points (torch_module.cc) call, so that the module's own source
// compiles in a second instead of libtorch's ~30 s.
#pragma once

#include <filesystem>
#include <memory>

#include "evaluator/depthnet/depth_net.h"

namespace codedvo::depthnet {

// libtorch's intra-op threads (<= 0: leave its default, one per core), then a fresh
// TorchDepthNet (torch_training.h).
std::unique_ptr<DepthNet> CreateTorchDepthNet(const DepthNetSpec& spec, int threads);

// libtorch's threads as above, then LoadTorchDepthNet (torch_training.h).
LoadedDepthNet LoadTorchDepthNet(const std::filesystem::path& file, int threads);

}  // namespace codedvo::depthnet
