// Coded-image simulation: blurs a layered scene with a depth-dependent PSF bank.
//
// Models (h_k: PSF of bank depth k, channel c of the image uses channel c of the PSF; "*" is a
// true 2-D convolution out(p) = sum_q h(q) in(p - q), kernel centre at (K/2, K/2); M_k, L_k as
// in layer_scene.h; I = sum_k M_k L_k):
// - linear (PhaseCam3D, Wu et al. 2019; CodedVO's gather model):
//     I_c = sum_k (h_k * I) . M_k
// - layered, occlusion-aware (Ikoma et al., "Depth from Defocus with Learned Optics", ICCP 2021,
//   eq. 5), layers ordered far to near:
//     E_k = h_k * sum_{k' not nearer than k} M_k'
//     I_c = sum_k [h_k * (L_k . M_k)] / E_k . prod_{k' nearer than k} (1 - [h_k' * M_k'] / E_k')
//   evaluated far to near as S <- A_k / E_k + (1 - B_k / E_k) S. Where E_k < kEnergyFloor times
//   the PSF's sum, A_k and B_k are at most that small too and layer k is skipped at that pixel;
//   B_k / E_k is clamped to [0, 1] and A_k / E_k to >= 0 (FFT round-off). For a uniform
//   radiance the layered model returns that radiance exactly, whatever the occlusions.
// Both models use overlap-save FFT convolution on N x N tiles (valid N - K + 1 outputs each);
// per tile only layers with non-zero masks in the tile's input region (layered) or output
// region (linear) are transformed. Small tiles see fewer layers each but spend 2 (K - 1) / N of
// each side on the overlap, so under automatic sizing each frame counts the transforms it would
// take with N0 and with 2 N0 tiles and takes the cheaper: N0 for rendered rooms (a tile holds a
// layer or two), 2 N0 where every tile holds many layers. Outside the image, values are zero or
// mirrored (reflect: the edge pixel is not repeated, ...cba|abc...|cba...).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/enum_names.h"
#include "core/image.h"
#include "optics/layer_scene.h"
#include "optics/psf_bank.h"

namespace codedvo::optics {

enum class CodingModel { kLinear, kLayered };
enum class BorderMode { kZero, kReflect };

// The names of the models and borders (CodedImageOptions.model, .border; flags and JSON).
inline constexpr EnumEntry<CodingModel> kCodingModelNames[] = {{CodingModel::kLinear, "linear"},
                                                               {CodingModel::kLayered, "layered"}};
inline constexpr EnumEntry<BorderMode> kBorderModeNames[] = {{BorderMode::kZero, "zero"},
                                                             {BorderMode::kReflect, "reflect"}};

// The image coordinate that supplies coordinate x of a padded row of length size: x itself
// inside, -1 (a zero) outside under kZero, the mirror image without repeating the edge
// (numpy's 'reflect') under kReflect.
inline int BorderSource(int x, int size, BorderMode border) {
  if (x >= 0 && x < size) return x;
  if (border == BorderMode::kZero) return -1;
  if (size == 1) return 0;
  const int period = 2 * (size - 1);
  x %= period;
  if (x < 0) x += period;
  return x < size ? x : period - x;
}

// Name <-> value through kCodingModelNames; throws "model 'x' is not one of linear, layered".
inline CodingModel ParseCodingModel(const std::string& name) {
  return ParseEnum(kCodingModelNames, name, "model");
}
inline std::string CodingModelName(CodingModel model) {
  return EnumName(kCodingModelNames, model);
}
// Name <-> value through kBorderModeNames; throws "border 'x' is not one of zero, reflect".
inline BorderMode ParseBorderMode(const std::string& name) {
  return ParseEnum(kBorderModeNames, name, "border");
}
inline std::string BorderModeName(BorderMode border) {
  return EnumName(kBorderModeNames, border);
}

// Automatic tile size: a transform of a 2 N0 tile costs this many of an N0 tile (its area,
// which the log factor of the FFT and the fixed costs per transform about cancel). Measured per
// transform with the 27-layer 23x23 bank, FFTW_MEASURE, one thread: 8.4 against 33.4 us on
// rendered rooms, 7.0 against 28.0 us on the random-depth worst case (N0 = 64).
inline constexpr double kLargerTileCost = 4.0;

// Relative threshold on E_k (see the header comment).
inline constexpr double kEnergyFloor = 1e-5;

struct CodedImageOptions {
  // Image formation model.
  CodingModel model = CodingModel::kLinear;
  // Values outside the image.
  BorderMode border = BorderMode::kZero;
  // Tile FFT size N; 0 chooses per frame between N0, the smallest power of two
  // >= max(64, 2.5 (K - 1)) (64 for the 23x23 published bank), and 2 N0 (see the header
  // comment). Otherwise it must be >= 2 K - 1.
  int fft_size = 0;
  // FFTW_MEASURE planning (about a second more to build, faster frames) instead of ESTIMATE.
  bool measure_plans = false;
  // Throws codedvo::Error naming the field that is wrong.
  void Check() const;
};

// A simulator for one (bank, image size, options): FFT plans and PSF spectra are computed once
// here. Simulate is const and may be called from several threads at once.
class CodedImageSimulator {
 public:
  // Throws if the bank fails PsfBank::Check, the size is not positive or options are bad.
  CodedImageSimulator(const PsfBank& bank, int width, int height, const CodedImageOptions& options);
  ~CodedImageSimulator();
  CodedImageSimulator(CodedImageSimulator&&) noexcept;
  CodedImageSimulator& operator=(CodedImageSimulator&&) noexcept;

  // The coded RGB image (linear, same size as the scene) of scene, whose layers are the bank's
  // depths (index 0 nearest). num_threads tiles run in parallel (<= 0: all cores). Throws if
  // the scene's size or layer count differ from the simulator's.
  // If fft_size is given it receives the tile FFT size the frame was coded with.
  Image Simulate(const LayerScene& scene, int num_threads, int* fft_size = nullptr) const;
  // As Simulate, into *out, reusing its storage when it is already width x height x 3 (a batch
  // or benchmark loop then allocates nothing frame-sized).
  void SimulateInto(const LayerScene& scene, int num_threads, Image* out,
                    int* fft_size = nullptr) const;

  int width() const;
  int height() const;
  // The tile FFT size N: options.fft_size, or the automatic size for the bank's kernel.
  int fft_size() const;
  // The sizes a frame may be coded with: fft_size(), and under automatic sizing also 2 N where
  // the image holds more than one such tile (see the header comment).
  std::vector<int> fft_sizes() const;
  const CodedImageOptions& options() const;

  struct Impl;  // Opaque: plans, spectra (defined in coded_image.cc).

 private:
  std::unique_ptr<Impl> impl_;
};

// The tile FFT size N0 for kernel size K when options.fft_size is 0 (frames may take 2 N0).
int AutomaticFftSize(int kernel_size);

}  // namespace codedvo::optics
