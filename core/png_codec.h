// PNG decoding on libpng directly, from bytes in memory. Why not OpenImageIO: through it,
// libpng's default error handler printed its own "libpng error: ..." line on stderr for a PNG
// whose chunk CRCs are valid but whose zlib stream is corrupt or short, before our one-line
// error; catching such files first meant reading and checking every PNG twice. Here libpng's
// errors and warnings go to our handlers only, so every failure is one codedvo::Error and nothing
// reaches stderr; a file is read once, and a size query needs only its first kPngHeaderBytes.
// Values are code / 255 (/ 65535) as float divisions, as ReadImage documents; no gamma, colour
// conversion or alpha premultiplication is ever applied.
#pragma once

#include <cstddef>
#include <string>

#include "core/image.h"

namespace codedvo {

// Bytes of a PNG's signature and IHDR chunk (8 + 4 length + 4 type + 13 data + 4 CRC), all that
// PngHeaderInfo reads: IHDR is always the first chunk (PNG specification, 11.2.2).
inline constexpr size_t kPngHeaderBytes = 33;

// The shape of a PNG's decoded pixels.
struct PngInfo {
  int width = 0;
  int height = 0;
  int channels = 0;          // 1 (Y), 2 (Y, A), 3 (R, G, B) or 4 (R, G, B, A).
  int bits_per_channel = 8;  // 8 or 16: 1, 2 and 4-bit grey and every palette decode to 8.
};

// The size, channels and bits that the signature and IHDR chunk at the start of bytes[0, size)
// give (bytes past kPngHeaderBytes are not looked at). channels are the colour type's: a tRNS
// chunk, which comes later, adds an alpha channel when decoding (DecodePng's PngInfo has it).
// Throws Error("<name>: corrupt or truncated image: <why>") for a bad signature, a header cut
// short, a first chunk other than IHDR, an IHDR that fails its CRC check, a zero size or an
// invalid bit depth for the colour type.
PngInfo PngHeaderInfo(const unsigned char* bytes, size_t size, const std::string& name);

// Decodes the PNG in bytes[0, size), up to and including its IEND chunk, to an image of
// info->channels channels (see PngInfo): palettes become RGB, or RGBA with a tRNS chunk; a tRNS
// chunk adds alpha to grey and RGB; interlaced images are deinterlaced. Each value is code / 255
// or code / 65535, the same float for the same code. name starts every message (a file path or
// a glTF image's label), and what names the pixels in size-limit messages ("the image", "the
// texture"). Checks the size against CheckImageSize (core/limits.h) before allocating. Throws
// Error("<name>: corrupt or truncated image: <why>") for any damage libpng or the header check
// finds: a truncated file, a failed CRC (critical or ancillary chunk), a corrupt or short zlib
// stream, a missing IEND. Never writes to stderr. info may be null.
Image DecodePng(const unsigned char* bytes, size_t size, const std::string& name,
                PngInfo* info = nullptr, const std::string& what = "the image");

}  // namespace codedvo
