// Content hashes; see content_hash.h.
#include "apps/pipeline/content_hash.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <vector>

#include "core/error.h"
#include "core/hash.h"

namespace codedvo::apps {
namespace {

namespace fs = std::filesystem;

bool Hidden(const std::string& name) {
  return name.empty() || name[0] == '.' || name.find(".tmp") != std::string::npos;
}

}  // namespace

void ContentHash::AddWord(uint64_t word) {
  a_ = Mix64(a_ ^ word) + 0x9E3779B97F4A7C15ull;
  b_ = Mix64(b_ + word * 0xD6E8FEB86659FD93ull) ^ (b_ >> 29);
}

void ContentHash::Add(std::string_view bytes) {
  AddWord(bytes.size());
  size_t i = 0;
  for (; i + 8 <= bytes.size(); i += 8) {
    uint64_t w;
    std::memcpy(&w, bytes.data() + i, 8);
    AddWord(w);
  }
  uint64_t tail = 0;
  std::memcpy(&tail, bytes.data() + i, bytes.size() - i);
  AddWord(tail);
}

void ContentHash::AddFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowFileError(path, "cannot be read");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) ThrowFileError(path, "read failed");
  Add(bytes);
}

void ContentHash::AddTree(const fs::path& dir, const std::vector<std::string>& skip_prefixes) {
  if (!fs::is_directory(dir)) ThrowFileError(dir, "is not a folder");
  std::vector<std::string> files;
  for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator();
       ++it) {
    const fs::path relative = fs::relative(it->path(), dir);
    const std::string name = it->path().filename().string();
    const bool skipped =
        Hidden(name) || (it.depth() == 0 && std::any_of(skip_prefixes.begin(), skip_prefixes.end(),
                                                        [&](const std::string& prefix) {
                                                          return name.rfind(prefix, 0) == 0;
                                                        }));
    if (skipped) {
      if (it->is_directory()) it.disable_recursion_pending();
      continue;
    }
    if (it->is_regular_file()) files.push_back(relative.generic_string());
  }
  std::sort(files.begin(), files.end());
  AddWord(files.size());
  for (const std::string& f : files) {
    Add(f);
    AddFile(dir / f);
  }
}

std::string ContentHash::Hex() const {
  char text[33];
  std::snprintf(text, sizeof(text), "%016llx%016llx", static_cast<unsigned long long>(Mix64(a_)),
                static_cast<unsigned long long>(Mix64(b_)));
  return text;
}

}  // namespace codedvo::apps
