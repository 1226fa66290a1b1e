#include "core/exr_header.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/limits.h"

namespace codedvo {
namespace {

namespace fs = std::filesystem;

constexpr uint32_t kExrMagic = 20000630;
constexpr uint32_t kMultiPartFlag = 1u << 12;
constexpr size_t kMaxNameBytes = 255;  // With the long-names flag; 31 without.

// The file's bytes, read on demand from its start: the headers are a few KiB, the pixels may be
// megabytes, and only the headers are wanted.
class HeaderBytes {
 public:
  explicit HeaderBytes(const fs::path& path) : path_(path), in_(path, std::ios::binary) {
    std::error_code ec;
    size_ = fs::file_size(path, ec);
    if (!in_ || ec) ThrowFileError(path, "cannot open file: " + ec.message());
  }
  uint64_t size() const { return size_; }
  // The n bytes at offset; throws if the file ends before them.
  const unsigned char* At(uint64_t offset, uint64_t n) {
    if (offset > size_ || n > size_ - offset)
      ThrowFileError(path_, "EXR header is truncated: it needs bytes up to " +
                                std::to_string(offset + n) + " of a " + std::to_string(size_) +
                                "-byte file");
    if (offset + n > bytes_.size()) Load(std::max<uint64_t>(offset + n, 2 * bytes_.size()));
    return bytes_.data() + offset;
  }

 private:
  void Load(uint64_t want) {
    const uint64_t end = std::min<uint64_t>(std::max<uint64_t>(want, 4096), size_);
    const size_t start = bytes_.size();
    bytes_.resize(end);
    in_.read(reinterpret_cast<char*>(bytes_.data() + start),
             static_cast<std::streamsize>(end - start));
    if (!in_) ThrowFileError(path_, "cannot read file");
  }
  fs::path path_;
  std::ifstream in_;
  uint64_t size_ = 0;
  std::vector<unsigned char> bytes_;
};

uint32_t Little32(const unsigned char* p) {
  return uint32_t{p[0]} | (uint32_t{p[1]} << 8) | (uint32_t{p[2]} << 16) | (uint32_t{p[3]} << 24);
}

int32_t LittleInt32(const unsigned char* p) {
  const uint32_t u = Little32(p);
  int32_t v;
  std::memcpy(&v, &u, 4);
  return v;
}

// What the chunk count of a part depends on.
struct PartHeader {
  bool has_window = false;
  int64_t x_min = 0, y_min = 0, x_max = -1, y_max = -1;
  int compression = 0;
  std::vector<ExrChannel> channel_list;
  bool tiled = false;
  int64_t tile_x = 0, tile_y = 0;
  int64_t chunk_count = -1;  // The chunkCount attribute, if any.
};

// Scan lines per chunk of each compression (OpenEXR's compression table); 256 (DWAB, the most)
// for one this code does not know, which gives the fewest chunks: the check stays a lower bound.
int64_t LinesPerChunk(int compression) {
  static const int64_t kLines[] = {1, 1, 1, 16, 32, 16, 32, 32, 32, 256};
  return compression >= 0 && compression < 10 ? kLines[compression] : 256;
}

// Reads a NUL-terminated name at *offset (advancing past the NUL); "" for the empty name.
std::string ReadName(HeaderBytes* bytes, uint64_t* offset, const fs::path& path) {
  std::string name;
  for (;;) {
    const char c = static_cast<char>(*bytes->At(*offset, 1));
    ++*offset;
    if (c == '\0') return name;
    if (name.size() == kMaxNameBytes)
      ThrowFileError(path, "EXR header has a name longer than " + std::to_string(kMaxNameBytes) +
                               " bytes (corrupt file)");
    name += c;
  }
}

// Reads the channels of a chlist value: per channel a name, then int32 pixel type, 4 bytes of
// flags, int32 x and y sampling; an empty name ends. A pixel type other than uint (0), half (1)
// or float (2) makes OpenImageIO 2.4 abort, so it is refused here.
std::vector<ExrChannel> ReadChannelList(HeaderBytes* bytes, uint64_t offset, uint64_t end,
                                        const fs::path& path) {
  std::vector<ExrChannel> channels;
  while (offset < end) {
    ExrChannel channel;
    channel.name = ReadName(bytes, &offset, path);
    if (channel.name.empty()) {
      // OpenEXR reads the list up to its empty name, not to the attribute's size: they must agree,
      // or OpenEXR reads the rest of the header from another place than we do.
      if (offset != end)
        ThrowFileError(path, "EXR channel list ends before its attribute does (corrupt file)");
      return channels;
    }
    const unsigned char* fields = bytes->At(offset, 16);
    channel.pixel_type = LittleInt32(fields);
    if (channel.pixel_type < 0 || channel.pixel_type > 2)
      ThrowFileError(path, "EXR channel '" + channel.name + "' has pixel type " +
                               std::to_string(channel.pixel_type) + " (not uint, half or float)");
    channel.x_sampling = LittleInt32(fields + 8);
    channel.y_sampling = LittleInt32(fields + 12);
    if (channel.x_sampling < 1 || channel.y_sampling < 1)
      ThrowFileError(path, "EXR channel '" + channel.name + "' has a sampling rate below 1");
    offset += 16;
    channels.push_back(std::move(channel));
  }
  ThrowFileError(path, "EXR channel list runs past its attribute (corrupt file)");
}

// The value size of the OpenEXR attribute types whose readers read a fixed number of bytes
// whatever size the file gives (OpenEXR "File Layout", attribute types); 0 for the others.
uint64_t FixedValueSize(const std::string& type) {
  static const std::pair<const char*, uint64_t> kSizes[] = {{"box2i", 16},
                                                            {"box2f", 16},
                                                            {"chromaticities", 32},
                                                            {"compression", 1},
                                                            {"deepImageState", 1},
                                                            {"double", 8},
                                                            {"envmap", 1},
                                                            {"float", 4},
                                                            {"int", 4},
                                                            {"keycode", 28},
                                                            {"lineOrder", 1},
                                                            {"m33f", 36},
                                                            {"m33d", 72},
                                                            {"m44f", 64},
                                                            {"m44d", 128},
                                                            {"rational", 8},
                                                            {"tiledesc", 9},
                                                            {"timecode", 8},
                                                            {"v2i", 8},
                                                            {"v2f", 8},
                                                            {"v2d", 16},
                                                            {"v3i", 12},
                                                            {"v3f", 12},
                                                            {"v3d", 24}};
  for (const auto& [name, size] : kSizes)
    if (type == name) return size;
  return 0;
}

void ReadAttributeValue(const std::string& name, const std::string& type, uint64_t offset,
                        uint64_t size, HeaderBytes* bytes, PartHeader* part, const fs::path& path) {
  if (name == "dataWindow" && type == "box2i" && size == 16) {
    const unsigned char* v = bytes->At(offset, 16);
    part->has_window = true;
    part->x_min = LittleInt32(v), part->y_min = LittleInt32(v + 4);
    part->x_max = LittleInt32(v + 8), part->y_max = LittleInt32(v + 12);
  } else if (name == "compression" && size == 1) {
    part->compression = *bytes->At(offset, 1);
  } else if (name == "tiles" && type == "tiledesc" && size == 9) {
    const unsigned char* v = bytes->At(offset, 9);
    part->tiled = true;
    part->tile_x = Little32(v), part->tile_y = Little32(v + 4);
  } else if (name == "chunkCount" && type == "int" && size == 4) {
    part->chunk_count = LittleInt32(bytes->At(offset, 4));
  } else if (name == "channels" && type == "chlist") {
    part->channel_list = ReadChannelList(bytes, offset, offset + size, path);
  }
}

// A preview image is uint32 width and height, then width x height RGBA bytes, which OpenEXR
// allocates and reads whatever the attribute's size says.
void CheckPreview(HeaderBytes* bytes, uint64_t offset, uint64_t size, const std::string& name,
                  const fs::path& path) {
  const unsigned char* v = bytes->At(offset, std::min<uint64_t>(size, 8));
  if (size < 8 || (size - 8) % 4 != 0 || uint64_t{Little32(v)} * Little32(v + 4) != (size - 8) / 4)
    ThrowFileError(path, "EXR preview attribute '" + name + "' does not hold its pixels");
}

// Reads one header's attributes from *offset up to and past its empty name.
PartHeader ReadPartHeader(HeaderBytes* bytes, uint64_t* offset, const fs::path& path) {
  PartHeader part;
  for (;;) {
    const std::string name = ReadName(bytes, offset, path);
    if (name.empty()) return part;
    const std::string type = ReadName(bytes, offset, path);
    const int32_t size = LittleInt32(bytes->At(*offset, 4));
    *offset += 4;
    if (size < 0 || static_cast<uint64_t>(size) > bytes->size() - *offset)
      ThrowFileError(path, "EXR attribute '" + name + "' claims " + std::to_string(size) +
                               " bytes, the file has " + std::to_string(bytes->size() - *offset) +
                               " left (truncated or corrupt file)");
    const uint64_t fixed = FixedValueSize(type);
    if (fixed != 0 && static_cast<uint64_t>(size) != fixed)
      ThrowFileError(path, "EXR attribute '" + name + "' of type " + type + " has " +
                               std::to_string(size) + " bytes, not " + std::to_string(fixed) +
                               " (corrupt file)");
    if (type == "preview") CheckPreview(bytes, *offset, static_cast<uint64_t>(size), name, path);
    ReadAttributeValue(name, type, *offset, static_cast<uint64_t>(size), bytes, &part, path);
    *offset += static_cast<uint64_t>(size);
  }
}

// Checks the part's data window and returns the chunks of its offset table (a lower bound for
// mip-mapped tiles: level 0 only).
int64_t CheckedChunks(const PartHeader& part, size_t index, const fs::path& path) {
  const std::string what = "EXR part " + std::to_string(index);
  if (!part.has_window) ThrowFileError(path, what + " has no dataWindow attribute");
  const int64_t width = part.x_max - part.x_min + 1, height = part.y_max - part.y_min + 1;
  if (width < 1 || height < 1) ThrowFileError(path, what + " has an empty data window");
  CheckImageSize(path, what + "'s data window", width, height,
                 std::max<int64_t>(static_cast<int64_t>(part.channel_list.size()), 1));
  if (part.chunk_count >= 0) return part.chunk_count;
  if (part.tiled) {
    if (part.tile_x < 1 || part.tile_y < 1)
      ThrowFileError(path, what + " has a tile size of " + std::to_string(part.tile_x) + " x " +
                               std::to_string(part.tile_y));
    return ((width + part.tile_x - 1) / part.tile_x) * ((height + part.tile_y - 1) / part.tile_y);
  }
  const int64_t lines = LinesPerChunk(part.compression);
  return (height + lines - 1) / lines;
}

}  // namespace

ExrLayout CheckExrHeader(const fs::path& path) {
  if (!fs::exists(path)) ThrowFileError(path, "file not found");
  if (!fs::is_regular_file(path)) ThrowFileError(path, "is not a regular file");
  HeaderBytes bytes(path);
  if (bytes.size() < 8 || Little32(bytes.At(0, 4)) != kExrMagic)
    ThrowFileError(path, "not a readable OpenEXR file (bad magic number)");
  const uint32_t version = Little32(bytes.At(4, 4));
  uint64_t offset = 8;
  std::vector<PartHeader> parts;
  do {
    if (parts.size() == static_cast<size_t>(kMaxDepthLayers))
      ThrowFileError(
          path, "EXR has more than the limit of " + std::to_string(kMaxDepthLayers) + " parts");
    parts.push_back(ReadPartHeader(&bytes, &offset, path));
  } while ((version & kMultiPartFlag) && *bytes.At(offset, 1) != 0);
  if (version & kMultiPartFlag) ++offset;  // The empty header that ends the list.
  int64_t chunks = 0;
  for (size_t i = 0; i < parts.size(); ++i) {
    chunks += CheckedChunks(parts[i], i, path);
    if (chunks < 0 || static_cast<uint64_t>(chunks) > (bytes.size() - offset) / 8)
      ThrowFileError(path, "EXR offset tables need " + std::to_string(chunks) +
                               " chunks of 8 bytes, the file has " +
                               std::to_string(bytes.size() - offset) +
                               " bytes after its headers (truncated or corrupt file)");
  }
  const PartHeader& first = parts.front();
  ExrLayout layout;
  layout.version = version;
  layout.compression = first.compression;
  layout.x_min = first.x_min, layout.y_min = first.y_min;
  layout.x_max = first.x_max, layout.y_max = first.y_max;
  layout.channels = first.channel_list;
  layout.tiled = first.tiled;
  layout.table_offset = offset;
  layout.file_size = bytes.size();
  return layout;
}

}  // namespace codedvo
