#include "core/npy.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <numeric>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/limits.h"

namespace codedvo {
namespace {

constexpr char kMagic[] = "\x93NUMPY";

size_t Product(const std::vector<size_t>& shape) {
  return std::accumulate(shape.begin(), shape.end(), size_t{1}, std::multiplies<size_t>());
}

// Where the value of 'key' starts in the header's Python dict literal (after "'key'", optional
// whitespace, ':' and optional whitespace), searching from the occurrence of the key at or after
// from; npos if there is none.
size_t ValueStart(const std::string& header, const std::string& key, size_t* from) {
  const std::string quoted = "'" + key + "'";
  for (size_t at = header.find(quoted, *from); at != std::string::npos;
       at = header.find(quoted, at + 1)) {
    *from = at + 1;
    size_t i = at + quoted.size();
    while (i < header.size() && std::isspace(static_cast<unsigned char>(header[i])))
      ++i;
    if (i >= header.size() || header[i] != ':') continue;
    ++i;
    while (i < header.size() && std::isspace(static_cast<unsigned char>(header[i])))
      ++i;
    return i;
  }
  return std::string::npos;
}

// The text between open and close (e.g. ' and ', or ( and )) that is the value of 'key', at the
// first occurrence of the key with such a value; false if there is none.
bool DictValue(const std::string& header, const std::string& key, char open, char close,
               std::string* value) {
  size_t from = 0;
  for (size_t i = ValueStart(header, key, &from); i != std::string::npos;
       i = ValueStart(header, key, &from)) {
    if (i >= header.size() || header[i] != open) continue;
    const size_t end = header.find(close, i + 1);
    if (end == std::string::npos) continue;
    *value = header.substr(i + 1, end - i - 1);
    return true;
  }
  return false;
}

// True if some occurrence of 'key' has the value True.
bool DictTrue(const std::string& header, const std::string& key) {
  size_t from = 0;
  for (size_t i = ValueStart(header, key, &from); i != std::string::npos;
       i = ValueStart(header, key, &from)) {
    if (header.compare(i, 4, "True") == 0) return true;
  }
  return false;
}

std::vector<size_t> ParseShape(const std::string& header, const std::filesystem::path& path) {
  std::string dims;
  if (!DictValue(header, "shape", '(', ')', &dims)) ThrowFileError(path, "npy header has no shape");
  std::vector<size_t> shape;
  std::stringstream stream(dims);
  std::string item;
  while (std::getline(stream, item, ',')) {
    const auto first = item.find_first_not_of(" \t");
    if (first == std::string::npos) continue;
    const auto last = item.find_last_not_of(" \t");
    const std::string digits = item.substr(first, last - first + 1);
    // Digits only: std::stoul would wrap "-64" to 2^64 - 64.
    if (digits.size() > 18 || digits.find_first_not_of("0123456789") != std::string::npos)
      ThrowFileError(path, "npy header has a bad shape '" + dims + "'");
    shape.push_back(std::stoull(digits));
  }
  return shape;
}

// The product of shape; throws naming the file and the limit if it exceeds kMaxArrayValues
// (checked factor by factor, so it cannot overflow).
size_t CheckedCount(const std::vector<size_t>& shape, const std::filesystem::path& path) {
  size_t count = 1;
  for (size_t d : shape) {
    if (d != 0 && count > static_cast<size_t>(kMaxArrayValues) / d) {
      std::string dims;
      for (size_t e : shape)
        dims += (dims.empty() ? "" : "x") + std::to_string(e);
      ThrowFileError(path, "npy shape " + dims + " has more than the limit of " +
                               std::to_string(kMaxArrayValues) + " values");
    }
    count *= d;
  }
  return count;
}

}  // namespace

NpyArray ReadNpy(const std::filesystem::path& path) {
  const std::string bytes = ReadTextFile(path);
  if (bytes.size() < 10 || bytes.compare(0, 6, kMagic, 6) != 0) {
    ThrowFileError(path, "not a .npy file (bad magic)");
  }
  const int major = static_cast<unsigned char>(bytes[6]);
  size_t header_len = 0;
  size_t offset = 0;
  if (major == 1) {
    header_len = static_cast<unsigned char>(bytes[8]) | (static_cast<unsigned char>(bytes[9]) << 8);
    offset = 10;
  } else if (major == 2 || major == 3) {
    if (bytes.size() < 12) ThrowFileError(path, "truncated .npy header");
    uint32_t len = 0;
    std::memcpy(&len, bytes.data() + 8, 4);
    header_len = len;
    offset = 12;
  } else {
    ThrowFileError(path, "unsupported .npy version " + std::to_string(major));
  }
  if (bytes.size() < offset + header_len) ThrowFileError(path, "truncated .npy header");
  const std::string header = bytes.substr(offset, header_len);
  offset += header_len;

  std::string descr;
  if (!DictValue(header, "descr", '\'', '\'', &descr))
    ThrowFileError(path, "npy header has no dtype");
  if (DictTrue(header, "fortran_order"))
    ThrowFileError(path, "Fortran-order arrays are not supported (save with C order)");
  NpyArray array;
  array.shape = ParseShape(header, path);
  const size_t count = CheckedCount(array.shape, path);
  size_t item_size = 0;
  if (descr == "<f4" || descr == "=f4" || descr == "f4") {
    item_size = 4;
  } else if (descr == "<f8" || descr == "=f8" || descr == "f8") {
    item_size = 8;
  } else {
    ThrowFileError(path, "dtype '" + descr + "' is not supported (need little-endian float32)");
  }
  // Checked without overflow, so that a shape whose product wraps cannot pass for a small one.
  bool overflow = false;
  size_t checked = 1;
  for (size_t d : array.shape)
    overflow = __builtin_mul_overflow(checked, d, &checked) || overflow;
  const bool empty = std::count(array.shape.begin(), array.shape.end(), size_t{0}) > 0;
  if (!empty && (overflow || checked > (bytes.size() - offset) / item_size)) {
    ThrowFileError(path, "truncated .npy data: shape needs more bytes than the file's " +
                             std::to_string(bytes.size() - offset));
  }
  if (bytes.size() < offset + count * item_size) {
    ThrowFileError(path, "truncated .npy data: expected " + std::to_string(count * item_size) +
                             " bytes, found " + std::to_string(bytes.size() - offset));
  }
  array.values.resize(count);
  if (count == 0) return array;  // memcpy must not see values.data() == nullptr.
  if (item_size == 4) {
    std::memcpy(array.values.data(), bytes.data() + offset, count * 4);
  } else {
    for (size_t i = 0; i < count; ++i) {
      double v = 0;
      std::memcpy(&v, bytes.data() + offset + i * 8, 8);
      array.values[i] = static_cast<float>(v);
    }
  }
  return array;
}

void WriteNpy(const std::filesystem::path& path, const std::vector<size_t>& shape,
              const std::vector<float>& values) {
  Ensure(Product(shape) == values.size(), path.string() + ": npy shape does not match the data");
  std::string dims;
  for (size_t d : shape)
    dims += std::to_string(d) + ",";
  if (shape.size() > 1) dims.pop_back();
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + dims + "), }";
  // Pad so that the data starts on a 64-byte boundary, header ends with '\n'.
  const size_t unpadded = 10 + header.size() + 1;
  header.append((64 - unpadded % 64) % 64, ' ');
  header.push_back('\n');
  std::string bytes(kMagic, 6);
  bytes.push_back(1);
  bytes.push_back(0);
  bytes.push_back(static_cast<char>(header.size() & 0xff));
  bytes.push_back(static_cast<char>(header.size() >> 8));
  bytes += header;
  bytes.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(float));
  WriteTextFileAtomically(path, bytes);
}

}  // namespace codedvo
