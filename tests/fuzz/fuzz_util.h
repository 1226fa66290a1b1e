// Helpers shared by the libFuzzer targets: the input as a file (most parsers take paths), and the
// rule that a parser may reject input only with codedvo::Error. Any other exception escapes
// LLVMFuzzerTestOneInput, which libFuzzer reports as a crash.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.h"

namespace codedvo::fuzz {

// A folder of this process under the temporary directory, created on first use.
inline const std::filesystem::path& FuzzDir() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path d =
        std::filesystem::temp_directory_path() / ("codedvo-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

// Writes the input to FuzzDir()/name (replacing it) and returns the path.
inline std::filesystem::path WriteInput(const uint8_t* data, size_t size, const std::string& name) {
  const std::filesystem::path path = FuzzDir() / name;
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

// Runs body; a codedvo::Error is a clean rejection and is swallowed. Its message must be one line
// (the CLI prints it as one), so a message with a newline aborts.
template <typename Body>
void AcceptOrReject(Body body) {
  try {
    body();
  } catch (const Error& e) {
    if (std::string(e.what()).find('\n') != std::string::npos) __builtin_trap();
  }
}

}  // namespace codedvo::fuzz
