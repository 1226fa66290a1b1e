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

#include <filesystem>

namespace codedvo {

// Throws Error("<path>: <problem>") if path is not an OpenEXR file whose headers are whole and
// hold what they claim: every attribute's value lies within the file, each part has a non-empty
// data window within CheckImageSize's limits (with its channel count), a tile size of at least
// 1 x 1 if tiled, and the offset tables of all parts fit in the bytes after the headers. Reads
// only the headers.
void CheckExrHeader(const std::filesystem::path& path);

}  // namespace codedvo
