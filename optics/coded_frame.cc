#include "optics/coded_frame.h"

#include <algorithm>
#include <cmath>

#include "core/deep_layers.h"
#include "core/depth_io.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/json_fields.h"
#include "core/srgb.h"

namespace codedvo::optics {
namespace {

std::string SizeText(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

}  // namespace

Colorspace ParseColorspace(const std::string& name) {
  if (name == "srgb") return Colorspace::kSrgb;
  if (name == "srgb-as-linear") return Colorspace::kSrgbAsLinear;
  throw Error("colorspace '" + name + "' is not one of srgb, srgb-as-linear");
}

std::string ColorspaceName(Colorspace colorspace) {
  return colorspace == Colorspace::kSrgbAsLinear ? "srgb-as-linear" : "srgb";
}

void CodeFrameOptions::Check() const {
  simulation.Check();
  noise.Check();
  Ensure(std::isfinite(depth_scale) && depth_scale > 0, "depth scale must be positive");
  Ensure(png_bits == 8 || png_bits == 16,
         "PNG bits must be 8 or 16, got " + std::to_string(png_bits));
}

void CodeFrameOptions::ReadJson(const nlohmann::json& object, const std::string& context) {
  Ensure(object.is_object(), context + ": expected a JSON object");
  JsonFields fields(object, context);
  std::string model = CodingModelName(simulation.model);
  std::string border = BorderModeName(simulation.border);
  std::string space = ColorspaceName(colorspace);
  std::string invalid = InvalidDepthPolicyName(invalid_depth);
  fields.Get("model", &model);
  fields.Get("border", &border);
  fields.Get("fft_size", &simulation.fft_size);
  fields.Get("colorspace", &space);
  fields.Get("invalid_depth", &invalid);
  fields.Get("depth_scale", &depth_scale);
  fields.Get("png_bits", &png_bits);
  if (fields.Has("noise")) {
    const nlohmann::json noise_object = fields.Object("noise");
    Ensure(noise_object.is_object(), context + ": noise must be an object");
    JsonFields noise_fields(noise_object, context + ": noise");
    std::string noise_model = NoiseModelName(noise.model);
    noise_fields.Get("model", &noise_model);
    noise_fields.Get("sigma", &noise.gaussian_sigma);
    noise_fields.Get("full_well_electrons", &noise.full_well_electrons);
    noise_fields.Get("read_noise_electrons", &noise.read_noise_electrons);
    noise_fields.Get("seed", &noise.seed);
    noise_fields.Finish();
    try {
      noise.model = ParseNoiseModel(noise_model);
    } catch (const Error& e) {
      throw Error(context + ": " + e.what());
    }
  }
  fields.Finish();
  try {
    simulation.model = ParseCodingModel(model);
    simulation.border = ParseBorderMode(border);
    colorspace = ParseColorspace(space);
    invalid_depth = ParseInvalidDepthPolicy(invalid);
    Check();
  } catch (const Error& e) {
    throw Error(context + ": " + e.what());
  }
}

nlohmann::json CodeFrameOptions::ToJson() const {
  return {{"model", CodingModelName(simulation.model)},
          {"border", BorderModeName(simulation.border)},
          {"fft_size", simulation.fft_size},
          {"colorspace", ColorspaceName(colorspace)},
          {"invalid_depth", InvalidDepthPolicyName(invalid_depth)},
          {"depth_scale", depth_scale},
          {"png_bits", png_bits},
          {"noise",
           {{"model", NoiseModelName(noise.model)},
            {"sigma", noise.gaussian_sigma},
            {"full_well_electrons", noise.full_well_electrons},
            {"read_noise_electrons", noise.read_noise_electrons},
            {"seed", noise.seed}}}};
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
  size_t bad = 0;
  for (size_t p = 0; p < rgb.PixelCount(); ++p) {
    for (int c = 0; c < 3; ++c) {
      const float v = raw.pixels[p * raw.channels + c];
      if (!std::isfinite(v)) ++bad;
      rgb.pixels[p * 3 + c] = decode ? SrgbToLinear(v) : v;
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

bool UsesLayerStack(const CodeFrameFiles& files, const CodeFrameOptions& options) {
  return !files.layers.empty() && options.simulation.model == CodingModel::kLayered;
}

LayerScene ReadFrameScene(const CodeFrameFiles& files, const CodeFrameOptions& options,
                          const PsfBank& bank) {
  if (UsesLayerStack(files, options)) {
    const int guard = files.layers_guard_px;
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
  Image rgb = ReadLinearRgb(files.rgb, options.colorspace);
  const Image depth = ReadDepth(files.depth, options.depth_scale);
  if (!depth.SameSize(rgb)) {
    ThrowFileError(files.depth, "depth is " + SizeText(depth.width, depth.height) +
                                    " but the RGB image " + files.rgb.string() + " is " +
                                    SizeText(rgb.width, rgb.height));
  }
  std::vector<uint16_t> labels =
      AssignLayers(depth, bank.depths_m, options.invalid_depth, files.depth.string());
  return LayerScene::FromLabels(std::move(rgb), std::move(labels), bank.DepthCount());
}

void ReadFrameSize(const CodeFrameFiles& files, const CodeFrameOptions& options, int* width,
                   int* height) {
  if (UsesLayerStack(files, options) || files.rgb.empty()) {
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
  if (ext != ".png" || options.colorspace == Colorspace::kSrgbAsLinear) {
    WriteImage(path, linear, write);
    return;
  }
  Image encoded = linear;
  for (float& v : encoded.pixels)
    v = LinearToSrgb(std::clamp(std::isfinite(v) ? v : 0.0f, 0.0f, 1.0f));
  WriteImage(path, encoded, write);  // WriteImage rounds to the PNG's code values.
}

void CodeFrame(const CodedImageSimulator& simulator, const PsfBank& bank,
               const CodeFrameFiles& files, const CodeFrameOptions& options,
               const std::filesystem::path& out, int num_threads) {
  const LayerScene scene = ReadFrameScene(files, options, bank);
  if (scene.width() != simulator.width() || scene.height() != simulator.height()) {
    ThrowFileError(files.rgb.empty() ? files.layers : files.rgb,
                   "frame is " + SizeText(scene.width(), scene.height()) +
                       " but earlier frames are " +
                       SizeText(simulator.width(), simulator.height()));
  }
  Image coded = simulator.Simulate(scene, num_threads);
  if (UsesLayerStack(files, options)) {  // Exposure as rgb/, then drop the guard band.
    const int g = files.layers_guard_px;
    Image cropped(coded.width - 2 * g, coded.height - 2 * g, 3);
    for (int y = 0; y < cropped.height; ++y)
      for (int x = 0; x < cropped.width; ++x)
        for (int c = 0; c < 3; ++c)
          cropped.At(x, y, c) =
              static_cast<float>(files.layers_exposure * coded.At(x + g, y + g, c));
    coded = std::move(cropped);
  }
  AddSensorNoise(options.noise, FrameKey(files.name), &coded);
  WriteCodedImage(out, coded, options);
}

}  // namespace codedvo::optics
