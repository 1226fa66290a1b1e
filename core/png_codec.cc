// PNG decoding on libpng (see png_codec.h for why not through OpenImageIO). libpng reports
// errors by calling our OnPngError, which must not return: it longjmps back to the setjmp of
// ReadPngHead or ReadPngRows. A longjmp skips destructors, so those two functions hold no object
// with one, the callbacks write only into the fixed char arrays of a PngSource that lives in
// DecodePng's frame, and PngReadHandle frees libpng's structs on every path.
#include "core/png_codec.h"

#include <png.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "core/error.h"
#include "core/image_io.h"
#include "core/limits.h"

namespace codedvo {
namespace {

constexpr unsigned char kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};

uint32_t BigEndian32(const unsigned char* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | p[3];
}

[[noreturn]] void ThrowCorrupt(const std::string& name, const std::string& why) {
  throw Error(name + ": corrupt or truncated image: " + why);
}

// Channels of IHDR colour type color_type at bit depth bits, or 0 if the PNG specification
// (11.2.2, table 11.1) allows no such combination.
int HeaderChannels(int color_type, int bits) {
  const bool eight_or_sixteen = bits == 8 || bits == 16;
  const bool up_to_eight = bits == 1 || bits == 2 || bits == 4 || bits == 8;
  switch (color_type) {
    case 0:
      return up_to_eight || bits == 16 ? 1 : 0;
    case 2:
      return eight_or_sixteen ? 3 : 0;
    case 3:
      return up_to_eight ? 3 : 0;
    case 4:
      return eight_or_sixteen ? 2 : 0;
    case 6:
      return eight_or_sixteen ? 4 : 0;
    default:
      return 0;
  }
}

// What libpng's callbacks need and leave: the input, the chunk being read (for truncation
// messages) and the error message. Plain arrays, so that the callbacks, which run inside libpng
// with a longjmp ahead, neither allocate nor throw.
struct PngSource {
  const unsigned char* bytes = nullptr;
  size_t size = 0;
  size_t offset = 0;          // Next byte libpng reads.
  size_t chunk_start = 0;     // Offset of the chunk being read,
  uint32_t chunk_length = 0;  // its data length
  char chunk_type[5] = {};    // and type (printable characters only).
  char message[256] = {};     // The error's reason, as libpng or ReadPngBytes gave it.
};

void OnPngError(png_structp png, png_const_charp message) {
  auto* source = static_cast<PngSource*>(png_get_error_ptr(png));
  std::snprintf(source->message, sizeof(source->message), "%s",
                message && *message ? message : "libpng gave no reason");
  png_longjmp(png, 1);
}

// Warnings (a benign problem, e.g. an unknown sRGB profile) do not fail a read, and libpng's
// default handler would print them.
void OnPngWarning(png_structp, png_const_charp) {}

// Records the chunk header libpng has just read (PNG_IO_CHUNK_HDR: length and type, 8 bytes).
void NoteChunkHeader(PngSource* source) {
  const unsigned char* header = source->bytes + source->offset;
  source->chunk_start = source->offset;
  source->chunk_length = BigEndian32(header);
  for (int i = 0; i < 4; ++i) {
    const unsigned char c = header[4 + i];
    source->chunk_type[i] = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') ? c : '?';
  }
}

// libpng's read callback: the next length bytes of the input, or png_error with the same
// truncation messages that name the chunk cut short (or the missing IEND) as before.
void ReadPngBytes(png_structp png, png_bytep out, size_t length) {
  auto* source = static_cast<PngSource*>(png_get_io_ptr(png));
  const bool chunk_header = (png_get_io_state(png) & PNG_IO_CHUNK_HDR) != 0;
  if (length > source->size - source->offset) {
    char text[200];
    if (chunk_header) {
      std::snprintf(text, sizeof(text),
                    "PNG ends after %zu bytes without an IEND chunk (truncated file)",
                    source->size);
    } else {
      std::snprintf(text, sizeof(text),
                    "PNG chunk %s at byte %zu needs %llu bytes, the file has %zu left "
                    "(truncated file)",
                    source->chunk_type, source->chunk_start,
                    static_cast<unsigned long long>(source->chunk_length) + 12,
                    source->size - source->chunk_start);
    }
    png_error(png, text);
  }
  if (chunk_header && length == 8) NoteChunkHeader(source);
  std::memcpy(out, source->bytes + source->offset, length);
  source->offset += length;
}

// Owns a libpng read struct and its info struct, created with our handlers and source: freed by
// png_destroy_read_struct on every path out of DecodePng, exceptions included.
class PngReadHandle {
 public:
  explicit PngReadHandle(PngSource* source)
      : png_(png_create_read_struct(PNG_LIBPNG_VER_STRING, source, OnPngError, OnPngWarning)) {
    if (png_) info_ = png_create_info_struct(png_);
  }
  ~PngReadHandle() {
    if (png_) png_destroy_read_struct(&png_, info_ ? &info_ : nullptr, nullptr);
  }
  PngReadHandle(const PngReadHandle&) = delete;
  PngReadHandle& operator=(const PngReadHandle&) = delete;

  bool Ok() const { return png_ && info_; }
  png_structp png() const { return png_; }
  png_infop info() const { return info_; }

 private:
  png_structp png_ = nullptr;
  png_infop info_ = nullptr;
};

// Reads the chunks before the first IDAT and asks libpng for 8/16-bit Y, YA, RGB or RGBA rows,
// as OpenImageIO did: palettes and tRNS expanded, low grey depths widened, no gamma (libpng
// applies none unless asked). False if libpng failed (source->message says why). Calls setjmp:
// no object with a destructor may live here.
bool ReadPngHead(png_structp png, png_infop info, PngSource* source) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_read_fn(png, source, ReadPngBytes);
  // A failed CRC in an ancillary chunk is an error too (libpng's default drops the chunk with a
  // warning): a damaged file must not pass ImageFileProblem's resume check.
  png_set_crc_action(png, PNG_CRC_DEFAULT, PNG_CRC_ERROR_QUIT);
  png_read_info(png, info);
  const int color_type = png_get_color_type(png, info);
  if (color_type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (color_type == PNG_COLOR_TYPE_GRAY && png_get_bit_depth(png, info) < 8)
    png_set_expand_gray_1_2_4_to_8(png);
  if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  return true;
}

// Decodes every row into rows and reads the chunks after the image up to IEND (so that a file
// cut after its pixels fails too). False if libpng failed. Calls setjmp: no object with a
// destructor may live here.
bool ReadPngRows(png_structp png, png_infop info, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_image(png, rows);
  png_read_end(png, info);
  return true;
}

// code / 255 or code / 65535 for every sample of codes (16-bit samples big-endian, as PNG
// stores them), into image.
void StoreValues(const std::vector<unsigned char>& codes, int bits, Image* image) {
  std::vector<float>& pixels = image->pixels;
  if (bits == 8) {
    // The same division as for every other 8-bit code, looked up: 256 entries beat one
    // division per sample.
    float value[256];
    for (int code = 0; code < 256; ++code)
      value[code] = static_cast<float>(code) / 255.0f;
    for (size_t i = 0; i < pixels.size(); ++i)
      pixels[i] = value[codes[i]];
    return;
  }
  for (size_t i = 0; i < pixels.size(); ++i) {
    const unsigned code = (unsigned{codes[2 * i]} << 8) | codes[2 * i + 1];
    pixels[i] = static_cast<float>(code) / 65535.0f;
  }
}

}  // namespace

PngInfo PngHeaderInfo(const unsigned char* bytes, size_t size, const std::string& name) {
  if (size < 8 || std::memcmp(bytes, kPngSignature, 8) != 0)
    ThrowCorrupt(name, "not a PNG file (bad signature)");
  if (size < 16)
    ThrowCorrupt(name, "PNG ends after " + std::to_string(size) +
                           " bytes, before its IHDR chunk (truncated file)");
  if (BigEndian32(bytes + 8) != 13 || std::memcmp(bytes + 12, "IHDR", 4) != 0)
    ThrowCorrupt(name, "PNG does not start with a 13-byte IHDR chunk");
  if (size < kPngHeaderBytes)
    ThrowCorrupt(name, "PNG chunk IHDR at byte 8 needs 25 bytes, the file has " +
                           std::to_string(size - 8) + " left (truncated file)");
  if (Crc32(bytes + 12, 17) != BigEndian32(bytes + 29))
    ThrowCorrupt(name, "PNG chunk IHDR at byte 8 fails its CRC check");
  const uint32_t width = BigEndian32(bytes + 16);
  const uint32_t height = BigEndian32(bytes + 20);
  if (width == 0 || height == 0 || width > PNG_UINT_31_MAX || height > PNG_UINT_31_MAX)
    ThrowCorrupt(name, "PNG header gives an invalid size of " + std::to_string(width) + "x" +
                           std::to_string(height) + " pixels");
  const int bits = bytes[24];
  const int color_type = bytes[25];
  PngInfo info;
  info.width = static_cast<int>(width);
  info.height = static_cast<int>(height);
  info.channels = HeaderChannels(color_type, bits);
  info.bits_per_channel = bits == 16 ? 16 : 8;
  if (info.channels == 0)
    ThrowCorrupt(name, "PNG header gives bit depth " + std::to_string(bits) + " for colour type " +
                           std::to_string(color_type) + ", which PNG does not allow");
  return info;
}

Image DecodePng(const unsigned char* bytes, size_t size, const std::string& name, PngInfo* info,
                const std::string& what) {
  const PngInfo header = PngHeaderInfo(bytes, size, name);
  // Before libpng allocates a row: the decoded channels (tRNS) are known only after its header.
  CheckImageSize(name, what, header.width, header.height, header.channels);
  PngSource source;
  source.bytes = bytes;
  source.size = size;
  PngReadHandle handle(&source);
  if (!handle.Ok()) throw Error(name + ": cannot decode image: libpng could not start");
  if (!ReadPngHead(handle.png(), handle.info(), &source)) ThrowCorrupt(name, source.message);
  PngInfo decoded;
  decoded.width = static_cast<int>(png_get_image_width(handle.png(), handle.info()));
  decoded.height = static_cast<int>(png_get_image_height(handle.png(), handle.info()));
  decoded.channels = png_get_channels(handle.png(), handle.info());
  decoded.bits_per_channel = png_get_bit_depth(handle.png(), handle.info());
  CheckImageSize(name, what, decoded.width, decoded.height, decoded.channels);
  const size_t row_bytes = png_get_rowbytes(handle.png(), handle.info());
  Ensure(decoded.channels >= 1 && decoded.channels <= 4 &&
             (decoded.bits_per_channel == 8 || decoded.bits_per_channel == 16) &&
             row_bytes == static_cast<size_t>(decoded.width) * decoded.channels *
                              (decoded.bits_per_channel / 8),
         name + ": libpng gave an unexpected row layout");
  std::vector<unsigned char> codes(row_bytes * decoded.height);
  std::vector<png_bytep> rows(decoded.height);
  for (int y = 0; y < decoded.height; ++y)
    rows[y] = codes.data() + y * row_bytes;
  if (!ReadPngRows(handle.png(), handle.info(), rows.data())) ThrowCorrupt(name, source.message);
  Image image(decoded.width, decoded.height, decoded.channels);
  StoreValues(codes, decoded.bits_per_channel, &image);
  if (info) *info = decoded;
  return image;
}

}  // namespace codedvo
