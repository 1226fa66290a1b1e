// Optional sensor noise on a linear coded image, in units where 1 is full scale:
// - Gaussian: v + N(0, sigma^2);
// - Poisson-Gaussian (photon shot noise + read noise, e.g. Foi et al. 2008):
//   v' = (Poisson(v * full_well) + N(0, read^2)) / full_well, electrons -> full-scale units.
// Random numbers come from a counter-based generator (SplitMix64 finaliser over (seed, frame,
// pixel value index, draw)) and our own Box-Muller / Poisson samplers, so the noise is
// identical for a (seed, frame) on every platform and thread count (std distributions are
// implementation-defined).
#pragma once

#include <cstdint>
#include <string>

#include "core/enum_names.h"
#include "core/image.h"

namespace codedvo::optics {

enum class NoiseModel { kNone, kGaussian, kPoissonGaussian };

// The models' names (SensorNoiseOptions.model; flags and JSON noise.model).
inline constexpr EnumEntry<NoiseModel> kNoiseModelNames[] = {
    {NoiseModel::kNone, "none"},
    {NoiseModel::kGaussian, "gaussian"},
    {NoiseModel::kPoissonGaussian, "poisson-gaussian"}};

// Name <-> value through kNoiseModelNames; throws "noise.model 'x' is not one of none, gaussian,
// poisson-gaussian".
inline NoiseModel ParseNoiseModel(const std::string& name) {
  return ParseEnum(kNoiseModelNames, name, "noise.model");
}
inline std::string NoiseModelName(NoiseModel model) {
  return EnumName(kNoiseModelNames, model);
}

struct SensorNoiseOptions {
  // Which noise to add (off by default).
  NoiseModel model = NoiseModel::kNone;
  // Gaussian: standard deviation, in full-scale units (1 = white).
  double gaussian_sigma = 0.01;
  // Poisson-Gaussian: electrons at full scale.
  double full_well_electrons = 10000.0;
  // Poisson-Gaussian: read-noise standard deviation, electrons.
  double read_noise_electrons = 5.0;
  // Base seed; each frame's noise depends on (seed, frame key) only.
  uint64_t seed = 0;
  // Throws codedvo::Error naming the field that is wrong.
  void Check() const;
};

// A counter-based generator: the value for (key, counter) is a pure function.
class CounterRng {
 public:
  explicit CounterRng(uint64_t key) : key_(key) {}
  // 64 random bits for counter.
  uint64_t Bits(uint64_t counter) const;
  // Uniform in (0, 1) (never 0 or 1).
  double Uniform(uint64_t counter) const;

 private:
  uint64_t key_;
};

// A stable 64-bit key for a frame name (FNV-1a), e.g. the frame's stem.
uint64_t FrameKey(const std::string& name);

// Adds noise in place (no-op for kNone). Value i of image uses draws keyed by (seed, frame_key,
// i) only, so results do not depend on threads. Negative results are kept (a sensor's offset is
// not modelled); clamping happens at file output.
void AddSensorNoise(const SensorNoiseOptions& options, uint64_t frame_key, Image* image);

}  // namespace codedvo::optics
