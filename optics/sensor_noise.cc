#include "optics/sensor_noise.h"

#include <cmath>

#include "core/error.h"

namespace codedvo::optics {
namespace {

uint64_t Mix(uint64_t z) {  // SplitMix64 finaliser (Steele et al. 2014).
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

constexpr double kPi = 3.14159265358979323846;

// Draws for one value: a stream of uniforms from a per-value key.
class Stream {
 public:
  explicit Stream(uint64_t key) : rng_(key) {}
  double Uniform() { return rng_.Uniform(next_++); }
  double Normal() {  // Box-Muller, one of the pair.
    const double u1 = Uniform(), u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  }
  // Poisson(lambda): multiplication method below 10, else PTRS (Hormann 1993, as NumPy).
  double Poisson(double lambda) {
    if (lambda <= 0) return 0;
    if (lambda < 10) {
      const double limit = std::exp(-lambda);
      double product = Uniform();
      double k = 0;
      while (product > limit) {
        product *= Uniform();
        k += 1;
      }
      return k;
    }
    const double slam = std::sqrt(lambda), loglam = std::log(lambda);
    const double b = 0.931 + 2.53 * slam, a = -0.059 + 0.02483 * b;
    const double invalpha = 1.1239 + 1.1328 / (b - 3.4), vr = 0.9277 - 3.6224 / (b - 2);
    for (;;) {
      const double u = Uniform() - 0.5, v = Uniform();
      const double us = 0.5 - std::fabs(u);
      const double k = std::floor((2 * a / us + b) * u + lambda + 0.43);
      if (us >= 0.07 && v <= vr) return k;
      if (k < 0 || (us < 0.013 && v > us)) continue;
      if (std::log(v) + std::log(invalpha) - std::log(a / (us * us) + b) <=
          -lambda + k * loglam - std::lgamma(k + 1))
        return k;
    }
  }

 private:
  CounterRng rng_;
  uint64_t next_ = 0;
};

}  // namespace

void SensorNoiseOptions::Check() const {
  Ensure(std::isfinite(gaussian_sigma) && gaussian_sigma >= 0,
         "noise sigma must be finite and >= 0");
  Ensure(std::isfinite(full_well_electrons) && full_well_electrons > 0,
         "full-well electrons must be positive");
  Ensure(std::isfinite(read_noise_electrons) && read_noise_electrons >= 0,
         "read noise must be finite and >= 0");
}

uint64_t CounterRng::Bits(uint64_t counter) const {
  return Mix(key_ ^ Mix(counter));
}

double CounterRng::Uniform(uint64_t counter) const {
  return (static_cast<double>(Bits(counter) >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

uint64_t FrameKey(const std::string& name) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : name) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

void AddSensorNoise(const SensorNoiseOptions& options, uint64_t frame_key, Image* image) {
  options.Check();
  if (options.model == NoiseModel::kNone) return;
  const uint64_t frame = Mix(Mix(options.seed) ^ frame_key);
  for (size_t i = 0; i < image->pixels.size(); ++i) {
    Stream stream(Mix(frame ^ Mix(i)));
    float& v = image->pixels[i];
    if (options.model == NoiseModel::kGaussian) {
      v = static_cast<float>(v + options.gaussian_sigma * stream.Normal());
      continue;
    }
    const double well = options.full_well_electrons;
    const double electrons = stream.Poisson(std::max(0.0, static_cast<double>(v)) * well) +
                             options.read_noise_electrons * stream.Normal();
    v = static_cast<float>(electrons / well);
  }
}

}  // namespace codedvo::optics
