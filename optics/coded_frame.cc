#include "optics/coded_frame.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/deep_layers.h"
#include "core/depth_io.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/progress.h"
#include "core/srgb.h"

namespace codedvo::optics {
namespace {

// linear/<stem>.exr cropped by guard_px per side to depth's size. Throws naming the file if it
// is not a float image, does not fit, or holds negative or non-finite radiance.
Image ReadLinearRadiance(const std::filesystem::path& path, int guard_px, const Image& depth) {
  Ensure(guard_px >= 0, path.string() + ": negative guard band");
  ImageFileInfo info;
  const Image raw = ReadImage(path, &info);
  if (!info.floating_point || (raw.channels != 3 && raw.channels != 4))
    ThrowFileError(path, "expected linear RGB radiance (float EXR, 3 or 4 channels)");
  if (raw.width != depth.width + 2 * guard_px || raw.height != depth.height + 2 * guard_px) {
    ThrowFileError(path, "radiance is " + SizeText(raw.width, raw.height) + " but depth is " +
                             SizeText(depth.width, depth.height) + " (guard band " +
                             std::to_string(guard_px) + " pixels)");
  }
  Image rgb(depth.width, depth.height, 3);
  for (int y = 0; y < rgb.height; ++y) {
    for (int x = 0; x < rgb.width; ++x) {
      for (int c = 0; c < 3; ++c) {
        const float v = raw.At(x + guard_px, y + guard_px, c);
        if (!std::isfinite(v) || v < 0)
          ThrowFileError(path, "radiance at pixel (" + std::to_string(x + guard_px) + ", " +
                                   std::to_string(y + guard_px) + ") is " + std::to_string(v) +
                                   ", not finite and >= 0");
        rgb.At(x, y, c) = v;
      }
    }
  }
  return rgb;
}

}  // namespace

void CodeFrameOptions::Check() const {
  simulation.Check();
  noise.Check();
  Ensure(std::isfinite(depth_scale) && depth_scale > 0,
         "code options: depth_scale must be positive and finite, got " + NumberText(depth_scale));
  Ensure(png_bits == 8 || png_bits == 16,
         "PNG bits must be 8 or 16, got " + std::to_string(png_bits));
  Ensure(png_compression_level >= 0 && png_compression_level <= 9,
         "code options: png_compression_level must be in 0..9, got " +
             std::to_string(png_compression_level));
}

OptionTable<CodeFrameOptions> CodeFrameOptions::Table() {
  using O = CodeFrameOptions;
  OptionTable<O> t;
  t.AddEnum(
      "model", [](O& o) -> CodingModel& { return o.simulation.model; }, kCodingModelNames,
      "image formation model");
  t.AddEnum(
      "border", [](O& o) -> BorderMode& { return o.simulation.border; }, kBorderModeNames,
      "values outside the image");
  t.AddAt<int>(
      "fft_size", [](O& o) -> int& { return o.simulation.fft_size; },
      "tile FFT size in pixels, even, <= 4096 (0: automatic, 64 for 23x23 PSFs)");
  t.AddEnum(
      "colorspace", [](O& o) -> Colorspace& { return o.colorspace; }, kColorspaceNames,
      "srgb: linearise 8/16-bit PNG inputs and sRGB-encode PNG outputs; srgb-as-linear: blur raw "
      "code values like CodedVO");
  t.AddEnum(
      "invalid_depth", [](O& o) -> InvalidDepthPolicy& { return o.invalid_depth; },
      kInvalidDepthPolicyNames,
      "depth 0, negative, NaN or inf: error, or map to the far / near layer");
  t.Add("depth_scale", &O::depth_scale,
        "integer depth PNGs: code values per metre (5000 ICL-NUIM/TUM, 1000 NYU/CodedVO); batch "
        "default: the layout's");
  t.Add("png_bits", &O::png_bits, "PNG output bits per sample, 8 or 16");
  t.Add("png_compression_level", &O::png_compression_level,
        "zlib level of PNG outputs, 0 (fastest) to 9 (smallest)");
  t.AddEnum("noise.model", [](O& o) -> NoiseModel& { return o.noise.model; }, kNoiseModelNames,
            "sensor noise model", {"noise"});
  t.AddAt<double>("noise.sigma", [](O& o) -> double& { return o.noise.gaussian_sigma; },
                  "gaussian noise: standard deviation, full-scale units (1 = white, linear)",
                  {"noise-sigma"});
  t.AddAt<double>(
      "noise.full_well_electrons", [](O& o) -> double& { return o.noise.full_well_electrons; },
      "poisson-gaussian noise: electrons at full scale (e-)");
  t.AddAt<double>(
      "noise.read_noise_electrons", [](O& o) -> double& { return o.noise.read_noise_electrons; },
      "poisson-gaussian noise: read noise standard deviation (e-)");
  t.AddAt<uint64_t>("noise.seed", [](O& o) -> uint64_t& { return o.noise.seed; },
                    "noise seed; noise depends only on (seed, frame stem)", {"seed"});
  return t;
}

void CodeFrameOptions::ReadJson(const nlohmann::json& object, const std::string& context) {
  Table().ReadJson(object, context, this);
  try {
    Check();
  } catch (const Error& e) {
    throw Error(context + ": " + e.what());
  }
}

nlohmann::json CodeFrameOptions::ToJson() const {
  return Table().ToJson(*this);
}

Image ReadLinearRgb(const std::filesystem::path& path, Colorspace colorspace, bool* was_integer) {
  ImageFileInfo info;
  Image raw = ReadImage(path, &info);
  if (raw.channels != 3 && raw.channels != 4) {
    ThrowFileError(path, "expected an RGB image (3 or 4 channels), found " +
                             std::to_string(raw.channels) + " channels");
  }
  Image rgb(raw.width, raw.height, 3);
  const bool decode = !info.floating_point && colorspace == Colorspace::kSrgb;
  // Integer files hold code / max exactly (ReadImage), so a table per code gives SrgbToLinear's
  // value without a pow per sample.
  const float max_code = decode ? static_cast<float>((1 << info.bits_per_channel) - 1) : 0.0f;
  std::vector<float> table(decode ? static_cast<size_t>(max_code) + 1 : 0);
  for (size_t code = 0; code < table.size(); ++code)
    table[code] = SrgbToLinear(static_cast<float>(code) / max_code);
  size_t bad = 0;
  for (size_t p = 0; p < rgb.PixelCount(); ++p) {
    for (int c = 0; c < 3; ++c) {
      const float v = raw.pixels[p * raw.channels + c];
      if (!std::isfinite(v)) ++bad;
      rgb.pixels[p * 3 + c] = decode ? table[std::lround(v * max_code)] : v;
    }
  }
  if (bad) ThrowFileError(path, std::to_string(bad) + " colour values are NaN or infinite");
  if (was_integer) *was_integer = !info.floating_point;
  return rgb;
}

namespace {

// The scene of deep layer file path's contents, after checking its depths and guard band.
LayerScene SceneFromDeepLayers(DeepLayers deep, const std::filesystem::path& path,
                               const std::vector<double>& depths_m, int guard_px) {
  bool same = deep.layer_depths_m.size() == depths_m.size();
  for (size_t i = 0; same && i < depths_m.size(); ++i)
    same = std::abs(deep.layer_depths_m[i] - depths_m[i]) <= 1e-6 * depths_m[i];
  if (!same) {
    ThrowFileError(path, "was rendered for " + std::to_string(deep.layer_depths_m.size()) +
                             " layer depths (codedvo:layer_depths_m) that differ from the PSF "
                             "bank's " +
                             std::to_string(depths_m.size()));
  }
  if (deep.guard_px != guard_px) {
    ThrowFileError(path, "has a guard band of " + std::to_string(deep.guard_px) +
                             " px (codedvo:guard_px) but the frame's guard band is " +
                             std::to_string(guard_px) + " px");
  }
  return LayerScene::FromDeepLayers(std::move(deep), static_cast<int>(depths_m.size()));
}

}  // namespace

LayerScene ReadLayerStack(const std::filesystem::path& path, const std::vector<double>& depths_m,
                          int guard_px) {
  return SceneFromDeepLayers(ReadDeepLayers(path), path, depths_m, guard_px);
}

FrameInput ChooseFrameInput(const CodeFrameFiles& files, const CodeFrameOptions& options) {
  const bool layered = options.simulation.model == CodingModel::kLayered;
  if (layered && !files.layers.empty()) return FrameInput::kLayers;
  if (!files.linear.empty()) return FrameInput::kLinear;
  return FrameInput::kRgb;
}

LayerScene ReadFrameScene(const CodeFrameFiles& files, const CodeFrameOptions& options,
                          const PsfBank& bank) {
  const FrameInput input = ChooseFrameInput(files, options);
  if (input == FrameInput::kLayers) {
    const int guard = files.guard_px;
    Ensure(guard >= 0, files.layers.string() + ": negative guard band");
    DeepLayers deep = ReadDeepLayers(files.layers);
    if (!files.rgb.empty() && std::filesystem::exists(files.rgb)) {
      int width = 0, height = 0;
      ReadImageSize(files.rgb, &width, &height);
      if (width + 2 * guard != deep.width || height + 2 * guard != deep.height) {
        ThrowFileError(files.layers, "layer stack is " + SizeText(deep.width, deep.height) +
                                         " but the RGB image " + files.rgb.string() + " is " +
                                         SizeText(width, height) + " (guard band " +
                                         std::to_string(guard) + " pixels)");
      }
    }
    return SceneFromDeepLayers(std::move(deep), files.layers, bank.depths_m, guard);
  }
  const Image depth = ReadDepth(files.depth, options.depth_scale);
  const std::filesystem::path& colour = input == FrameInput::kLinear ? files.linear : files.rgb;
  Image rgb = input == FrameInput::kLinear ? ReadLinearRadiance(files.linear, files.guard_px, depth)
                                           : ReadLinearRgb(files.rgb, options.colorspace);
  if (!depth.SameSize(rgb)) {
    ThrowFileError(files.depth, "depth is " + SizeText(depth.width, depth.height) +
                                    (input == FrameInput::kLinear ? " but the radiance "
                                                                  : " but the RGB image ") +
                                    colour.string() + " is " + SizeText(rgb.width, rgb.height));
  }
  std::vector<uint16_t> labels =
      AssignLayers(depth, bank.depths_m, options.invalid_depth, files.depth.string());
  return LayerScene::FromLabels(std::move(rgb), std::move(labels), bank.DepthCount());
}

void ReadFrameSize(const CodeFrameFiles& files, const CodeFrameOptions& options, int* width,
                   int* height) {
  const FrameInput input = ChooseFrameInput(files, options);
  if (input == FrameInput::kLinear) {  // Cropped to depth/'s size.
    ReadImageSize(files.depth, width, height);
    return;
  }
  if (input == FrameInput::kLayers || files.rgb.empty()) {
    const DeepLayers header = ReadDeepLayersHeader(files.layers);
    *width = header.width;
    *height = header.height;
    return;
  }
  ReadImageSize(files.rgb, width, height);
}

void WriteCodedImage(const std::filesystem::path& path, const Image& linear,
                     const CodeFrameOptions& options) {
  const std::string ext = LowerExtension(path);
  ImageWriteOptions write;
  write.png_bits = options.png_bits;
  write.png_compression_level = options.png_compression_level;
  // PNG code values are sRGB-encoded (WriteImage clamps, encodes and rounds) unless the
  // colour space says the values are the code values already.
  write.png_srgb = ext == ".png" && options.colorspace != Colorspace::kSrgbAsLinear;
  WriteImage(path, linear, write);
}

CodeFrameTimes& CodeFrameTimes::operator+=(const CodeFrameTimes& other) {
  read_s += other.read_s;
  simulate_s += other.simulate_s;
  write_s += other.write_s;
  for (const auto& [size, frames] : other.frames_by_fft_size)
    frames_by_fft_size[size] += frames;
  return *this;
}

CodeFrameTimes CodeFrame(const CodedImageSimulator& simulator, const PsfBank& bank,
                         const CodeFrameFiles& files, const CodeFrameOptions& options,
                         const std::filesystem::path& out, int num_threads) {
  using Clock = std::chrono::steady_clock;
  CodeFrameTimes times;
  auto start = Clock::now();
  const LayerScene scene = ReadFrameScene(files, options, bank);
  if (scene.width() != simulator.width() || scene.height() != simulator.height()) {
    ThrowFileError(files.rgb.empty() ? files.layers : files.rgb,
                   "frame is " + SizeText(scene.width(), scene.height()) +
                       " but earlier frames are " +
                       SizeText(simulator.width(), simulator.height()));
  }
  times.read_s = SecondsSince(start);
  start = Clock::now();
  int fft_size = 0;
  Image coded = simulator.Simulate(scene, num_threads, &fft_size);
  times.simulate_s = SecondsSince(start);
  times.frames_by_fft_size[fft_size] = 1;
  start = Clock::now();
  const FrameInput input = ChooseFrameInput(files, options);
  // layers/ are padded by the guard band (linear/ was cropped on reading); both take rgb/'s
  // exposure, which commutes with the linear blur.
  if (input == FrameInput::kLayers) coded = CropBorder(coded, files.guard_px);
  if (input != FrameInput::kRgb) {
    for (float& v : coded.pixels)
      v = static_cast<float>(files.exposure * v);
  }
  AddSensorNoise(options.noise, FrameKey(files.name), &coded);
  WriteCodedImage(out, coded, options);
  times.write_s = SecondsSince(start);
  return times;
}

}  // namespace codedvo::optics
