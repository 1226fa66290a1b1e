// The depth net's training samples; see training_data.h.
#include "evaluator/depthnet/training_data.h"

#include <algorithm>
#include <cmath>

#include "core/depth_io.h"

#include "core/error.h"
#include "core/image_io.h"
#include "core/rgbd_frames.h"
#include "core/sequence_folder.h"

namespace codedvo::depthnet {
namespace {

namespace fs = std::filesystem;

}  // namespace

fs::path ChooseCodedFolder(const fs::path& root, const std::string& name) {
  if (!name.empty()) {
    int layers = 0;
    std::string model;
    if (!ParseCodedFolderName(name, &layers, &model))
      throw Error("--coded-folder: '" + name +
                  "' is not of the form Codedphasecam-<D>Linear or Codedphasecam-<D>Layered");
    const fs::path folder = root / name;
    if (!fs::is_directory(folder)) ThrowFileError(folder, "coded folder not found");
    return folder;
  }
  const std::vector<fs::path> folders = SequenceFolder{root}.CodedFolders();
  if (folders.empty())
    ThrowFileError(root, "no Codedphasecam-* folder for a net of coded input (run codedvo code)");
  if (folders.size() > 1) {
    std::string names;
    for (const fs::path& f : folders)
      names += (names.empty() ? "" : ", ") + f.filename().string();
    ThrowFileError(root, "several coded folders (" + names + "): name one with --coded-folder");
  }
  return folders.front();
}

namespace {

// The image of frame stem in folder, whatever its extension (.png first).
fs::path FrameImage(const fs::path& folder, const std::string& stem) {
  for (const char* ext : {".png", ".exr", ".npy"})
    if (fs::exists(folder / (stem + ext))) return folder / (stem + ext);
  ThrowFileError(folder / (stem + ".png"), "the frame's coded image is missing");
}

// Checks one sample's headers against the set's size (taken from the first sample).
void CheckSample(const TrainingSample& sample, TrainingSet* set) {
  int width = 0, height = 0, channels = 0;
  ReadImageShape(sample.image, &width, &height, &channels);
  if (channels != 3)
    ThrowFileError(sample.image,
                   "the input image must have 3 channels (RGB), found " + std::to_string(channels));
  int depth_width = 0, depth_height = 0, depth_channels = 0;
  ReadImageShape(sample.depth, &depth_width, &depth_height, &depth_channels);
  if (LowerExtension(sample.depth) == ".png" && depth_channels != 1)
    ThrowFileError(sample.depth,
                   "depth PNG must have one channel, found " + std::to_string(depth_channels));
  if (depth_width != width || depth_height != height)
    ThrowFileError(sample.depth, "depth is " + std::to_string(depth_width) + "x" +
                                     std::to_string(depth_height) + " but its image " +
                                     sample.image.string() + " is " + std::to_string(width) + "x" +
                                     std::to_string(height));
  if (set->width == 0) {
    set->width = width;
    set->height = height;
  } else if (width != set->width || height != set->height) {
    ThrowFileError(sample.image, "is " + std::to_string(width) + "x" + std::to_string(height) +
                                     " but the set's first frame is " + std::to_string(set->width) +
                                     "x" + std::to_string(set->height));
  }
}

}  // namespace

TrainingSet ListTrainingSet(const fs::path& root, InputKind input,
                            const std::string& coded_folder) {
  const RgbdDataset frames = ListRgbdFrames(root);
  TrainingSet set;
  set.root = root;
  set.layout = frames.layout;
  set.image_folder =
      input == InputKind::kAif ? root / "rgb" : ChooseCodedFolder(root, coded_folder);
  for (const RgbdFrameFiles& frame : frames.frames) {
    TrainingSample sample;
    sample.stem = frame.stem;
    sample.image = input == InputKind::kAif ? frame.rgb : FrameImage(set.image_folder, frame.stem);
    sample.depth = frame.depth;
    sample.depth_scale = frames.depth_scale;
    CheckSample(sample, &set);
    set.samples.push_back(std::move(sample));
  }
  return set;
}

Image Crop(const Image& image, int crop_width, int crop_height, CropPlace place,
           const std::string& context) {
  if (crop_width == 0 && crop_height == 0) return image;
  if (crop_width > image.width || crop_height > image.height)
    throw Error(context + ": " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                " is smaller than the crop " + std::to_string(crop_width) + "x" +
                std::to_string(crop_height) + " (--size)");
  const int left = static_cast<int>(std::nearbyint(place.left * (image.width - crop_width)));
  const int top = static_cast<int>(std::nearbyint(place.top * (image.height - crop_height)));
  Image crop(crop_width, crop_height, image.channels);
  const size_t row = static_cast<size_t>(crop_width) * image.channels;
  for (int y = 0; y < crop_height; ++y)
    std::copy_n(image.pixels.data() + (size_t(top + y) * image.width + left) * image.channels, row,
                crop.pixels.data() + y * row);
  return crop;
}

Image CenterCrop(const Image& image, int crop_width, int crop_height, const std::string& context) {
  return Crop(image, crop_width, crop_height, CropPlace{}, context);
}

void FlipLeftRight(Image* image) {
  for (int y = 0; y < image->height; ++y)
    for (int x = 0; x < image->width / 2; ++x)
      for (int c = 0; c < image->channels; ++c)
        std::swap(image->At(x, y, c), image->At(image->width - 1 - x, y, c));
}

NetSample LoadNetSample(const TrainingSample& sample, int crop_width, int crop_height,
                        CropPlace place) {
  const Image image = ReadImage(sample.image);
  if (image.channels != 3)
    ThrowFileError(sample.image, "the input image must have 3 channels (RGB), found " +
                                     std::to_string(image.channels));
  Image depth = ReadDepth(sample.depth, sample.depth_scale);
  if (depth.width != image.width || depth.height != image.height)
    ThrowFileError(sample.depth, "depth size differs from its image " + sample.image.string());
  for (float& d : depth.pixels)
    if (!std::isfinite(d) || d < 0.0f) d = 0.0f;
  return {Crop(image, crop_width, crop_height, place, sample.image.string()),
          Crop(depth, crop_width, crop_height, place, sample.depth.string())};
}

}  // namespace codedvo::depthnet
