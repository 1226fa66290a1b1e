#include "core/atomic_file.h"

#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>
#include <thread>

#include "core/error.h"

namespace codedvo {
namespace {

std::filesystem::path TempSibling(const std::filesystem::path& target) {
  const auto tick = std::chrono::steady_clock::now().time_since_epoch().count();
  const size_t thread = std::hash<std::thread::id>()(std::this_thread::get_id());
  std::ostringstream name;
  name << "." << target.stem().string() << ".tmp-" << getpid() << "-" << (thread % 100000) << "-"
       << (tick % 1000000000) << target.extension().string();
  return target.parent_path() / name.str();
}

}  // namespace

void CreateFolder(const std::filesystem::path& folder) {
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) ThrowFileError(folder, "cannot create folder: " + ec.message());
  if (!std::filesystem::is_directory(folder))
    ThrowFileError(folder, "cannot create folder: a file of that name exists");
}

void WriteFileAtomically(const std::filesystem::path& target,
                         const std::function<void(const std::filesystem::path& temp)>& write) {
  std::error_code ec;
  if (target.has_parent_path()) CreateFolder(target.parent_path());
  if (std::filesystem::is_directory(target))
    ThrowFileError(target, "cannot write file: " + std::string(std::strerror(EISDIR)));
  const std::filesystem::path temp = TempSibling(target);
  try {
    write(temp);
  } catch (...) {
    std::filesystem::remove(temp, ec);
    throw;
  }
  std::filesystem::rename(temp, target, ec);
  if (ec) {
    std::filesystem::remove(temp, ec);
    ThrowFileError(target, "cannot move temporary file into place: " + ec.message());
  }
}

void WriteTextFileAtomically(const std::filesystem::path& target, const std::string& text) {
  WriteFileAtomically(target, [&](const std::filesystem::path& temp) {
    std::ofstream out(temp, std::ios::binary);
    if (!out) ThrowFileError(target, "cannot write file: " + std::string(std::strerror(errno)));
    out << text;
    out.close();
    if (!out) ThrowFileError(target, "cannot write file: " + std::string(std::strerror(errno)));
  });
}

std::string ReadTextFile(const std::filesystem::path& path) {
  if (std::filesystem::is_directory(path)) ThrowFileError(path, "is a folder, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowFileError(path, "cannot open file: " + std::string(std::strerror(errno)));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) ThrowFileError(path, "cannot read file");
  return text.str();
}

}  // namespace codedvo
