#include "optics/coded_frame.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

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

// Parses "<prefix>.<k>" into k; false if name has another form.
bool ParseLayerChannel(const std::string& name, char* prefix, int* k) {
  if (name.size() < 3 || name[1] != '.') return false;
  for (size_t i = 2; i < name.size(); ++i) {
    if (name[i] < '0' || name[i] > '9') return false;
  }
  if (name.size() > 8) return false;
  *prefix = name[0];
  *k = std::stoi(name.substr(2));
  return true;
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

LayerScene ReadLayerStack(const std::filesystem::path& path, int layer_count) {
  ImageFileInfo info;
  const Image raw = ReadImage(path, &info);
  // Channel index of (prefix, layer), -1 if absent.
  std::map<std::pair<char, int>, int> index;
  for (size_t i = 0; i < info.channel_names.size(); ++i) {
    char prefix = 0;
    int k = 0;
    if (!ParseLayerChannel(info.channel_names[i], &prefix, &k)) continue;
    if (prefix != 'A' && prefix != 'R' && prefix != 'G' && prefix != 'B') continue;
    if (k >= layer_count) {
      ThrowFileError(path, "channel " + info.channel_names[i] + " names layer " +
                               std::to_string(k) + " but the PSF bank has " +
                               std::to_string(layer_count) + " layers");
    }
    index[{prefix, k}] = static_cast<int>(i);
  }
  const size_t pixels = raw.PixelCount();
  std::vector<float> coverage(pixels * layer_count);
  std::vector<float> radiance(pixels * layer_count * 3);
  const char prefixes[4] = {'A', 'R', 'G', 'B'};
  for (int k = 0; k < layer_count; ++k) {
    int channel[4];
    for (int j = 0; j < 4; ++j) {
      auto it = index.find({prefixes[j], k});
      if (it == index.end()) {
        ThrowFileError(path, std::string("no channel ") + prefixes[j] + "." + std::to_string(k) +
                                 " (a layer stack needs A.k R.k G.k B.k for k = 0.." +
                                 std::to_string(layer_count - 1) + ")");
      }
      channel[j] = it->second;
    }
    for (size_t p = 0; p < pixels; ++p) {
      const float a = raw.pixels[p * raw.channels + channel[0]];
      if (!std::isfinite(a) || a < -1e-3f || a > 1.001f) {
        ThrowFileError(path, "coverage A." + std::to_string(k) + " at pixel " + std::to_string(p) +
                                 " is " + std::to_string(a) + ", outside [0, 1]");
      }
      coverage[static_cast<size_t>(k) * pixels + p] = std::clamp(a, 0.0f, 1.0f);
      for (int c = 0; c < 3; ++c) {
        const float v = raw.pixels[p * raw.channels + channel[c + 1]];
        if (!std::isfinite(v)) {
          ThrowFileError(path, std::string("radiance ") + prefixes[c + 1] + "." +
                                   std::to_string(k) + " is not finite at pixel " +
                                   std::to_string(p));
        }
        radiance[(static_cast<size_t>(k) * pixels + p) * 3 + c] = v;
      }
    }
  }
  return LayerScene::FromLayers(raw.width, raw.height, layer_count, std::move(coverage),
                                std::move(radiance));
}

bool UsesLayerStack(const CodeFrameFiles& files, const CodeFrameOptions& options) {
  return !files.layers.empty() && options.simulation.model == CodingModel::kLayered;
}

LayerScene ReadFrameScene(const CodeFrameFiles& files, const CodeFrameOptions& options,
                          const PsfBank& bank) {
  if (UsesLayerStack(files, options)) {
    const int guard = files.layers_guard_px;
    Ensure(guard >= 0, files.layers.string() + ": negative guard band");
    LayerScene scene = ReadLayerStack(files.layers, bank.DepthCount());
    if (scene.width() <= 2 * guard || scene.height() <= 2 * guard) {
      ThrowFileError(files.layers, "layer stack is " + SizeText(scene.width(), scene.height()) +
                                       ", too small for a guard band of " + std::to_string(guard) +
                                       " pixels");
    }
    if (!files.rgb.empty() && std::filesystem::exists(files.rgb)) {
      const Image rgb = ReadImage(files.rgb);
      if (rgb.width + 2 * guard != scene.width() || rgb.height + 2 * guard != scene.height()) {
        ThrowFileError(files.layers, "layer stack is " + SizeText(scene.width(), scene.height()) +
                                         " but the RGB image " + files.rgb.string() + " is " +
                                         SizeText(rgb.width, rgb.height) + " (guard band " +
                                         std::to_string(guard) + " pixels)");
      }
    }
    return scene;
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
  const Image image = UsesLayerStack(files, options) || files.rgb.empty() ? ReadImage(files.layers)
                                                                          : ReadImage(files.rgb);
  *width = image.width;
  *height = image.height;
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

CodeFrameSeconds CodeFrame(const CodedImageSimulator& simulator, const PsfBank& bank,
                           const CodeFrameFiles& files, const CodeFrameOptions& options,
                           const std::filesystem::path& out, int num_threads) {
  CodeFrameSeconds seconds;
  auto start = std::chrono::steady_clock::now();
  auto lap = [&start](double* stage) {  // Adds the time since the last lap to *stage.
    const auto now = std::chrono::steady_clock::now();
    *stage += std::chrono::duration<double>(now - start).count();
    start = now;
  };
  const LayerScene scene = ReadFrameScene(files, options, bank);
  if (scene.width() != simulator.width() || scene.height() != simulator.height()) {
    ThrowFileError(files.rgb.empty() ? files.layers : files.rgb,
                   "frame is " + SizeText(scene.width(), scene.height()) +
                       " but earlier frames are " +
                       SizeText(simulator.width(), simulator.height()));
  }
  lap(&seconds.read);
  Image coded = simulator.Simulate(scene, num_threads);
  lap(&seconds.simulate);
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
  lap(&seconds.write);
  return seconds;
}

}  // namespace codedvo::optics
