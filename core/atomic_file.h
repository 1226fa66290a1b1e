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
// parent folders.
void WriteFileAtomically(const std::filesystem::path& target,
                         const std::function<void(const std::filesystem::path& temp)>& write);

// Removes the temporaries (".<stem>.tmp-<pid>-...", TempSibling's names) in folder left by
// processes of this machine that no longer run: a kill -9 during a write leaves one behind.
// Temporaries of live processes, this one included, stay. Returns how many were removed; a
// missing folder has none. Throws naming the file if one cannot be removed.
int RemoveStaleTemporaries(const std::filesystem::path& folder);

// Writes text to target atomically.
void WriteTextFileAtomically(const std::filesystem::path& target, const std::string& text);

// Reads a whole file as bytes; throws naming the file if it cannot be read.
std::string ReadTextFile(const std::filesystem::path& path);

}  // namespace codedvo
