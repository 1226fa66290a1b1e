// Atomic file output: write to a temporary sibling, then rename it into place, so that a crash
// or kill -9 never leaves a half-written file under the final name.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

namespace codedvo {

// Calls write(temp_path) and renames temp_path to target. The temporary file lives in the
// target's folder and keeps its extension (image writers choose the format by extension). On
// any exception the temporary file is removed and the exception propagates. Creates missing
// parent folders; throws naming target if target is a folder.
void WriteFileAtomically(const std::filesystem::path& target,
                         const std::function<void(const std::filesystem::path& temp)>& write);

// Creates folder and its missing parents. Throws Error("<folder>: cannot create folder: <OS
// reason>") if it cannot, or if a file (not a folder) of that name is in the way.
void CreateFolder(const std::filesystem::path& folder);

// Writes text to target atomically.
void WriteTextFileAtomically(const std::filesystem::path& target, const std::string& text);

// Reads a whole file as bytes; throws naming the file if it cannot be read.
std::string ReadTextFile(const std::filesystem::path& path);

}  // namespace codedvo
