#include "core/limits.h"

#include <unistd.h>

#include <cstdio>

#include "core/error.h"

namespace codedvo {

void CheckImageSize(const std::filesystem::path& file, const std::string& what, int64_t width,
                    int64_t height, int64_t channels) {
  const std::string size =
      what + " is " + std::to_string(width) + "x" + std::to_string(height) + " pixels";
  if (width < 1 || height < 1) ThrowFileError(file, size + ", empty");
  if (width > kMaxImageSide || height > kMaxImageSide)
    ThrowFileError(
        file, size + ", above the limit of " + std::to_string(kMaxImageSide) + " pixels per side");
  if (width * height > kMaxImagePixels)
    ThrowFileError(file, size + ", above the limit of " + std::to_string(kMaxImagePixels) +
                             " pixels per image");
  if (channels < 1) ThrowFileError(file, size + " with no channels");
  if (width * height * channels > kMaxImageValues)
    ThrowFileError(file, size + " x " + std::to_string(channels) +
                             " channels, above the limit of " + std::to_string(kMaxImageValues) +
                             " values per image");
}

uint64_t PhysicalMemoryBytes() {
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long page_size = sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page_size <= 0) return 0;
  return static_cast<uint64_t>(pages) * static_cast<uint64_t>(page_size);
}

std::string ByteText(uint64_t bytes) {
  const char* units[] = {"bytes", "KiB", "MiB", "GiB", "TiB", "PiB"};
  double value = static_cast<double>(bytes);
  int unit = 0;
  while (value >= 1024.0 && unit < 5) {
    value /= 1024.0;
    ++unit;
  }
  char text[32];
  std::snprintf(text, sizeof(text), unit == 0 ? "%.0f %s" : "%.1f %s", value, units[unit]);
  return text;
}

void CheckMemoryNeed(const std::string& what, uint64_t need_bytes, uint64_t have_bytes) {
  if (have_bytes == 0 || need_bytes <= have_bytes) return;
  throw Error(what + " needs about " + ByteText(need_bytes) + " of memory, more than the " +
              ByteText(have_bytes) + " this machine has");
}

}  // namespace codedvo
