// Deep layer files (OpenEXR deep scanline, through OpenEXR's C++ API); see deep_layers.h.
#include "core/deep_layers.h"

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfDeepFrameBuffer.h>
#include <OpenEXR/ImfDeepScanLineInputPart.h>
#include <OpenEXR/ImfDeepScanLineOutputFile.h>
#include <OpenEXR/ImfFloatAttribute.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfMultiPartInputFile.h>
#include <OpenEXR/ImfPartType.h>
#include <OpenEXR/ImfStringAttribute.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/depth_layers.h"
#include "core/error.h"
#include "core/exr_header.h"
#include "core/json_fields.h"
#include "core/limits.h"

namespace codedvo {
namespace {

namespace fs = std::filesystem;

constexpr const char* kDepthsAttribute = "codedvo:layer_depths_m";
constexpr const char* kGuardAttribute = "codedvo:guard_px";
constexpr const char* kChannels[6] = {"Z", "A", "R", "G", "B", "layer"};
constexpr int kStripRows = 32;     // Scanlines per frame-buffer strip (bounds the pointer arrays).
constexpr float kHalfMax = 65504;  // Largest finite half.

std::string PixelText(const DeepLayers& l, size_t p, size_t s) {
  return "pixel (" + std::to_string(p % l.width) + ", " + std::to_string(p / l.width) +
         ") sample " + std::to_string(s - l.sample_offsets[p]);
}

void CheckHeaderFields(const DeepLayers& l, const fs::path& path) {
  if (l.width <= 0 || l.height <= 0)
    ThrowFileError(path, "image size " + std::to_string(l.width) + "x" + std::to_string(l.height) +
                             " is not positive");
  if (l.guard_px < 0 || 2 * l.guard_px >= std::min(l.width, l.height))
    ThrowFileError(path, std::string(kGuardAttribute) + " " + std::to_string(l.guard_px) +
                             " does not fit the image");
  CheckDepthSamples(l.layer_depths_m, path.string() + ": " + kDepthsAttribute);
}

void CheckSampleArrays(const DeepLayers& l, const fs::path& path) {
  const size_t n = l.SampleCount();
  if (l.sample_offsets.size() != l.PixelCount() + 1 || l.sample_offsets.front() != 0 ||
      l.sample_offsets.back() != n)
    ThrowFileError(path, "sample offsets do not span the image's samples");
  if (l.depth_m.size() != n || l.alpha.size() != n || l.rgb.size() != 3 * n)
    ThrowFileError(path, "per-sample channels have different lengths");
  for (size_t p = 0; p < l.PixelCount(); ++p)
    if (l.sample_offsets[p + 1] < l.sample_offsets[p])
      ThrowFileError(path, "sample offsets decrease at pixel " + std::to_string(p));
}

void CheckSample(const DeepLayers& l, size_t p, size_t s, const fs::path& path) {
  const auto fail = [&](const std::string& what) {
    ThrowFileError(path, PixelText(l, p, s) + ": " + what);
  };
  if (l.layer[s] >= l.layer_depths_m.size())
    fail("layer " + std::to_string(l.layer[s]) + " but the file has " +
         std::to_string(l.layer_depths_m.size()) + " layer depths");
  if (!(l.alpha[s] > 0.0f && l.alpha[s] <= 1.0f))  // Also rejects NaN.
    fail("coverage A = " + std::to_string(l.alpha[s]) + " is outside (0, 1]");
  if (!std::isfinite(l.depth_m[s]) || !(l.depth_m[s] > 0.0f))
    fail("depth Z = " + std::to_string(l.depth_m[s]) + " is not a positive finite number");
  for (int c = 0; c < 3; ++c)
    if (!std::isfinite(l.rgb[3 * s + c]))
      fail(std::string("radiance ") + "RGB"[c] + " is not finite");
  if (s > l.sample_offsets[p] && (l.layer[s] <= l.layer[s - 1] || l.depth_m[s] < l.depth_m[s - 1]))
    fail("samples are not sorted near to far (layer " + std::to_string(l.layer[s - 1]) + " then " +
         std::to_string(l.layer[s]) + ")");
}

// Where one channel's samples live in memory: sample s of the channel is at base + s * stride.
struct ChannelData {
  char* base;
  Imf::PixelType type;
  size_t stride;
};

// The six channels (kChannels order) of layers' sample arrays; R, G, B from rgb_half if given.
// OpenEXR's slices take char*; the write path only reads through them.
void Channels(const DeepLayers& layers, const Imath::half* rgb_half, ChannelData out[6]) {
  DeepLayers& l = const_cast<DeepLayers&>(layers);
  out[0] = {reinterpret_cast<char*>(l.depth_m.data()), Imf::FLOAT, sizeof(float)};
  out[1] = {reinterpret_cast<char*>(l.alpha.data()), Imf::FLOAT, sizeof(float)};
  for (int c = 0; c < 3; ++c) {
    out[2 + c] =
        rgb_half
            ? ChannelData{reinterpret_cast<char*>(const_cast<Imath::half*>(rgb_half + c)),
                          Imf::HALF, 3 * sizeof(Imath::half)}
            : ChannelData{reinterpret_cast<char*>(l.rgb.data() + c), Imf::FLOAT, 3 * sizeof(float)};
  }
  out[5] = {reinterpret_cast<char*>(l.layer.data()), Imf::UINT, sizeof(uint32_t)};
}

// One strip of rows [y0, y1) for a DeepFrameBuffer: per pixel its sample count and, per
// channel, where its first sample lives. Strips bound the pointer arrays to a few rows.
struct Strip {
  std::vector<uint32_t> counts;
  std::vector<char*> pointers[6];
  Imf::DeepFrameBuffer buffer;
};

// Sizes the strip's arrays for rows [y0, y1) and binds the frame buffer to them (OpenEXR
// addresses pixel (x, y) at base + x * xStride + y * yStride, so the bases are offset by y0 rows).
void BindStrip(int width, int y0, int y1, const ChannelData channels[6], Strip* strip) {
  const size_t pixels = static_cast<size_t>(y1 - y0) * width;
  strip->counts.resize(pixels);
  strip->buffer = Imf::DeepFrameBuffer();
  const ptrdiff_t count_row = static_cast<ptrdiff_t>(sizeof(uint32_t)) * width;
  strip->buffer.insertSampleCountSlice(
      Imf::Slice(Imf::UINT, reinterpret_cast<char*>(strip->counts.data()) - y0 * count_row,
                 sizeof(uint32_t), count_row));
  const ptrdiff_t row = static_cast<ptrdiff_t>(sizeof(char*)) * width;
  for (int c = 0; c < 6; ++c) {
    strip->pointers[c].resize(pixels);
    char* base = reinterpret_cast<char*>(strip->pointers[c].data()) - y0 * row;
    strip->buffer.insert(kChannels[c], Imf::DeepSlice(channels[c].type, base, sizeof(char*), row,
                                                      channels[c].stride));
  }
}

// Points the strip's pixels at their samples: the strip's first sample is sample first.
void PointStrip(const ChannelData channels[6], uint32_t first, Strip* strip) {
  for (int c = 0; c < 6; ++c) {
    uint32_t s = first;
    for (size_t i = 0; i < strip->counts.size(); ++i) {
      strip->pointers[c][i] = channels[c].base + channels[c].stride * s;
      s += strip->counts[i];
    }
  }
}

void WriteDeepFile(const fs::path& temp, const DeepLayers& l) {
  Imf::Header header(l.width, l.height);
  header.setType(Imf::DEEPSCANLINE);
  header.compression() = Imf::ZIPS_COMPRESSION;  // Deep data allows NONE, RLE, ZIPS.
  const bool half =
      std::all_of(l.rgb.begin(), l.rgb.end(), [](float v) { return std::fabs(v) <= kHalfMax; });
  // Deep output does not convert pixel types: half channels are written from half data.
  std::vector<Imath::half> rgb_half(half ? l.rgb.size() : 0);
  std::copy(l.rgb.begin(), half ? l.rgb.end() : l.rgb.begin(), rgb_half.begin());
  ChannelData channels[6];
  Channels(l, half ? rgb_half.data() : nullptr, channels);
  for (int c = 0; c < 6; ++c)
    header.channels().insert(kChannels[c], Imf::Channel(channels[c].type));
  header.insert(kDepthsAttribute, Imf::StringAttribute(nlohmann::json(l.layer_depths_m).dump()));
  header.insert(kGuardAttribute, Imf::FloatAttribute(static_cast<float>(l.guard_px)));
  Imf::DeepScanLineOutputFile file(temp.c_str(), header);
  Strip strip;
  for (int y0 = 0; y0 < l.height; y0 += kStripRows) {
    const int y1 = std::min(l.height, y0 + kStripRows);
    BindStrip(l.width, y0, y1, channels, &strip);
    const size_t first = static_cast<size_t>(y0) * l.width;
    for (size_t i = 0; i < strip.counts.size(); ++i)
      strip.counts[i] = l.sample_offsets[first + i + 1] - l.sample_offsets[first + i];
    PointStrip(channels, l.sample_offsets[first], &strip);
    file.setFrameBuffer(strip.buffer);
    file.writePixels(y1 - y0);
  }
}

DeepLayers FromHeader(const Imf::Header& header, const fs::path& path) {
  if (!header.hasType() || header.type() != Imf::DEEPSCANLINE)
    ThrowFileError(path,
                   "is not a deep scanline OpenEXR image (layers/ holds one deep sample "
                   "per occupied layer; dense A.k/R.k/G.k/B.k stacks are no longer "
                   "read: re-render the sequence)");
  const Imath::Box2i window = header.dataWindow();
  if (window.min.x != 0 || window.min.y != 0)
    ThrowFileError(path, "data window does not start at (0, 0)");
  for (const char* name : kChannels)
    if (!header.channels().findChannel(name))
      ThrowFileError(path, std::string("no channel '") + name +
                               "' (a deep layer file has Z, A, "
                               "R, G, B and layer)");
  const auto* depths = header.findTypedAttribute<Imf::StringAttribute>(kDepthsAttribute);
  const auto* guard = header.findTypedAttribute<Imf::FloatAttribute>(kGuardAttribute);
  if (!depths || !guard)
    ThrowFileError(
        path, std::string("no header attribute ") + (depths ? kGuardAttribute : kDepthsAttribute));
  DeepLayers l;
  CheckImageSize(path, "the layer file", int64_t{window.max.x} + 1, int64_t{window.max.y} + 1, 1);
  l.width = window.max.x + 1;
  l.height = window.max.y + 1;
  CheckJsonDepth(depths->value(), path.string() + ": " + kDepthsAttribute);
  const nlohmann::json parsed = nlohmann::json::parse(depths->value(), nullptr, false);
  if (!parsed.is_array() || !std::all_of(parsed.begin(), parsed.end(),
                                         [](const nlohmann::json& v) { return v.is_number(); }))
    ThrowFileError(path, std::string(kDepthsAttribute) + " is not a JSON array of numbers");
  l.layer_depths_m = parsed.get<std::vector<double>>();
  if (guard->value() != std::floor(guard->value()) || std::fabs(guard->value()) > 1e6f)
    ThrowFileError(path, std::string(kGuardAttribute) + " is not a whole number of pixels");
  l.guard_px = static_cast<int>(guard->value());
  CheckHeaderFields(l, path);
  return l;
}

// Reads the samples strip by strip: counts, then room for the strip's samples, then the samples
// (one decompression of each chunk's count table; capacity beyond the samples is never touched).
void ReadSamples(Imf::DeepScanLineInputPart& part, DeepLayers* l, const fs::path& path) {
  l->sample_offsets.assign(l->PixelCount() + 1, 0);
  const size_t expected = l->PixelCount() + l->PixelCount() / 8;  // Most pixels hold one sample.
  l->layer.reserve(expected);
  l->depth_m.reserve(expected);
  l->alpha.reserve(expected);
  l->rgb.reserve(3 * expected);
  ChannelData channels[6];
  Channels(*l, nullptr, channels);  // Types and strides; half channels are read as float.
  Strip strip;
  uint64_t total = 0;
  for (int y0 = 0; y0 < l->height; y0 += kStripRows) {
    const int y1 = std::min(l->height, y0 + kStripRows);
    BindStrip(l->width, y0, y1, channels, &strip);
    part.setFrameBuffer(strip.buffer);
    part.readPixelSampleCounts(y0, y1 - 1);
    const size_t first = static_cast<size_t>(y0) * l->width;
    uint64_t end = total;
    for (size_t i = 0; i < strip.counts.size(); ++i) {
      end += strip.counts[i];
      l->sample_offsets[first + i + 1] = static_cast<uint32_t>(end);
    }
    if (end > std::numeric_limits<uint32_t>::max()) ThrowFileError(path, "too many samples");
    l->layer.resize(end);
    l->depth_m.resize(end);
    l->alpha.resize(end);
    l->rgb.resize(3 * end);
    Channels(*l, nullptr, channels);  // The arrays may have moved.
    PointStrip(channels, static_cast<uint32_t>(total), &strip);
    part.readPixels(y0, y1 - 1);
    total = end;
  }
}

DeepLayers ReadDeepFile(const fs::path& path, bool samples) {
  CheckExrHeader(path);
  DeepLayers l;
  try {
    Imf::MultiPartInputFile file(path.c_str());
    if (file.parts() != 1)
      ThrowFileError(path, "has " + std::to_string(file.parts()) + " parts; expected one");
    l = FromHeader(file.header(0), path);
    if (samples) {
      Imf::DeepScanLineInputPart part(file, 0);
      ReadSamples(part, &l, path);
    }
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    ThrowFileError(path, std::string("not a readable OpenEXR file: ") + e.what());
  }
  if (samples) CheckDeepLayers(l, path);
  return l;
}

}  // namespace

void CheckDeepLayers(const DeepLayers& l, const fs::path& path) {
  CheckHeaderFields(l, path);
  CheckSampleArrays(l, path);
  for (size_t p = 0; p < l.PixelCount(); ++p)
    for (size_t s = l.sample_offsets[p]; s < l.sample_offsets[p + 1]; ++s)
      CheckSample(l, p, s, path);
}

void WriteDeepLayers(const fs::path& path, const DeepLayers& layers) {
  CheckDeepLayers(layers, path);
  WriteFileAtomically(path, [&](const fs::path& temp) {
    try {
      WriteDeepFile(temp, layers);
    } catch (const std::exception& e) {
      ThrowFileError(path, std::string("cannot write deep OpenEXR file: ") + e.what());
    }
  });
}

DeepLayers ReadDeepLayers(const fs::path& path) {
  return ReadDeepFile(path, true);
}

std::string DeepLayersFileProblem(const fs::path& path, int width, int height) {
  try {
    const DeepLayers layers = ReadDeepLayers(path);
    if (layers.width == width && layers.height == height) return "";
    return path.string() + ": is " + SizeText(layers.width, layers.height) + ", expected " +
           SizeText(width, height);
  } catch (const Error& e) {
    return e.what();
  }
}

DeepLayers ReadDeepLayersHeader(const fs::path& path) {
  return ReadDeepFile(path, false);
}

std::vector<float> SampleTransmittance(const DeepLayers& l) {
  std::vector<float> t(l.SampleCount());
  for (size_t p = 0; p < l.PixelCount(); ++p) {
    float remaining = 1.0f;
    for (size_t s = l.sample_offsets[p]; s < l.sample_offsets[p + 1]; ++s) {
      t[s] = remaining;
      remaining *= 1.0f - l.alpha[s];
    }
  }
  return t;
}

Image FlattenDeepLayers(const DeepLayers& l) {
  Image image(l.width, l.height, 3);
  const std::vector<float> t = SampleTransmittance(l);
  for (size_t p = 0; p < l.PixelCount(); ++p)
    for (size_t s = l.sample_offsets[p]; s < l.sample_offsets[p + 1]; ++s)
      for (int c = 0; c < 3; ++c)
        image.pixels[p * 3 + c] += t[s] * l.rgb[3 * s + c];
  return image;
}

}  // namespace codedvo
