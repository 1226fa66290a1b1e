// Atomic file output: write to a temporary sibling, then rename it into place, so that a crash
// or kill -9 never leaves a half-written file under the final name.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace codedvo {

// Calls write(temp_path) and renames temp_path to target. The temporary file lives in the
// target's folder and keeps its extension (image writers choose the format by extension). On
// any exception the temporary file is removed and the exception propagates. Creates missing
// parent folders; throws naming target if target is a folder.
void WriteFileAtomically(const std::filesystem::path& target,
                         const std::function<void(const std::filesystem::path& temp)>& write);

// Removes the temporaries (".<stem>.tmp-<pid>-...", TempSibling's names) in folder left by
// processes of this machine that no longer run: a kill -9 during a write leaves one behind.
// Temporaries of live processes, this one included, stay. Returns how many were removed; a
// missing folder has none. Throws naming the file if one cannot be removed.
int RemoveStaleTemporaries(const std::filesystem::path& folder);

// Several outputs of one command, committed together: Write writes each to a temporary sibling
// of its target; Commit renames them all into place. If Commit is never reached (an exception,
// a failed write) the destructor removes the temporaries and no target is touched. The renames
// are not one atomic step, but they start only after every file was written. Errors name the
// target, not the temporary.
class AtomicFileSet {
 public:
  AtomicFileSet() = default;
  ~AtomicFileSet();
  AtomicFileSet(const AtomicFileSet&) = delete;
  AtomicFileSet& operator=(const AtomicFileSet&) = delete;

  // Calls write(temp) for target's temporary (as WriteFileAtomically, without the rename).
  void Write(const std::filesystem::path& target,
             const std::function<void(const std::filesystem::path& temp)>& write);
  // Renames every temporary to its target, in the order written. Throws naming the target that
  // could not be moved (the ones before it are in place, the rest are removed).
  void Commit();

 private:
  struct Staged {
    std::filesystem::path temp, target;
  };
  std::vector<Staged> staged_;
};

// Creates folder and its missing parents. Throws Error("<folder>: cannot create folder: <OS
// reason>") if it cannot, or if a file (not a folder) of that name is in the way.
void CreateFolder(const std::filesystem::path& folder);

// Writes text to target atomically.
void WriteTextFileAtomically(const std::filesystem::path& target, const std::string& text);

// Reads a whole file as bytes; throws naming the file if it cannot be read.
std::string ReadTextFile(const std::filesystem::path& path);

}  // namespace codedvo
