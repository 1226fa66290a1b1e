// A check of an OpenEXR file's headers before OpenEXR or OpenImageIO opens it. OpenEXR allocates
// what a header claims before it reads it: a string attribute's size (a 2 GiB memset for a claim
// of 2^31 bytes) and, per part, a chunk offset table of 8 bytes per chunk of the data window.
// A file that claims more than it holds is refused here with one line naming the file, before
// any of that is allocated, and a data window above the image limits (core/limits.h) likewise.
//
// Layout (OpenEXR "File Layout" document): the magic number 20000630, a version word (bit 9
// tiled, bit 10 long names, bit 11 deep, bit 12 multi-part), then per part a list of attributes
// `name \0 type \0 int32 size, size bytes of value` that ends with an empty name; a multi-part
// file ends its list of headers with one more empty name. The offset tables follow the headers.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace codedvo {

// One entry of a part's channel list.
struct ExrChannel {
  std::string name;
  int pixel_type = 0;  // 0 uint, 1 half, 2 float.
  int x_sampling = 1, y_sampling = 1;
};

// What the headers say of the file's first part: enough for a reader of its pixels.
struct ExrLayout {
  uint32_t version = 0;  // The version word: bit 9 tiled, 10 long names, 11 deep, 12 multi-part.
  int compression = 0;   // OpenEXR's code: 0 none, 2 ZIPS, 3 ZIP, ...
  int64_t x_min = 0, y_min = 0, x_max = -1, y_max = -1;  // Data window, inclusive.
  std::vector<ExrChannel> channels;                      // As listed: alphabetical.
  bool tiled = false;
  uint64_t table_offset = 0;  // Where the first part's chunk offset table starts.
  uint64_t file_size = 0;     // Bytes, when the headers were read.
};

// Throws Error("<path>: <problem>") if path is not an OpenEXR file whose headers are whole and
// hold what they claim: every attribute's value lies within the file, each part has a non-empty
// data window within CheckImageSize's limits (with its channel count), a tile size of at least
// 1 x 1 if tiled, and the offset tables of all parts fit in the bytes after the headers. Reads
// only the headers, and returns what they say of the first part.
ExrLayout CheckExrHeader(const std::filesystem::path& path);

}  // namespace codedvo
