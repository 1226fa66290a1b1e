// The fast path for reading the EXR files the project itself writes (linear/ radiance, depth/,
// coded EXRs): one scanline part whose channels are R, G, B(, A) or a single channel, all half
// or all float. OpenEXR decodes them straight into the image buffer, half channels as half and
// widened by one table lookup, on the calling thread: the batch coder reads frames on its own
// threads, and OpenImageIO's generic path (a float copy, a reorder, a conversion, a thread pool
// per read) took about twice as long for a 640x480 half RGB frame.
#pragma once

#include <filesystem>

#include "core/image.h"
#include "core/image_io.h"

namespace codedvo {

// Reads path into *image (and *info) if it is such a file and returns true; returns false,
// reading nothing, for any other EXR (tiled, deep, multi-part, other channel sets, mixed
// types), which the caller reads through OpenImageIO. Channels come in OpenImageIO's order (R,
// G, B, A). Throws Error naming path for a corrupt or truncated file. Call CheckExrHeader first.
bool ReadScanlineExr(const std::filesystem::path& path, Image* image, ImageFileInfo* info);

}  // namespace codedvo
