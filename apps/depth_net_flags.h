// What codedvo train and codedvo predict share: the size flag, the module's net maker, and the
// flag table for the depth net's nested option keys.
#pragma once

#include <array>
#include <string>

#include "apps/flag_names.h"
#include "evaluator/depthnet/depthnet_module.h"
#include "evaluator/depthnet/training_run.h"

namespace codedvo::apps {

// "640x480" -> {640, 480}. Throws UsageError naming flag otherwise.
std::array<int, 2> ParseSizeFlag(const std::string& flag, const std::string& text);

// Nets made and read by module with threads libtorch threads (<= 0: its default). module must
// outlive the maker.
depthnet::DepthNetMaker MakerFor(const depthnet::DepthNetModule& module, int threads);

// fields plus, for each nested key ("net.unet.width"), its last part ("width"), which is how the
// options' Check() messages name it.
FieldFlags WithLastParts(FieldFlags fields);

}  // namespace codedvo::apps
