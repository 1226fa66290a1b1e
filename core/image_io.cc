#include "core/image_io.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/exr_float_reader.h"
#include "core/exr_header.h"
#include "core/exr_scanline.h"
#include "core/limits.h"
#include "core/npy.h"
#include "core/oiio_exr_input.h"
#include "core/png_codec.h"
#include "core/srgb.h"

namespace codedvo {
namespace {

constexpr int kPngFilterAverage = 0x40;  // libpng's PNG_FILTER_AVG.
constexpr float kHalfMax = 65504.0f;     // Largest finite half.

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

}  // namespace

uint32_t Crc32(const unsigned char* bytes, size_t size) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t n = 0; n < 256; ++n) {
      uint32_t c = n;
      for (int k = 0; k < 8; ++k)
        c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  uint32_t crc = 0xFFFFFFFFu;
  for (size_t i = 0; i < size; ++i)
    crc = table[(crc ^ bytes[i]) & 0xFF] ^ (crc >> 8);
  return crc ^ 0xFFFFFFFFu;
}

namespace {

// The first size bytes of path, or all of it if it is shorter. Unbuffered, so that a header read
// asks the OS for those bytes only.
std::string ReadFileStart(const std::filesystem::path& path, size_t size) {
  if (std::filesystem::is_directory(path)) ThrowFileError(path, "is a folder, not a file");
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (!file) ThrowFileError(path, "cannot open file: " + std::string(std::strerror(errno)));
  std::setvbuf(file, nullptr, _IONBF, 0);
  std::string bytes(size, '\0');
  bytes.resize(std::fread(&bytes[0], 1, size, file));
  const bool failed = std::ferror(file) != 0;
  std::fclose(file);
  if (failed) ThrowFileError(path, "cannot read file");
  return bytes;
}

// A PNG file, read once and decoded by libpng (core/png_codec.h): nothing reaches stderr.
Image ReadPngImage(const std::filesystem::path& path, ImageFileInfo* info) {
  if (!std::filesystem::exists(path)) ThrowFileError(path, "file not found");
  const std::string bytes = ReadTextFile(path);
  PngInfo png;
  Image image = DecodePng(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(),
                          path.string(), &png);
  if (info) {
    info->bits_per_channel = png.bits_per_channel;
    info->floating_point = false;
    info->channel_names = DefaultChannelNames(png.channels);
  }
  return image;
}

Image ReadNpyImage(const std::filesystem::path& path, ImageFileInfo* info) {
  NpyArray array = ReadNpy(path);
  if (array.shape.size() != 2 && array.shape.size() != 3) {
    ThrowFileError(path, "expected an H x W or H x W x C array, found rank " +
                             std::to_string(array.shape.size()));
  }
  const size_t channels = array.shape.size() == 3 ? array.shape[2] : 1;
  CheckImageSize(path, "the array", static_cast<int64_t>(array.shape[1]),
                 static_cast<int64_t>(array.shape[0]), static_cast<int64_t>(channels));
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

// An EXR file through OpenImageIO, as float (half channels widened).
Image ReadExrImage(const std::filesystem::path& path, ImageFileInfo* info) {
  if (!std::filesystem::exists(path)) ThrowFileError(path, "file not found");
  const ExrLayout layout = CheckExrHeader(path);
  Image image;
  if (ReadFloatScanlineExr(path, layout, &image, info)) return image;
  if (ReadScanlineExr(path, &image, info)) return image;
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);  // Keep stored values; never premultiply.
  const auto input = OpenExrInput(path, &config);
  const OIIO::ImageSpec& spec = input->spec();
  CheckImageSize(path, "the image", spec.width, spec.height, spec.nchannels);
  image = Image(spec.width, spec.height, spec.nchannels);
  if (!input->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, image.pixels.data()))
    ThrowFileError(path, "corrupt or truncated image: " + OneLine(input->geterror()));
  if (info) {
    info->bits_per_channel = static_cast<int>(spec.format.size() * 8);
    info->floating_point = spec.format.basetype == OIIO::TypeDesc::FLOAT ||
                           spec.format.basetype == OIIO::TypeDesc::HALF;
    info->channel_names = spec.channelnames;
  }
  input->close();
  return image;
}

// True if every value is finite and within half's range.
bool FitsHalf(const std::vector<float>& values) {
  return std::all_of(values.begin(), values.end(),
                     [](float v) { return std::fabs(v) <= kHalfMax; });
}

// PNG code values of image (clamped to [0, 1], NaN as 0, rounded to nearest): T is uint8_t or
// uint16_t. Rounding is ours, not the library's, and one pass, not a float copy plus a
// conversion.
template <typename T>
std::vector<T> PngCodes(const Image& image, bool srgb) {
  std::vector<T> codes(image.pixels.size());
  if (srgb && sizeof(T) == 1) {
    const Srgb8Encoder encode;
    for (size_t i = 0; i < codes.size(); ++i)
      codes[i] = encode(image.pixels[i]);
    return codes;
  }
  const float scale = sizeof(T) == 1 ? 255.0f : 65535.0f;
  for (size_t i = 0; i < codes.size(); ++i) {
    const float v = image.pixels[i];
    const float clamped = std::isfinite(v) ? std::clamp(v, 0.0f, 1.0f) : 0.0f;
    codes[i] = static_cast<T>(std::lround((srgb ? LinearToSrgb(clamped) : clamped) * scale));
  }
  return codes;
}

// The OS reason a file cannot be written at path (strerror of a trial open), or "" if it can
// be: the image library's messages name the temporary file and often give no reason.
std::string WriteProblem(const std::filesystem::path& path) {
  std::FILE* file = std::fopen(path.c_str(), "ab");
  if (!file) return std::strerror(errno);
  std::fclose(file);
  return "";
}

// The reason an image write to temp failed: the OS's, else the library's message (one line).
std::string WriteFailure(const std::filesystem::path& temp, const std::string& library_message) {
  std::string reason = WriteProblem(temp);
  if (reason.empty()) reason = OneLine(library_message);
  return reason.empty() ? "the image library gave no reason" : reason;
}

void WriteOiioImage(const std::filesystem::path& temp, const std::filesystem::path& target,
                    const Image& image, const ImageWriteOptions& options, bool png) {
  OIIO::TypeDesc format = OIIO::TypeDesc::FLOAT;
  if (!png && options.exr_half && FitsHalf(image.pixels)) format = OIIO::TypeDesc::HALF;
  if (png) format = options.png_bits == 16 ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::UINT8;
  OIIO::ImageSpec spec(image.width, image.height, image.channels, format);
  if (png) {
    spec.attribute("png:compressionLevel", options.png_compression_level);
    // One row filter, Average, instead of libpng's per-row trial of all five: measured on
    // rendered and coded 640x480 frames, the same size within 0.2 % and 30 % less time.
    spec.attribute("png:filter", kPngFilterAverage);
  } else {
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
  auto output = OIIO::ImageOutput::create(temp.string());
  if (!output || !output->open(temp.string(), spec)) {
    ThrowFileError(target, "cannot write image: " +
                               WriteFailure(temp, output ? output->geterror() : OIIO::geterror()));
  }
  bool written = false;
  if (!png) {
    written = output->write_image(OIIO::TypeDesc::FLOAT, image.pixels.data());
  } else if (options.png_bits == 16) {
    written = output->write_image(format, PngCodes<uint16_t>(image, options.png_srgb).data());
  } else {
    written = output->write_image(format, PngCodes<uint8_t>(image, options.png_srgb).data());
  }
  if (!written || !output->close()) {
    ThrowFileError(target, "cannot write image: " + WriteFailure(temp, output->geterror()));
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
  if (ext == ".png") return ReadPngImage(path, info);
  if (ext == ".exr") return ReadExrImage(path, info);
  ThrowFileError(path, "unsupported image extension '" + ext + "' (use .png, .exr or .npy)");
}

std::string ImageFileProblem(const std::filesystem::path& path, int width, int height) {
  try {
    const Image image = ReadImage(path);
    if (image.width == width && image.height == height) return "";
    return path.string() + ": is " + SizeText(image.width, image.height) + ", expected " +
           SizeText(width, height);
  } catch (const Error& e) {
    return e.what();
  }
}

void ReadImageSize(const std::filesystem::path& path, int* width, int* height) {
  int channels = 0;
  ReadImageShape(path, width, height, &channels);
}

void ReadImageShape(const std::filesystem::path& path, int* width, int* height, int* channels) {
  const std::string ext = LowerExtension(path);
  if (ext != ".png" && ext != ".exr") {
    const Image image = ReadImage(path);
    *width = image.width;
    *height = image.height;
    *channels = image.channels;
    return;
  }
  if (!std::filesystem::exists(path)) ThrowFileError(path, "file not found");
  if (ext == ".exr") CheckExrHeader(path);
  if (ext == ".png") {
    const std::string bytes = ReadFileStart(path, kPngHeaderBytes);
    const PngInfo png = PngHeaderInfo(reinterpret_cast<const unsigned char*>(bytes.data()),
                                      bytes.size(), path.string());
    CheckImageSize(path, "the image", png.width, png.height, png.channels);
    *width = png.width;
    *height = png.height;
    *channels = png.channels;
    return;
  }
  const auto input = OpenExrInput(path);
  CheckImageSize(path, "the image", input->spec().width, input->spec().height,
                 input->spec().nchannels);
  *width = input->spec().width;
  *height = input->spec().height;
  *channels = input->spec().nchannels;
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
