// Which files the depth net trains on: per frame, the input image (a coded image, or the
// all-in-focus one for the paper's AiF baseline) and its metric depth, from the folder layouts
// of core/rgbd_frames.h:
// - our sequence folders: rgb/ (AiF), Codedphasecam-<D><Model>/ (coded, from `codedvo code`),
//   depth/ EXR in metres;
// - CodedVO / NYU folders: the same names, depth PNG x 1000 or Blender EXR in metres.
// The coded folder is named by coded_folder, or else the folder's only Codedphasecam-*: with
// several, the choice is the user's and an error says so. Every problem is found here, before
// training starts, from the files' headers: an empty folder, a frame without its coded image,
// an image that is not 3-channel, a depth PNG that is not 1-channel, and sizes that differ
// between an image and its depth or from the set's first frame.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/enum_names.h"
#include "core/image.h"
#include "evaluator/depthnet/depth_net.h"

namespace codedvo::depthnet {

enum class InputKind { kCoded, kAif };

inline constexpr EnumEntry<InputKind> kInputKindNames[] = {{InputKind::kCoded, "coded"},
                                                           {InputKind::kAif, "aif"}};

struct TrainingSample {
  std::string stem;             // Frame name, e.g. "000042".
  std::filesystem::path image;  // Coded or AiF image, 3 channels.
  std::filesystem::path depth;  // Metric depth map.
  double depth_scale = 1000.0;  // Depth PNG code values per metre (EXR: unused).
};

struct TrainingSet {
  std::filesystem::path root;           // The folder.
  std::string layout;                   // core/rgbd_frames.h's name of its layout.
  std::filesystem::path image_folder;   // rgb/ or the coded folder used.
  std::vector<TrainingSample> samples;  // By stem.
  int width = 0, height = 0;            // Of every sample.
};

// Lists and checks root's samples (above). coded_folder: a Codedphasecam-* folder's name, or
// empty for the only one; ignored for kAif. Throws Error naming the folder or file.
TrainingSet ListTrainingSet(const std::filesystem::path& root, InputKind input,
                            const std::string& coded_folder);

// root's coded folder: the one named (a Codedphasecam-<D><Model> name), or else its only
// Codedphasecam-* folder. Throws naming root when there is none, or several and no name.
std::filesystem::path ChooseCodedFolder(const std::filesystem::path& root, const std::string& name);

// Where a crop sits in its image: the fractions of the spare width and height (image side minus
// crop side) left of and above it. {0.5, 0.5} is the centre.
struct CropPlace {
  double left = 0.5;  // In [0, 1]: 0 at the left edge, 1 at the right.
  double top = 0.5;   // In [0, 1]: 0 at the top edge, 1 at the bottom.
};

// The crop_width x crop_height of image at place: left = round(place.left * (width -
// crop_width)), halves to even, and top likewise, so the centre is torchvision's CenterCrop (the
// released code's data.py). 0 x 0: image as it is. Throws naming context when the crop is larger
// than the image.
Image Crop(const Image& image, int crop_width, int crop_height, CropPlace place,
           const std::string& context);

// Crop at the centre.
Image CenterCrop(const Image& image, int crop_width, int crop_height, const std::string& context);

// Mirrors image left-right in place.
void FlipLeftRight(Image* image);

// A sample as the net takes it (depth_net.h): the image in [0, 1], its depth in metres with
// NaN, infinite and negative values set to 0 (invalid, left out of the loss), both cropped to
// crop_width x crop_height at place (0 x 0: no crop). Throws naming the file for a wrong channel
// count or a depth of another size.
NetSample LoadNetSample(const TrainingSample& sample, int crop_width, int crop_height,
                        CropPlace place = {});

}  // namespace codedvo::depthnet
