// Size limits. Every size read from a file (an image header, a .npy shape, a glTF accessor) or a
// flag (an image size, a depth count, an FFT size) is checked against one of these before
// anything of that size is allocated, so a bad or hostile input fails at once with one line
// naming the file and the limit, not with std::bad_alloc minutes later. The README's "Limits"
// section lists them.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

namespace codedvo {

// Width or height of any image read or rendered, pixels.
inline constexpr int64_t kMaxImageSide = 65536;
// Pixels of one image (width x height): 2^27, e.g. 16384 x 8192 or 11585 x 11585.
inline constexpr int64_t kMaxImagePixels = int64_t{1} << 27;
// Values of one image (width x height x channels): 2^29, 2 GiB as float32.
inline constexpr int64_t kMaxImageValues = int64_t{1} << 29;
// Values of one .npy array (product of its shape): 2^29, 2 GiB as float32.
inline constexpr int64_t kMaxArrayValues = int64_t{1} << 29;
// Depth layers of a PSF bank or of rendered layers/ (depth samples): the optics and the
// renderer loop over every layer for every tile or pixel.
inline constexpr int64_t kMaxDepthLayers = 1024;
// Side of an FFT grid, a pupil grid, a PSF kernel or a coding tile, samples.
inline constexpr int64_t kMaxFftSize = 4096;
// Elements of one glTF accessor (vertices or indices): 2^26.
inline constexpr int64_t kMaxMeshElements = int64_t{1} << 26;
// Worker threads a flag may ask for.
inline constexpr int64_t kMaxThreads = 1024;

// Throws Error("<file>: <what> is WxHxC, above the limit of ...") unless 1 <= width, height <=
// kMaxImageSide, width x height <= kMaxImagePixels, 1 <= channels and width x height x channels
// <= kMaxImageValues. Call it with an image header's size before reading the pixels.
void CheckImageSize(const std::filesystem::path& file, const std::string& what, int64_t width,
                    int64_t height, int64_t channels);

// The machine's physical memory in bytes (sysconf), or 0 if it cannot be told.
uint64_t PhysicalMemoryBytes();

// "1.5 GiB", "12 MiB": bytes for messages.
std::string ByteText(uint64_t bytes);

// Throws Error("<what> needs about <need>, more than the <have> of physical memory") if
// need_bytes > have_bytes (have_bytes 0: unknown, never throws). what names the file or the
// options the estimate comes from.
void CheckMemoryNeed(const std::string& what, uint64_t need_bytes, uint64_t have_bytes);

}  // namespace codedvo
