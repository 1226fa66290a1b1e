// Which flag sets which Options field. Library errors name fields ("max_diff_s"), never flags;
// each subcommand keeps a table {field, flag} of the fields its flags set, and its callback runs
// under NamingFlags, so that a library error naming a field also names the flag, in front:
//   --max-diff: association options: max_diff_s must be a finite number of seconds >= 0, got -1
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace codedvo::apps {

struct FieldFlag {
  std::string field;  // As library messages name it, e.g. "max_diff_s" or "noise.model".
  std::string flag;   // The flag that sets it, e.g. "--max-diff".
};
using FieldFlags = std::vector<FieldFlag>;

// message with "<flags of the fields it names, comma-separated>: " in front (table order, each
// flag once), or message itself if it names none. A field is named where it appears as a whole
// word: not preceded or followed by a letter, digit or any of "_.-/" (so "depth_scale" is not
// found in "gt_depth_scale" nor in a path "/data/depth_scale/").
std::string NameFlags(const FieldFlags& table, const std::string& message);

// A CLI11 callback that runs body; a codedvo::Error from it whose message names a field of table
// is rethrown with its message passed through NameFlags(table, ...): as a UsageError (exit
// status 2) unless the message is about a file ("<file>: ...", bad data, exit status 1). Others
// propagate unchanged.
std::function<void()> NamingFlags(FieldFlags table, std::function<void()> body);

}  // namespace codedvo::apps
