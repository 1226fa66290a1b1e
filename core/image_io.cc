#include "core/image_io.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <cmath>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/npy.h"

namespace codedvo {
namespace {

std::vector<std::string> DefaultChannelNames(int channels) {
  switch (channels) {
    case 1:
      return {"Y"};
    case 2:
      return {"Y", "A"};
    case 3:
      return {"R", "G", "B"};
    case 4:
      return {"R", "G", "B", "A"};
    default: {
      std::vector<std::string> names;
      for (int c = 0; c < channels; ++c)
        names.push_back("C" + std::to_string(c));
      return names;
    }
  }
}

Image ReadNpyImage(const std::filesystem::path& path, ImageFileInfo* info) {
  NpyArray array = ReadNpy(path);
  if (array.shape.size() != 2 && array.shape.size() != 3) {
    ThrowFileError(path, "expected an H x W or H x W x C array, found rank " +
                             std::to_string(array.shape.size()));
  }
  Image image;
  image.height = static_cast<int>(array.shape[0]);
  image.width = static_cast<int>(array.shape[1]);
  image.channels = array.shape.size() == 3 ? static_cast<int>(array.shape[2]) : 1;
  image.pixels = std::move(array.values);
  if (info) {
    info->bits_per_channel = 32;
    info->floating_point = true;
    info->channel_names = DefaultChannelNames(image.channels);
  }
  return image;
}

Image ReadOiioImage(const std::filesystem::path& path, ImageFileInfo* info) {
  if (!std::filesystem::exists(path)) ThrowFileError(path, "file not found");
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);  // Keep stored values; never premultiply.
  auto input = OIIO::ImageInput::open(path.string(), &config);
  if (!input) ThrowFileError(path, "cannot read image: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = input->spec();
  Image image(spec.width, spec.height, spec.nchannels);
  if (!input->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, image.pixels.data())) {
    ThrowFileError(path, "corrupt or truncated image: " + input->geterror());
  }
  if (info) {
    info->bits_per_channel = static_cast<int>(spec.format.size() * 8);
    info->floating_point = spec.format.basetype == OIIO::TypeDesc::FLOAT ||
                           spec.format.basetype == OIIO::TypeDesc::HALF;
    info->channel_names = spec.channelnames;
  }
  input->close();
  return image;
}

void WriteOiioImage(const std::filesystem::path& temp, const std::filesystem::path& target,
                    const Image& image, const ImageWriteOptions& options, bool png) {
  OIIO::TypeDesc format = OIIO::TypeDesc::FLOAT;
  if (png) format = options.png_bits == 16 ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::UINT8;
  OIIO::ImageSpec spec(image.width, image.height, image.channels, format);
  if (png) spec.attribute("png:compressionLevel", options.png_compression_level);
  if (!png) {
    spec.channelnames =
        options.channel_names.empty() ? DefaultChannelNames(image.channels) : options.channel_names;
    spec.attribute("compression", "zip");
    // OpenImageIO stamps the time of writing (capDate) unless told a DateTime: data files stay
    // byte-identical for the same inputs, so give it an empty one.
    spec.attribute("DateTime", "");
    for (const auto& [key, value] : options.string_attributes)
      spec.attribute(key, value);
    for (const auto& [key, value] : options.float_attributes)
      spec.attribute(key, value);
    spec.alpha_channel = -1;
  }
  std::vector<float> values = image.pixels;
  if (png) {
    // Quantise here so that rounding (not truncation) is ours, not the library's.
    const float scale = options.png_bits == 16 ? 65535.0f : 255.0f;
    for (float& v : values) {
      const float clamped = std::isfinite(v) ? std::clamp(v, 0.0f, 1.0f) : 0.0f;
      v = std::round(clamped * scale) / scale;
    }
  }
  auto output = OIIO::ImageOutput::create(temp.string());
  if (!output || !output->open(temp.string(), spec)) {
    ThrowFileError(target, "cannot write image: " + OIIO::geterror());
  }
  if (!output->write_image(OIIO::TypeDesc::FLOAT, values.data()) || !output->close()) {
    ThrowFileError(target, "cannot write image: " + output->geterror());
  }
}

}  // namespace

std::string LowerExtension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

Image ReadImage(const std::filesystem::path& path, ImageFileInfo* info) {
  const std::string ext = LowerExtension(path);
  if (ext == ".npy") return ReadNpyImage(path, info);
  if (ext == ".png" || ext == ".exr") return ReadOiioImage(path, info);
  ThrowFileError(path, "unsupported image extension '" + ext + "' (use .png, .exr or .npy)");
}

void ReadImageSize(const std::filesystem::path& path, int* width, int* height) {
  const std::string ext = LowerExtension(path);
  if (ext != ".png" && ext != ".exr") {
    const Image image = ReadImage(path);
    *width = image.width;
    *height = image.height;
    return;
  }
  if (!std::filesystem::exists(path)) ThrowFileError(path, "file not found");
  auto input = OIIO::ImageInput::open(path.string());
  if (!input) ThrowFileError(path, "cannot read image: " + OIIO::geterror());
  *width = input->spec().width;
  *height = input->spec().height;
}

Image SelectChannels(const Image& image, const ImageFileInfo& info,
                     const std::vector<std::string>& names, const std::filesystem::path& path) {
  std::vector<int> indices;
  for (const std::string& name : names) {
    auto it = std::find(info.channel_names.begin(), info.channel_names.end(), name);
    if (it == info.channel_names.end()) ThrowFileError(path, "no channel '" + name + "'");
    indices.push_back(static_cast<int>(it - info.channel_names.begin()));
  }
  Image selected(image.width, image.height, static_cast<int>(names.size()));
  for (size_t p = 0; p < image.PixelCount(); ++p) {
    for (size_t c = 0; c < indices.size(); ++c) {
      selected.pixels[p * indices.size() + c] = image.pixels[p * image.channels + indices[c]];
    }
  }
  return selected;
}

void WriteImage(const std::filesystem::path& path, const Image& image,
                const ImageWriteOptions& options) {
  const std::string ext = LowerExtension(path);
  Ensure(options.png_compression_level >= 0 && options.png_compression_level <= 9,
         path.string() + ": PNG compression level must be in 0..9");
  Ensure(options.png_bits == 8 || options.png_bits == 16,
         path.string() + ": PNG bit depth must be 8 or 16");
  Ensure(image.channels > 0 && image.width > 0 && image.height > 0,
         path.string() + ": cannot write an empty image");
  if (ext == ".npy") {
    std::vector<size_t> shape = {static_cast<size_t>(image.height),
                                 static_cast<size_t>(image.width)};
    if (image.channels > 1) shape.push_back(static_cast<size_t>(image.channels));
    WriteNpy(path, shape, image.pixels);
    return;
  }
  if (ext != ".png" && ext != ".exr") {
    ThrowFileError(path, "unsupported image extension '" + ext + "' (use .png, .exr or .npy)");
  }
  WriteFileAtomically(path, [&](const std::filesystem::path& temp) {
    WriteOiioImage(temp, path, image, options, ext == ".png");
  });
}

}  // namespace codedvo
