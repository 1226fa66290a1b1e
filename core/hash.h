// Integer mixing for hashes and counter-based random numbers: the 64-bit finaliser of
// MurmurHash3 (Appleby 2011), a bijection whose every output bit depends on every input bit.
#pragma once

#include <cstdint>

namespace codedvo {

inline uint64_t Mix64(uint64_t x) {
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdull;
  x ^= x >> 33;
  x *= 0xc4ceb9fe1a85ec53ull;
  x ^= x >> 33;
  return x;
}

}  // namespace codedvo
