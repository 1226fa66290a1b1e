// Content hashes for the benchmark pipeline's stage cache (apps/pipeline/stage_cache.h): a stage
// is skipped when the hash of its configuration and of its inputs' bytes is the one it finished
// with. Not cryptographic: two independent 64-bit lanes of a multiply-xorshift mix over 8-byte
// words (the finaliser of MurmurHash3, Appleby 2011), each field prefixed by its length so that
// ("ab", "c") and ("a", "bc") differ.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace codedvo::apps {

class ContentHash {
 public:
  // Adds a field: its length, then its bytes.
  void Add(std::string_view bytes);
  // Adds a file's bytes (not its name). Throws naming the file if it cannot be read.
  void AddFile(const std::filesystem::path& path);
  // Adds every regular file under dir: its path relative to dir, then its bytes, in sorted path
  // order, so the hash does not depend on the order the file system lists them in. Files and
  // folders whose name starts with '.' or contains ".tmp" (temporaries of unfinished writes)
  // are left out, and so is any top-level entry whose name starts with one of skip_prefixes.
  // Throws naming dir if it is not a folder.
  void AddTree(const std::filesystem::path& dir,
               const std::vector<std::string>& skip_prefixes = {});
  // 32 hex digits.
  std::string Hex() const;

 private:
  void AddWord(uint64_t word);
  uint64_t a_ = 0x243F6A8885A308D3ull, b_ = 0x13198A2E03707344ull;  // Digits of pi.
};

}  // namespace codedvo::apps
