// TUM index files; see tum_index.h.
#include "core/tum_index.h"

#include <cmath>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"

namespace codedvo {
namespace fs = std::filesystem;
namespace {

[[noreturn]] void ThrowLine(const fs::path& path, int line, const std::string& what) {
  throw Error(path.string() + ":" + std::to_string(line) + ": " + what);
}

// Whitespace-separated fields of the non-comment lines, with their line numbers.
std::vector<std::pair<int, std::vector<std::string>>> IndexLines(const fs::path& path) {
  if (!fs::is_regular_file(path)) ThrowFileError(path, "index file not found");
  std::istringstream stream(ReadTextFile(path));
  std::vector<std::pair<int, std::vector<std::string>>> lines;
  std::string line;
  int number = 0;
  while (std::getline(stream, line)) {
    ++number;
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream fields(line);
    std::vector<std::string> tokens;
    for (std::string token; fields >> token;)
      tokens.push_back(token);
    if (!tokens.empty()) lines.emplace_back(number, tokens);
  }
  return lines;
}

double ParseTime(const std::string& token, const fs::path& path, int line) {
  try {
    size_t used = 0;
    const double value = std::stod(token, &used);
    if (used == token.size() && std::isfinite(value)) return value;
  } catch (const std::exception&) {
  }
  ThrowLine(path, line, "timestamp '" + token + "' is not a number");
}

}  // namespace

std::vector<std::pair<double, std::string>> ReadTumIndex(const fs::path& path) {
  std::vector<std::pair<double, std::string>> entries;
  for (const auto& [line, fields] : IndexLines(path)) {
    if (fields.size() != 2) {
      ThrowLine(path, line,
                "expected 2 fields 'timestamp path', found " + std::to_string(fields.size()));
    }
    entries.emplace_back(ParseTime(fields[0], path, line), fields[1]);
  }
  if (entries.empty()) ThrowFileError(path, "index lists no files");
  return entries;
}

bool IsTumDepthPath(const std::string& path) {
  return path.rfind("depth", 0) == 0 || path.find("/depth") != std::string::npos ||
         path.find("\\depth") != std::string::npos;
}

std::vector<TumAssociationLine> ReadTumAssociations(const fs::path& path) {
  std::vector<TumAssociationLine> out;
  for (const auto& [line, f] : IndexLines(path)) {
    if (f.size() != 4) {
      ThrowLine(path, line,
                "expected 4 fields 't1 path1 t2 path2', found " + std::to_string(f.size()));
    }
    const double t1 = ParseTime(f[0], path, line), t2 = ParseTime(f[2], path, line);
    const bool first_depth = IsTumDepthPath(f[1]), second_depth = IsTumDepthPath(f[3]);
    if (first_depth == second_depth) {
      ThrowLine(path, line, "cannot tell the depth column: exactly one path must lie under depth/");
    }
    out.push_back(first_depth ? TumAssociationLine{t2, f[3], t1, f[1], line, true}
                              : TumAssociationLine{t1, f[1], t2, f[3], line, false});
  }
  if (out.empty()) ThrowFileError(path, "lists no frames");
  return out;
}

}  // namespace codedvo
