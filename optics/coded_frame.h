// One coded frame from files: reads the all-in-focus RGB, the metric depth (or a rendered layer
// stack), simulates the coded image and writes it. Colour: 8/16-bit PNG inputs are sRGB and are
// linearised (IEC 61966-2-1) before blurring, PNG outputs are sRGB-encoded and rounded; EXR and
// .npy are linear both ways. Colorspace kSrgbAsLinear applies no transfer function anywhere,
// which reproduces CodedVO's blurring of raw 8-bit values (but rounds, not truncates).
// Layer stacks (sequence folder layers/NNNNNN.exr) are deep OpenEXR files (core/deep_layers.h):
// per pixel one sample per occupied bank layer, near to far, in OpenEXR's deep convention; they
// are read sparsely into a sampled LayerScene (layer_scene.h). Dense stacks are an error.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/enum_names.h"
#include "core/image.h"
#include "core/option_table.h"
#include "optics/coded_image.h"
#include "optics/layer_scene.h"
#include "optics/psf_bank.h"
#include "optics/sensor_noise.h"

namespace codedvo::optics {

enum class Colorspace { kSrgb, kSrgbAsLinear };

// The colour spaces' names (CodeFrameOptions.colorspace; flags and JSON).
inline constexpr EnumEntry<Colorspace> kColorspaceNames[] = {
    {Colorspace::kSrgb, "srgb"}, {Colorspace::kSrgbAsLinear, "srgb-as-linear"}};

// Name <-> value through kColorspaceNames; throws "colorspace 'x' is not one of srgb,
// srgb-as-linear".
inline Colorspace ParseColorspace(const std::string& name) {
  return ParseEnum(kColorspaceNames, name, "colorspace");
}
inline std::string ColorspaceName(Colorspace colorspace) {
  return EnumName(kColorspaceNames, colorspace);
}

struct CodeFrameOptions {
  // Model, border, FFT size.
  CodedImageOptions simulation;
  // Transfer function at 8/16-bit file boundaries.
  Colorspace colorspace = Colorspace::kSrgb;
  // Depth 0, negative, NaN or inf: error, or map to the far / near layer.
  InvalidDepthPolicy invalid_depth = InvalidDepthPolicy::kError;
  // Integer depth PNGs hold metres * depth_scale (5000 TUM / ICL-NUIM, 1000 NYU / CodedVO).
  double depth_scale = 5000.0;
  // Sample depth of PNG outputs, 8 or 16.
  int png_bits = 8;
  // zlib level of PNG outputs, 0-9. A coded 640x480 frame (Average row filter, one thread):
  // level 2 takes 15 ms for 431 KB, 3 takes 24 ms for 422 KB, zlib's default 6 106 ms for
  // 403 KB; writing is a third of a depth-map frame's time.
  int png_compression_level = 2;
  // Optional sensor noise, added to the linear coded image.
  SensorNoiseOptions noise;
  // Throws codedvo::Error naming the field that is wrong.
  void Check() const;
  // Reads keys model, border, fft_size, colorspace, invalid_depth, depth_scale, png_bits,
  // noise {model, sigma, full_well_electrons, read_noise_electrons, seed}; unknown keys are
  // errors naming the key and context. Missing keys keep the values already in *this.
  void ReadJson(const nlohmann::json& object, const std::string& context);
  nlohmann::json ToJson() const;
  // The one binding of every field: JSON key, help and CLI flag.
  static OptionTable<CodeFrameOptions> Table();
};

// The input files of one frame.
struct CodeFrameFiles {
  std::filesystem::path rgb;       // All-in-focus colour (.png sRGB, .exr / .npy linear).
  std::filesystem::path depth;     // Metric depth (.exr, .png with depth_scale, .npy).
  std::filesystem::path layers;    // Optional layer stack; the layered model uses it if set.
  std::string name;                // Frame name keying the sensor noise (e.g. the stem).
  int guard_px = 0;                // layers and linear are padded by this many pixels per side;
                                   // the coded image is cropped back (renderer guard band).
  double exposure = 1.0;           // Multiplies the radiance of layers and linear (rgb/'s
                                   // exposure); the result is clipped only after the blur, as a
                                   // sensor saturates.
  std::filesystem::path linear{};  // Optional HDR radiance (sequence folder linear/, padded by
                                   // guard_px); used instead of rgb if set (and, for the
                                   // layered model, layers is not).
};

// The radiance a frame is coded from, given its files and the model.
enum class FrameInput {
  kRgb,     // rgb + depth: the 8/16-bit image is clipped to [0, 1] before the blur.
  kLayers,  // layers (layered model): HDR layer radiance x exposure, guard band cropped after.
  kLinear,  // linear + depth: HDR radiance x exposure, guard band cropped before (depth/ is
            // cropped), clipped after the blur.
};

// Which input CodeFrame uses: kLayers if files.layers is set and the model is layered, else
// kLinear if files.linear is set (both models code the same HDR radiance), else kRgb.
FrameInput ChooseFrameInput(const CodeFrameFiles& files, const CodeFrameOptions& options);

// The inputs' names: the folder each comes from, for run records.
inline constexpr EnumEntry<FrameInput> kFrameInputNames[] = {
    {FrameInput::kRgb, "rgb"}, {FrameInput::kLayers, "layers"}, {FrameInput::kLinear, "linear"}};

// "rgb", "layers" or "linear" (kFrameInputNames).
inline std::string FrameInputName(FrameInput input) {
  return EnumName(kFrameInputNames, input);
}

// Reads an RGB image as linear values (see the header comment). Throws naming the file if it is
// missing, corrupt, not 3/4 channels or holds non-finite values. *was_integer reports whether
// the file was an 8/16-bit PNG.
Image ReadLinearRgb(const std::filesystem::path& path, Colorspace colorspace,
                    bool* was_integer = nullptr);

// Reads a deep layer file rendered for the bank depths depths_m (metres) with a guard band of
// guard_px pixels. Throws naming the file if ReadDeepLayers does (missing channel, layer index
// beyond the file's depths, bad values, unsorted samples, a dense file) or if its depths or guard
// band differ from the given ones.
LayerScene ReadLayerStack(const std::filesystem::path& path, const std::vector<double>& depths_m,
                          int guard_px);

// The scene of one frame (ChooseFrameInput): the layer stack, or the RGB or HDR radiance with
// its depth assigned to the bank's depths. Checks that the sizes agree (a stack or linear/ is
// the depth size plus the guard band). The radiance is not yet scaled by the exposure.
LayerScene ReadFrameScene(const CodeFrameFiles& files, const CodeFrameOptions& options,
                          const PsfBank& bank);

// Width and height of the frame's scene (the padded size for layer stacks, the cropped size
// for linear/), read from its files.
void ReadFrameSize(const CodeFrameFiles& files, const CodeFrameOptions& options, int* width,
                   int* height);

// Writes a linear coded image by extension (.png sRGB-encoded per colorspace, .exr, .npy),
// atomically.
void WriteCodedImage(const std::filesystem::path& path, const Image& linear,
                     const CodeFrameOptions& options);

// Wall seconds of the stages of CodeFrame.
struct CodeFrameTimes {
  double read_s = 0.0;                    // Reading and decoding the input files into a LayerScene.
  double simulate_s = 0.0;                // CodedImageSimulator::Simulate: the FFT kernel.
  double write_s = 0.0;                   // Exposure, crop, noise, encoding and writing the output.
  std::map<int, int> frames_by_fft_size;  // Tile FFT size -> frames coded with it.
  CodeFrameTimes& operator+=(const CodeFrameTimes& other);
};

// Reads, simulates (num_threads within the frame; the simulator is built for the scene size),
// applies the exposure and guard crop of layers / linear inputs, adds noise and writes out.
// Returns the time of each stage.
CodeFrameTimes CodeFrame(const CodedImageSimulator& simulator, const PsfBank& bank,
                         const CodeFrameFiles& files, const CodeFrameOptions& options,
                         const std::filesystem::path& out, int num_threads);

}  // namespace codedvo::optics
