// Float scanline EXRs read without OpenEXR; see exr_float_reader.h.
#include "core/exr_float_reader.h"

#include <libdeflate.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <memory>

#include "core/error.h"
#include "core/limits.h"

namespace codedvo {
namespace {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "EXR values are copied as stored");

constexpr int kFloat = 2;  // OpenEXR's pixel type FLOAT.
constexpr int kNone = 0, kZips = 2, kZip = 3;
constexpr uint32_t kTiledDeepMultiPart = (1u << 9) | (1u << 11) | (1u << 12);

struct DecompressorDeleter {
  void operator()(libdeflate_decompressor* d) const { libdeflate_free_decompressor(d); }
};
using Decompressor = std::unique_ptr<libdeflate_decompressor, DecompressorDeleter>;

[[noreturn]] void ThrowCorrupt(const std::filesystem::path& path, const std::string& why) {
  ThrowFileError(path, "corrupt or truncated image: " + why);
}

template <typename T>
T Little(const unsigned char* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// The slot of each channel, or empty when this reader does not take the layout.
std::vector<int> TakenSlots(const ExrLayout& layout) {
  if ((layout.version & kTiledDeepMultiPart) || layout.tiled) return {};
  if (layout.compression != kNone && layout.compression != kZips && layout.compression != kZip)
    return {};
  std::vector<std::string> names;
  for (const ExrChannel& c : layout.channels) {
    if (c.pixel_type != kFloat || c.x_sampling != 1 || c.y_sampling != 1) return {};
    names.push_back(c.name);
  }
  return ExrChannelSlots(names);
}

std::vector<unsigned char> ReadWholeFile(const std::filesystem::path& path, uint64_t size) {
  std::ifstream in(path, std::ios::binary);
  std::vector<unsigned char> bytes(size);
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size));
  if (!in || in.gcount() != static_cast<std::streamsize>(size))
    ThrowFileError(path, "cannot read file");
  return bytes;
}

// Undoes ZIP's two steps on t[0, n) (exr_float_reader.h) into out[0, n).
void UndoPredictorAndSplit(unsigned char* t, size_t n, unsigned char* out) {
  for (size_t i = 1; i < n; ++i)
    t[i] = static_cast<unsigned char>(t[i - 1] + t[i] - 128);
  const unsigned char* even = t;
  const unsigned char* odd = t + (n + 1) / 2;
  for (size_t i = 0; i + 1 < n; i += 2) {
    out[i] = *even++;
    out[i + 1] = *odd++;
  }
  if (n % 2) out[n - 1] = *even;
}

// What one chunk decodes with: the file, its layout, and the scratch space.
struct ChunkReader {
  const std::filesystem::path& path;
  const std::vector<unsigned char>& file;
  const ExrLayout& layout;
  const std::vector<int>& slots;
  int64_t width, lines_per_chunk, line_bytes;
  libdeflate_decompressor* decompressor;
  std::vector<unsigned char> inflated, raw;

  // Decodes chunk `index` into image.
  void Read(int64_t index, Image* image) {
    const uint64_t entry = layout.table_offset + 8 * static_cast<uint64_t>(index);
    const uint64_t offset = Little<uint64_t>(&file[entry]);
    const std::string where = "chunk " + std::to_string(index);
    if (offset < entry || offset > file.size() || file.size() - offset < 8)
      ThrowCorrupt(path, where + " starts past the end of the file");
    const int64_t y = Little<int32_t>(&file[offset]);
    const int64_t packed = Little<int32_t>(&file[offset + 4]);
    const int64_t first = layout.y_min + index * lines_per_chunk;
    if (y != first)
      ThrowCorrupt(path,
                   where + " holds line " + std::to_string(y) + ", not " + std::to_string(first));
    const int64_t lines = std::min(lines_per_chunk, layout.y_max - y + 1);
    const int64_t raw_bytes = lines * line_bytes;
    if (packed <= 0 || static_cast<uint64_t>(packed) > file.size() - offset - 8)
      ThrowCorrupt(path, where + " claims " + std::to_string(packed) + " bytes");
    const unsigned char* data = &file[offset + 8];
    if (packed > raw_bytes)
      ThrowCorrupt(path, where + " has " + std::to_string(packed) + " bytes for " +
                             std::to_string(raw_bytes) + " raw");
    if (packed < raw_bytes) data = Inflate(data, packed, raw_bytes, where);
    Store(data, y - layout.y_min, lines, image);
  }

  const unsigned char* Inflate(const unsigned char* data, int64_t packed, int64_t raw_bytes,
                               const std::string& where) {
    if (layout.compression == kNone) ThrowCorrupt(path, where + " is short");
    inflated.resize(static_cast<size_t>(raw_bytes));
    raw.resize(static_cast<size_t>(raw_bytes));
    size_t actual = 0;
    if (libdeflate_zlib_decompress(decompressor, data, static_cast<size_t>(packed), inflated.data(),
                                   inflated.size(), &actual) != LIBDEFLATE_SUCCESS ||
        actual != inflated.size())
      ThrowCorrupt(path,
                   where + " does not inflate to its " + std::to_string(raw_bytes) + " bytes");
    UndoPredictorAndSplit(inflated.data(), inflated.size(), raw.data());
    return raw.data();
  }

  // Copies lines [row, row + lines) of channel rows into the interleaved image.
  void Store(const unsigned char* data, int64_t row, int64_t lines, Image* image) const {
    const size_t channels = slots.size();
    for (int64_t l = 0; l < lines; ++l) {
      float* dst = &image->pixels[static_cast<size_t>((row + l) * width) * channels];
      for (size_t c = 0; c < channels; ++c) {
        const unsigned char* src = data + l * line_bytes + static_cast<int64_t>(c) * width * 4;
        if (channels == 1) {
          std::memcpy(dst, src, static_cast<size_t>(width) * 4);
          continue;
        }
        for (int64_t x = 0; x < width; ++x)
          dst[x * channels + slots[c]] = Little<float>(src + 4 * x);
      }
    }
  }
};

}  // namespace

std::vector<int> ExrChannelSlots(const std::vector<std::string>& names) {
  if (names.size() == 1) return {0};
  if (names == std::vector<std::string>{"B", "G", "R"}) return {2, 1, 0};
  if (names == std::vector<std::string>{"A", "B", "G", "R"}) return {3, 2, 1, 0};
  return {};
}

bool ReadFloatScanlineExr(const std::filesystem::path& path, const ExrLayout& layout, Image* image,
                          ImageFileInfo* info) {
  const std::vector<int> slots = TakenSlots(layout);
  if (slots.empty()) return false;
  const int64_t width = layout.x_max - layout.x_min + 1;
  const int64_t height = layout.y_max - layout.y_min + 1;
  const int channels = static_cast<int>(slots.size());
  CheckImageSize(path, "the image", width, height, channels);
  const std::vector<unsigned char> file = ReadWholeFile(path, layout.file_size);
  const int64_t lines_per_chunk = layout.compression == kZip ? 16 : 1;
  const int64_t chunks = (height + lines_per_chunk - 1) / lines_per_chunk;
  // CheckExrHeader found room for the table; the file may have changed since.
  if (layout.table_offset > file.size() ||
      static_cast<uint64_t>(chunks) > (file.size() - layout.table_offset) / 8)
    ThrowCorrupt(path, "the chunk offset table is cut short");
  const Decompressor decompressor(libdeflate_alloc_decompressor());
  if (!decompressor) throw Error(path.string() + ": cannot decode image: out of memory");
  Image decoded(static_cast<int>(width), static_cast<int>(height), channels);
  ChunkReader reader{
      path, file, layout, slots, width, lines_per_chunk, width * channels * 4, decompressor.get(),
      {},   {}};
  for (int64_t i = 0; i < chunks; ++i)
    reader.Read(i, &decoded);
  *image = std::move(decoded);
  if (info) {
    info->bits_per_channel = 32;
    info->floating_point = true;
    info->channel_names = channels == 1 ? std::vector<std::string>{layout.channels[0].name}
                                        : std::vector<std::string>{"R", "G", "B", "A"};
    info->channel_names.resize(channels);
  }
  return true;
}

}  // namespace codedvo
