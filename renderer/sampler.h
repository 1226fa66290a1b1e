// Low-discrepancy sampling: 2D Sobol points (dimensions 1 and 2, i.e. van der Corput and its
// (0,2)-partner) with hash-based nested uniform (Owen) scrambling of the points and of their
// index, seeded per (global seed, frame, pixel, dimension pair): Burley, "Practical Hash-based
// Owen Scrambling", JCGT 9(4), 2020, listings 1-5. A sample depends only on those numbers and
// the sample index, never on the thread that draws it, so renders are identical for any thread
// count.
#pragma once

#include <cstdint>

namespace codedvo::renderer {

inline uint32_t ReverseBits(uint32_t x) {
  x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
  x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
  x = ((x >> 4) & 0x0F0F0F0Fu) | ((x & 0x0F0F0F0Fu) << 4);
  x = ((x >> 8) & 0x00FF00FFu) | ((x & 0x00FF00FFu) << 8);
  return (x >> 16) | (x << 16);
}

// Laine-Karras style permutation (Burley 2020, listing 3).
inline uint32_t LaineKarrasPermutation(uint32_t x, uint32_t seed) {
  x += seed;
  x ^= x * 0x6c50b47cu;
  x ^= x * 0xb82f1e52u;
  x ^= x * 0xc7afe638u;
  x ^= x * 0x8d22f6e6u;
  return x;
}

inline uint32_t NestedUniformScramble(uint32_t x, uint32_t seed) {
  return ReverseBits(LaineKarrasPermutation(ReverseBits(x), seed));
}

// Sobol dimension 1 generator matrix applied to one byte of the index (v_k = v_{k-1} ^
// (v_{k-1} >> 1), v_0 = 2^31), as 4 x 256 XOR tables: the sample is the XOR of four lookups.
struct SobolTables {
  uint32_t table[4][256];
  SobolTables() {
    uint32_t v[32];
    v[0] = 1u << 31;
    for (int k = 1; k < 32; ++k)
      v[k] = v[k - 1] ^ (v[k - 1] >> 1);
    for (int b = 0; b < 4; ++b)
      for (int x = 0; x < 256; ++x) {
        uint32_t r = 0;
        for (int bit = 0; bit < 8; ++bit)
          if (x & (1 << bit)) r ^= v[8 * b + bit];
        table[b][x] = r;
      }
  }
};

// Sobol dimension 0 (bit reversal) and dimension 1.
inline uint32_t Sobol(uint32_t index, int dim) {
  if (dim == 0) return ReverseBits(index);
  static const SobolTables tables;  // Immutable constants, built once.
  return tables.table[0][index & 0xFF] ^ tables.table[1][(index >> 8) & 0xFF] ^
         tables.table[2][(index >> 16) & 0xFF] ^ tables.table[3][index >> 24];
}

inline uint64_t Mix64(uint64_t x) {
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdull;
  x ^= x >> 33;
  x *= 0xc4ceb9fe1a85ec53ull;
  x ^= x >> 33;
  return x;
}

inline float ToUnitFloat(uint32_t x) {
  const float f = static_cast<float>(x >> 8) * (1.0f / 16777216.0f);
  return f < 0.99999994f ? f : 0.99999994f;
}

// The samples of one pixel in one frame.
class PixelSampler {
 public:
  PixelSampler(uint64_t seed, uint64_t frame, uint64_t pixel)
      : key_(Mix64(Mix64(Mix64(seed) ^ frame) ^ (pixel * 0x9E3779B97F4A7C15ull))) {}

  // Sample index's point of dimension pair `pair`, in [0, 1)^2.
  void Get2D(uint32_t index, uint32_t pair, float* u, float* v) const {
    const uint64_t h = Mix64(key_ ^ (static_cast<uint64_t>(pair) * 0xD1B54A32D192ED03ull));
    const uint32_t shuffled = NestedUniformScramble(index, static_cast<uint32_t>(h));
    *u = ToUnitFloat(NestedUniformScramble(Sobol(shuffled, 0), static_cast<uint32_t>(h >> 32)));
    *v = ToUnitFloat(
        NestedUniformScramble(Sobol(shuffled, 1), static_cast<uint32_t>(Mix64(h) >> 32)));
  }

 private:
  uint64_t key_;
};

}  // namespace codedvo::renderer
