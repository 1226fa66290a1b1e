#include "core/atomic_file.h"

#include <signal.h>
#include <unistd.h>

#include <cctype>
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

// The writer's pid in a temporary's name ".<stem>.tmp-<pid>-<thread>-<tick><ext>", or 0 if the
// name is not a temporary's.
pid_t TemporaryOwner(const std::string& name) {
  const size_t tag = name.rfind(".tmp-");
  if (name.empty() || name[0] != '.' || tag == std::string::npos) return 0;
  size_t end = tag + 5;
  pid_t pid = 0;
  while (end < name.size() && std::isdigit(static_cast<unsigned char>(name[end])) && pid < 1 << 22)
    pid = pid * 10 + (name[end++] - '0');
  return end < name.size() && name[end] == '-' ? pid : 0;
}

bool ProcessRuns(pid_t pid) {
  return kill(pid, 0) == 0 || errno == EPERM;  // EPERM: it runs, as another user.
}

}  // namespace

int RemoveStaleTemporaries(const std::filesystem::path& folder) {
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec)) return 0;
  int removed = 0;
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec)) {
    const pid_t owner = TemporaryOwner(entry.path().filename().string());
    if (owner <= 0 || owner == getpid() || ProcessRuns(owner)) continue;
    if (!std::filesystem::remove(entry.path(), ec) && ec)
      ThrowFileError(entry.path(), "cannot remove stale temporary file: " + ec.message());
    ++removed;
  }
  return removed;
}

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

AtomicFileSet::~AtomicFileSet() {
  std::error_code ec;
  for (const Staged& s : staged_)
    std::filesystem::remove(s.temp, ec);
}

void AtomicFileSet::Write(const std::filesystem::path& target,
                          const std::function<void(const std::filesystem::path& temp)>& write) {
  if (target.has_parent_path()) CreateFolder(target.parent_path());
  if (std::filesystem::is_directory(target))
    ThrowFileError(target, "cannot write file: " + std::string(std::strerror(EISDIR)));
  staged_.push_back({TempSibling(target), target});
  try {
    write(staged_.back().temp);
  } catch (const Error& e) {  // The writer names the temporary: name the target instead.
    std::string message = e.what();
    const std::string temp = staged_.back().temp.string();
    for (size_t at = message.find(temp); at != std::string::npos; at = message.find(temp))
      message.replace(at, temp.size(), target.string());
    throw Error(message);
  }
}

void AtomicFileSet::Commit() {
  std::vector<Staged> staged = std::move(staged_);
  staged_.clear();
  for (size_t i = 0; i < staged.size(); ++i) {
    std::error_code ec;
    std::filesystem::rename(staged[i].temp, staged[i].target, ec);
    if (!ec) continue;
    staged_.assign(staged.begin() + i, staged.end());  // The destructor removes these.
    ThrowFileError(staged[i].target, "cannot move temporary file into place: " + ec.message());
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
