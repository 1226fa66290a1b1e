// Hand-built PNG files for the decoder tests: chunks with their CRCs (core Crc32), zlib streams
// of stored deflate blocks (RFC 1950/1951), and the damaged streams that made libpng print its
// own "libpng error:" line before our error, with every CRC valid.
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "core/image_io.h"

namespace codedvo::testing {

inline std::string BigEndianBytes(uint32_t v) {
  return {static_cast<char>(v >> 24), static_cast<char>(v >> 16), static_cast<char>(v >> 8),
          static_cast<char>(v)};
}

// One PNG chunk: length, type, data and the CRC of type and data.
inline std::string PngChunk(const std::string& type, const std::string& data) {
  const std::string body = type + data;
  const uint32_t crc = Crc32(reinterpret_cast<const unsigned char*>(body.data()), body.size());
  return BigEndianBytes(static_cast<uint32_t>(data.size())) + body + BigEndianBytes(crc);
}

// The 13 data bytes of an IHDR chunk (compression and filter method 0).
inline std::string IhdrData(uint32_t width, uint32_t height, int bits, int color_type,
                            bool interlaced = false) {
  return BigEndianBytes(width) + BigEndianBytes(height) + static_cast<char>(bits) +
         static_cast<char>(color_type) + '\0' + '\0' + static_cast<char>(interlaced ? 1 : 0);
}

// A valid zlib stream holding raw in stored (uncompressed) deflate blocks.
inline std::string StoredZlib(const std::string& raw) {
  std::string out = "\x78\x01";  // Deflate, 32 KiB window; 0x7801 is a multiple of 31.
  size_t at = 0;
  do {
    const size_t n = std::min<size_t>(raw.size() - at, 65535);
    const bool last = at + n == raw.size();
    out += static_cast<char>(last ? 1 : 0);  // BFINAL, BTYPE 00 (stored).
    out += {static_cast<char>(n & 0xff), static_cast<char>(n >> 8), static_cast<char>(~n & 0xff),
            static_cast<char>((~n >> 8) & 0xff)};
    out += raw.substr(at, n);
    at += n;
  } while (at < raw.size());
  uint32_t a = 1, b = 0;  // Adler-32 of raw.
  for (unsigned char c : raw) {
    a = (a + c) % 65521;
    b = (b + a) % 65521;
  }
  return out + BigEndianBytes((b << 16) | a);
}

// A zlib stream that inflate rejects with "invalid distance code": a final fixed-Huffman block
// (03) whose first symbol is a length (code 257) followed by distance code 30 (3E), which
// deflate reserves (RFC 1951, 3.2.6).
inline std::string CorruptZlib() {
  return std::string("\x78\x01\x03\x3e", 4) + std::string(8, '\0');
}

// A PNG file: signature, IHDR (ihdr_data), the chunks in before_idat, one IDAT holding zlib
// and IEND.
inline std::string PngFile(const std::string& ihdr_data, const std::string& zlib,
                           const std::string& before_idat = "") {
  return std::string("\x89PNG\r\n\x1a\n", 8) + PngChunk("IHDR", ihdr_data) + before_idat +
         PngChunk("IDAT", zlib) + PngChunk("IEND", "");
}

// Unfiltered scanlines (filter byte 0 before each row of row_bytes bytes of data).
inline std::string Scanlines(const std::string& data, size_t row_bytes) {
  std::string raw;
  for (size_t at = 0; at < data.size(); at += row_bytes)
    raw += '\0' + data.substr(at, row_bytes);
  return raw;
}

// A width x height 8-bit RGB PNG whose CRCs are all valid but whose zlib stream is corrupt.
inline std::string CorruptZlibPng(uint32_t width, uint32_t height) {
  return PngFile(IhdrData(width, height, 8, 2), CorruptZlib());
}

// A width x height 8-bit RGB PNG whose valid zlib stream holds only its first row
// (libpng: "Not enough image data").
inline std::string ShortZlibPng(uint32_t width, uint32_t height) {
  return PngFile(IhdrData(width, height, 8, 2),
                 StoredZlib(Scanlines(std::string(width * 3, '\x40'), width * 3)));
}

}  // namespace codedvo::testing
