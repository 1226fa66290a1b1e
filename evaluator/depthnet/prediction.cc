// The depth net's predictions; see prediction.h.
#include "evaluator/depthnet/prediction.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/atomic_file.h"
#include "core/depth_io.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/rgbd_frames.h"
#include "core/sequence_folder.h"

namespace codedvo::depthnet {
namespace {

namespace fs = std::filesystem;

bool IsSequenceFolder(const fs::path& in) {
  return fs::is_directory(in / kRgbFolder) || !SequenceFolder{in}.CodedFolders().empty();
}

// Every image of folder by stem; throws for two images of one stem.
void ListImages(const fs::path& folder, PredictionFrames* frames) {
  std::map<std::string, fs::path> by_stem;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder)) {
    const std::string ext = LowerExtension(entry.path());
    if (!entry.is_regular_file() ||
        (ext != ".png" && ext != ".exr" && ext != ".jpg" && ext != ".npy"))
      continue;
    const std::string stem = entry.path().stem().string();
    if (by_stem.count(stem))
      ThrowFileError(entry.path(), "two images of frame " + stem + " (also " +
                                       by_stem[stem].filename().string() + ")");
    by_stem[stem] = entry.path();
  }
  if (by_stem.empty()) ThrowFileError(folder, "no images (.png, .exr, .jpg, .npy) to predict from");
  for (const auto& [stem, path] : by_stem)
    frames->stems.push_back(stem);
  std::sort(frames->stems.begin(), frames->stems.end(), StemLess);
  for (const std::string& stem : frames->stems) {
    frames->images.push_back(by_stem[stem]);
    int width = 0, height = 0, channels = 0;
    ReadImageShape(frames->images.back(), &width, &height, &channels);
    if (channels != 3)
      ThrowFileError(frames->images.back(), "the net's input must have 3 channels (RGB), found " +
                                                std::to_string(channels));
  }
}

// Depth as written: negative and NaN predictions are invalid (0).
Image Valid(Image depth) {
  for (float& d : depth.pixels)
    if (!(d > 0.0f) || !std::isfinite(d)) d = 0.0f;
  return depth;
}

}  // namespace

PredictionFrames ListPredictionFrames(const fs::path& in, InputKind input,
                                      const std::string& coded_folder) {
  if (!fs::is_directory(in)) ThrowFileError(in, "input folder not found");
  PredictionFrames frames;
  frames.sequence_folder = IsSequenceFolder(in);
  if (!frames.sequence_folder)
    frames.folder = in;
  else if (input == InputKind::kAif)
    frames.folder = in / kRgbFolder;
  else
    frames.folder = ChooseCodedFolder(in, coded_folder);
  if (!fs::is_directory(frames.folder)) ThrowFileError(frames.folder, "folder not found");
  ListImages(frames.folder, &frames);
  return frames;
}

void PredictFrames(DepthNet& net, const PredictionFrames& frames, const fs::path& out, int batch,
                   const std::function<void(int)>& progress) {
  Ensure(batch >= 1, "predict: batch must be >= 1, got " + std::to_string(batch));
  CreateFolder(out);
  size_t first = 0;
  while (first < frames.images.size()) {
    std::vector<Image> inputs;
    for (size_t i = first; i < frames.images.size() && inputs.size() < size_t(batch); ++i) {
      Image image = ReadImage(frames.images[i]);
      if (image.channels != 3)
        ThrowFileError(frames.images[i], "the net's input must have 3 channels (RGB)");
      if (!inputs.empty() && (image.width != inputs[0].width || image.height != inputs[0].height))
        break;  // The next batch starts at the new size.
      inputs.push_back(std::move(image));
    }
    const std::vector<Image> depths = net.Predict(inputs);
    for (size_t k = 0; k < depths.size(); ++k) {
      const Image depth = Valid(depths[k]);
      const std::string& stem = frames.stems[first + k];
      WriteDepth(out / (stem + ".exr"), depth, kSequencePngDepthScale);
      WriteDepth(out / (stem + ".png"), depth, kSequencePngDepthScale);
    }
    first += inputs.size();
    if (progress) progress(static_cast<int>(first));
  }
}

}  // namespace codedvo::depthnet
