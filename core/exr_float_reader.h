// A fast reader for the EXRs this project writes most: one scanline part of 32-bit float
// channels, uncompressed, ZIPS or ZIP (depth maps, linear colour). OpenEXR 3.1 spends as long
// again as zlib's inflate on its own bookkeeping for such a file (7.9 ms for a 640x480 depth
// map, of which inflate is 4.3); here the whole file is read at once and each chunk inflated by
// libdeflate, 3x faster in all. Anything else (half or uint channels, tiles, deep or
// multi-part files, other compressions) is left to OpenEXR.
//
// Chunk layout (OpenEXR "File Layout" and its ImfZip.cpp): the offset table, then per chunk
// int32 y and int32 size and the data. Uncompressed data is, per scan line, each channel's row
// of little-endian values in the channel list's order; a chunk holds 1 line (none, ZIPS) or 16
// (ZIP). A ZIP chunk is a zlib stream of that data after two steps, undone here in reverse:
// the bytes split into even and odd halves, then each byte stored as its difference from the
// one before plus 128. A chunk whose data is as large as the raw bytes is stored raw.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/exr_header.h"
#include "core/image.h"
#include "core/image_io.h"

namespace codedvo {

// Where each channel (named in the channel list's order) goes in the interleaved image, in
// OpenImageIO's order: {0} for one channel, B G R and A B G R to R G B (A); empty for any
// other set.
std::vector<int> ExrChannelSlots(const std::vector<std::string>& names);

// Reads path into *image (and *info, if given) when layout, what CheckExrHeader(path) returned,
// is a file this reader takes (above); returns false, touching nothing, when it is not. Throws
// Error("<path>: corrupt or truncated image: <why>") for a chunk that is out of place, cut
// short or does not inflate to its size.
bool ReadFloatScanlineExr(const std::filesystem::path& path, const ExrLayout& layout, Image* image,
                          ImageFileInfo* info);

}  // namespace codedvo
