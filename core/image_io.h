// Image files: PNG (8/16-bit), EXR (half/float, any channel names) and .npy (float32 H x W or
// H x W x C). Reading returns values as stored, scaled to [0, 1] for integer formats; it never
// applies a transfer function, so callers decide whether a file is sRGB or linear.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/image.h"

namespace codedvo {

// What a file held, beside its pixels.
struct ImageFileInfo {
  int bits_per_channel = 32;               // 8 or 16 for integer files, 16/32 for float.
  bool floating_point = true;              // EXR and .npy: true. PNG: false.
  std::vector<std::string> channel_names;  // As stored (EXR), or R, G, B, A / Y.
};

// Reads an image by extension (.png, .exr, .npy). 8/16-bit files give code / 255 (/ 65535) as
// a float division, the same float for the same code in every file. PNGs are decoded by libpng
// directly (core/png_codec.h); EXRs of float scanlines by core/exr_float_reader.h, others of
// half or float scanlines by OpenEXR (core/exr_scanline.h), the rest by OpenImageIO, after
// CheckExrHeader in every case. Throws naming the file if it is missing,
// corrupt or of another format; never prints (libpng's messages go into the Error).
Image ReadImage(const std::filesystem::path& path, ImageFileInfo* info = nullptr);

// Width and height of an image file (.png: its first 33 bytes, signature and IHDR; .exr: its
// header; .npy: the whole array). Throws as ReadImage.
void ReadImageSize(const std::filesystem::path& path, int* width, int* height);

// Width, height and channel count of an image file, read as ReadImageSize reads the size (a
// PNG's colour type gives its channels; a tRNS chunk's alpha is not counted).
void ReadImageShape(const std::filesystem::path& path, int* width, int* height, int* channels);

// Returns the channels of image named in names, in that order. Throws naming path and the first
// missing channel.
Image SelectChannels(const Image& image, const ImageFileInfo& info,
                     const std::vector<std::string>& names, const std::filesystem::path& path);

struct ImageWriteOptions {
  int png_bits = 8;       // 8 or 16: PNG sample depth. Values are clamped to [0, 1] and rounded.
  bool png_srgb = false;  // PNG: values are linear and get the sRGB curve before rounding.
  bool exr_half = false;  // EXR: 16-bit half channels if every value fits (|v| <= 65504), else
                          // float: half keeps 11 significant bits, a third of float's size.
  int png_compression_level = 6;           // zlib level of PNGs, 0 (none, fastest) to 9 (smallest).
  std::vector<std::string> channel_names;  // EXR channel names; empty means R, G, B(, A) / Y.
  std::map<std::string, std::string> string_attributes;  // Extra EXR header attributes.
  std::map<std::string, float> float_attributes;         // Extra EXR header attributes.
};

// Writes an image by extension (.png, .exr as float32, .npy as float32), atomically. Throws
// naming the file on failure.
void WriteImage(const std::filesystem::path& path, const Image& image,
                const ImageWriteOptions& options = {});

// Why an image file written earlier cannot be trusted (resume), or "" if it can: it must
// decode completely (.png, .exr, .npy) and be width x height (channels are not checked). A file
// truncated or damaged after its atomic write fails here; a missing one gives "file not found".
std::string ImageFileProblem(const std::filesystem::path& path, int width, int height);

// Lower-case extension with the dot, e.g. ".png".
std::string LowerExtension(const std::filesystem::path& path);

// CRC-32 of bytes (ISO 3309 / ITU-T V.42, the checksum of PNG chunks and zlib).
uint32_t Crc32(const unsigned char* bytes, size_t size);

}  // namespace codedvo
