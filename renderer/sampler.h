// Low-discrepancy sampling: 2D Sobol points (dimensions 1 and 2, i.e. van der Corput and its
// (0,2)-partner) with hash-based nested uniform (Owen) scrambling of the points and of their
// index, seeded per (global seed, frame, pixel, dimension pair): Burley, "Practical Hash-based
// Owen Scrambling", JCGT 9(4), 2020, listings 1-5. A sample depends only on those numbers and
// the sample index, never on the thread that draws it, so renders are identical for any thread
// count.
#pragma once

#include <cstdint>

#include "core/hash.h"

namespace codedvo::renderer {

inline uint32_t ReverseBits(uint32_t x) {
  x = __builtin_bswap32(x);  // Reverses the bytes; the three steps below reverse within bytes.
  x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
  x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
  return ((x >> 4) & 0x0F0F0F0Fu) | ((x & 0x0F0F0F0Fu) << 4);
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

// Sobol dimension 1 generator matrix (v_k = v_{k-1} ^ (v_{k-1} >> 1), v_0 = 2^31) conjugated by
// bit reversal, R(y) = ReverseBits(Sobol1(ReverseBits(y))), as 4 x 256 XOR tables: R is linear
// over GF(2), so R(y) is the XOR of four byte lookups. Working in the reversed domain lets
// Get2D skip the bit reversals that cancel between Owen scrambling and Sobol dimension 0.
struct ReversedSobolTables {
  uint32_t table[4][256];
  ReversedSobolTables() {
    uint32_t v[32];
    v[0] = 1u << 31;
    for (int k = 1; k < 32; ++k)
      v[k] = v[k - 1] ^ (v[k - 1] >> 1);
    for (int b = 0; b < 4; ++b)
      for (int x = 0; x < 256; ++x) {
        uint32_t r = 0;
        for (int bit = 0; bit < 8; ++bit)
          if (x & (1 << bit)) r ^= ReverseBits(v[31 - (8 * b + bit)]);
        table[b][x] = r;
      }
  }
};

// R(y) = ReverseBits(Sobol1(ReverseBits(y))) (see ReversedSobolTables).
inline uint32_t ReversedSobol1(uint32_t y) {
  static const ReversedSobolTables tables;  // Immutable constants, built once.
  return tables.table[0][y & 0xFF] ^ tables.table[1][(y >> 8) & 0xFF] ^
         tables.table[2][(y >> 16) & 0xFF] ^ tables.table[3][y >> 24];
}

inline float ToUnitFloat(uint32_t x) {
  const float f = static_cast<float>(x >> 8) * (1.0f / 16777216.0f);
  return f < 0.99999994f ? f : 0.99999994f;
}

// The samples of one pixel in one frame.
class PixelSampler {
 public:
  PixelSampler(uint64_t seed, uint64_t frame, uint64_t pixel)
      : key_(Mix64(Mix64(Mix64(seed) ^ frame) ^ (pixel * 0x9E3779B97F4A7C15ull))) {
    for (uint32_t pair = 0; pair < kCachedPairs; ++pair)
      seeds_[pair] = PairSeeds(pair);
  }

  // Sample index's point of dimension pair `pair`, in [0, 1)^2.
  // With shuffled = NestedUniformScramble(index, s0) (Owen-scrambled index, Burley listing 5),
  // u = NestedUniformScramble(Sobol0(shuffled), s1) and v = NestedUniformScramble(Sobol1(shuffled),
  // s2). Since Sobol0 = ReverseBits, x = ReverseBits(shuffled) = LK(ReverseBits(index), s0) gives
  // u = ReverseBits(LK(shuffled, s1)) and v = ReverseBits(LK(R(x), s2)) with R the reversed
  // Sobol matrix: the same values with four bit reversals instead of nine.
  // Always inlined: the per-bounce calls are independent multiply chains that overlap.
  [[gnu::always_inline]] void Get2D(uint32_t index, uint32_t pair, float* u, float* v) const {
    const Seeds s = Lookup(pair);
    const uint32_t x = Shuffle(index, s);
    *u = ToUnitFloat(ReverseBits(LaineKarrasPermutation(ReverseBits(x), s.s1)));
    *v = ToUnitFloat(ReverseBits(LaineKarrasPermutation(ReversedSobol1(x), s.s2)));
  }
  // The u (first) coordinate of Get2D alone, for pairs of which only u is used.
  [[gnu::always_inline]] float GetU(uint32_t index, uint32_t pair) const {
    const Seeds s = Lookup(pair);
    return ToUnitFloat(ReverseBits(LaineKarrasPermutation(ReverseBits(Shuffle(index, s)), s.s1)));
  }
  // The v (second) coordinate of Get2D alone, for pairs of which only v is used.
  [[gnu::always_inline]] float GetV(uint32_t index, uint32_t pair) const {
    const Seeds s = Lookup(pair);
    return ToUnitFloat(
        ReverseBits(LaineKarrasPermutation(ReversedSobol1(Shuffle(index, s)), s.s2)));
  }

 private:
  struct Seeds {
    uint32_t s0, s1, s2;
  };
  // Pairs whose scrambling seeds are hashed once per pixel (the pixel jitter and 9 bounces of
  // 5 pairs).
  static constexpr uint32_t kCachedPairs = 46;

  Seeds Lookup(uint32_t pair) const { return pair < kCachedPairs ? seeds_[pair] : PairSeeds(pair); }
  // x = ReverseBits(shuffled index) = LK(ReverseBits(index), s0).
  static uint32_t Shuffle(uint32_t index, const Seeds& s) {
    return LaineKarrasPermutation(ReverseBits(index), s.s0);
  }
  Seeds PairSeeds(uint32_t pair) const {
    const uint64_t h = Mix64(key_ ^ (static_cast<uint64_t>(pair) * 0xD1B54A32D192ED03ull));
    return {static_cast<uint32_t>(h), static_cast<uint32_t>(h >> 32),
            static_cast<uint32_t>(Mix64(h) >> 32)};
  }

  uint64_t key_;
  Seeds seeds_[kCachedPairs];
};

}  // namespace codedvo::renderer
