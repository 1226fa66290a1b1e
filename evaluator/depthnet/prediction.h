// `codedvo predict`'s work, without libtorch (the net is a DepthNet, depth_net.h): metric depth
// for every frame of a folder, written as the sequence folder's depth maps are
// (core/sequence_folder.h): <stem>.exr (float32, channel Z, metres) and <stem>.png (uint16,
// metres x 5000), so that `codedvo odometry --depth DIR` and `codedvo eval depth` read them.
// Frames are predicted at their own size (the net pads to multiples of 16 and crops back).
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "evaluator/depthnet/depth_net.h"
#include "evaluator/depthnet/training_data.h"

namespace codedvo::depthnet {

struct PredictionFrames {
  std::filesystem::path folder;               // Where the images are.
  bool sequence_folder = false;               // in was a sequence folder (not a plain folder).
  std::vector<std::string> stems;             // In StemLess order.
  std::vector<std::filesystem::path> images;  // One per stem.
};

// The frames to predict from in. A sequence folder (it has rgb/ or a Codedphasecam-* folder):
// rgb/ for an aif model; for a coded model, its coded folder named coded_folder, or else its only
// one. Any other folder: its .png, .exr, .jpg and .npy images. Throws naming the folder or file
// when there is no image, two images share a stem, or an image is not 3-channel (read from the
// headers, before any prediction).
PredictionFrames ListPredictionFrames(const std::filesystem::path& in, InputKind input,
                                      const std::string& coded_folder);

// Predicts frames in batches of batch (frames of one size per batch) and writes each frame's two
// depth maps into out (created), each file atomically. Negative and NaN predictions are written
// as 0, invalid. progress(frames done) after each batch, if given.
void PredictFrames(DepthNet& net, const PredictionFrames& frames, const std::filesystem::path& out,
                   int batch, const std::function<void(int)>& progress = {});

}  // namespace codedvo::depthnet
