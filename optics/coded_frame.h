// One coded frame from files: reads the all-in-focus RGB, the metric depth (or a rendered layer
// stack), simulates the coded image and writes it. Colour: 8/16-bit PNG inputs are sRGB and are
// linearised (IEC 61966-2-1) before blurring, PNG outputs are sRGB-encoded and rounded; EXR and
// .npy are linear both ways. Colorspace kSrgbAsLinear applies no transfer function anywhere,
// which reproduces CodedVO's blurring of raw 8-bit values (but rounds, not truncates).
// Layer stacks (sequence folder layers/NNNNNN.exr): channels A.k (coverage) and R.k G.k B.k
// (mean radiance of the samples in layer k, linear) for every bank layer k = 0..D-1, nearest
// first; see layer_scene.h.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "core/image.h"
#include "optics/coded_image.h"
#include "optics/layer_scene.h"
#include "optics/psf_bank.h"
#include "optics/sensor_noise.h"

namespace codedvo::optics {

enum class Colorspace { kSrgb, kSrgbAsLinear };

// "srgb" / "srgb-as-linear"; throws naming the value otherwise.
Colorspace ParseColorspace(const std::string& name);
std::string ColorspaceName(Colorspace colorspace);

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
  // Optional sensor noise, added to the linear coded image.
  SensorNoiseOptions noise;
  // Throws codedvo::Error naming the field that is wrong.
  void Check() const;
  // Reads keys model, border, fft_size, colorspace, invalid_depth, depth_scale, png_bits,
  // noise {model, sigma, full_well_electrons, read_noise_electrons, seed}; unknown keys are
  // errors naming the key and context. Missing keys keep the values already in *this.
  void ReadJson(const nlohmann::json& object, const std::string& context);
  nlohmann::json ToJson() const;
};

// The input files of one frame.
struct CodeFrameFiles {
  std::filesystem::path rgb;     // All-in-focus colour (.png sRGB, .exr / .npy linear).
  std::filesystem::path depth;   // Metric depth (.exr, .png with depth_scale, .npy).
  std::filesystem::path layers;  // Optional layer stack; the layered model uses it if set.
  std::string name;              // Frame name keying the sensor noise (e.g. the stem).
  int layers_guard_px = 0;       // The layer stack is padded by this many pixels per side;
                                 // the coded image is cropped back (renderer --guard).
  double layers_exposure = 1.0;  // Multiplies the layer stack's radiance (rgb/'s exposure).
};

// Reads an RGB image as linear values (see the header comment). Throws naming the file if it is
// missing, corrupt, not 3/4 channels or holds non-finite values. *was_integer reports whether
// the file was an 8/16-bit PNG.
Image ReadLinearRgb(const std::filesystem::path& path, Colorspace colorspace,
                    bool* was_integer = nullptr);

// Reads a layer stack with layer_count layers. Throws naming the file for a missing channel, a
// layer index beyond the bank, or non-finite / out-of-range values.
LayerScene ReadLayerStack(const std::filesystem::path& path, int layer_count);

// True when the frame is coded from its layer stack: files.layers is set and the model is
// layered.
bool UsesLayerStack(const CodeFrameFiles& files, const CodeFrameOptions& options);

// The scene of one frame: the layer stack if UsesLayerStack, else RGB + depth assigned to the
// bank's depths. Checks that the sizes agree (a stack is the RGB size plus the guard band).
LayerScene ReadFrameScene(const CodeFrameFiles& files, const CodeFrameOptions& options,
                          const PsfBank& bank);

// Width and height of the frame's scene (the padded stack size for layer stacks), read from its
// files.
void ReadFrameSize(const CodeFrameFiles& files, const CodeFrameOptions& options, int* width,
                   int* height);

// Writes a linear coded image by extension (.png sRGB-encoded per colorspace, .exr, .npy),
// atomically.
void WriteCodedImage(const std::filesystem::path& path, const Image& linear,
                     const CodeFrameOptions& options);

// Wall seconds spent in each stage of one CodeFrame call.
struct CodeFrameSeconds {
  double read = 0;      // ReadFrameScene: decoding the input files and assigning layers.
  double simulate = 0;  // CodedImageSimulator::Simulate.
  double write = 0;     // Exposure and guard crop, sensor noise, WriteCodedImage.
};

// Reads, simulates (num_threads within the frame; the simulator is built for the scene size),
// applies the layer stack's exposure and guard crop, adds noise and writes out. Returns the
// seconds of each stage.
CodeFrameSeconds CodeFrame(const CodedImageSimulator& simulator, const PsfBank& bank,
                           const CodeFrameFiles& files, const CodeFrameOptions& options,
                           const std::filesystem::path& out, int num_threads);

}  // namespace codedvo::optics
