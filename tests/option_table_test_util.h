// Checks shared by the suites of options bound by an OptionTable (core/option_table.h): a
// command's --help has one flag per field with the field's help and default, and the table's
// JSON round-trips and names an unknown key.
#pragma once

#include <gtest/gtest.h>

#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/option_table.h"
#include "tests/test_util.h"

namespace codedvo::testing {

// The entries of CLI11 help text: a line that starts with "  -" and the continuation lines
// below it (deeper indented), joined with spaces.
inline std::vector<std::string> HelpEntries(const std::string& help) {
  std::vector<std::string> entries;
  std::istringstream lines(help);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("  -", 0) == 0) {
      entries.push_back(line.substr(2));
    } else if (!entries.empty() && line.rfind("     ", 0) == 0) {
      entries.back() += " " + line.substr(line.find_first_not_of(' '));
    }
  }
  return entries;
}

// The entries of help whose flag names (the first word, comma-separated) include flag.
inline std::vector<std::string> FlagEntries(const std::string& help, const std::string& flag) {
  std::vector<std::string> found;
  for (const std::string& entry : HelpEntries(help)) {
    std::istringstream names(entry.substr(0, entry.find(' ')));
    for (std::string name; std::getline(names, name, ',');)
      if (name == flag) found.push_back(entry);
  }
  return found;
}

// Every field of table whose key is not in skip has exactly one flag in help, documented with
// the field's help text and (but for bool flags and empty strings) "[default: D]", D its value
// in defaults.
template <typename Options>
void ExpectOneFlagPerField(const std::string& help, const OptionTable<Options>& table,
                           const std::set<std::string>& skip = {},
                           const Options& defaults = Options()) {
  for (const auto& field : table.fields()) {
    if (skip.count(field.key)) continue;
    SCOPED_TRACE(field.key);
    const std::vector<std::string> entries = FlagEntries(help, "--" + field.FlagName());
    ASSERT_EQ(entries.size(), 1u) << help;
    EXPECT_NE(entries[0].find(field.help), std::string::npos) << entries[0];
    const std::string def = field.FlagDefault(defaults);
    if (field.kind != OptionKind::kBool && !def.empty()) {
      EXPECT_NE(entries[0].find("[default: " + def + "]"), std::string::npos) << entries[0];
    }
  }
}

// The values of json that are not objects, counting those inside nested objects: one per
// table field ("denoiser.iterations" is a leaf of the object "denoiser").
inline size_t LeafCount(const nlohmann::json& json) {
  if (!json.is_object()) return 1;
  size_t count = 0;
  for (const auto& item : json)
    count += LeafCount(item);
  return count;
}

// changed (which differs from Options() in some field) writes JSON that reads back into the
// same JSON; an unknown key and a badly typed value are errors naming context and the key.
template <typename Options>
void ExpectJsonRoundTrip(const OptionTable<Options>& table, const Options& changed) {
  const nlohmann::json json = table.ToJson(changed);
  EXPECT_NE(json, table.ToJson(Options()));
  EXPECT_EQ(LeafCount(json), table.fields().size());
  Options back;
  table.ReadJson(json, "options.json", &back);
  EXPECT_EQ(table.ToJson(back), json);
  Options other;
  EXPECT_EQ(ErrorOf([&] {
              table.ReadJson({{"no_such_key", 1}}, "options.json", &other);
            }),
            "options.json: unknown key 'no_such_key'");
  const std::string key = table.fields().front().key;
  EXPECT_NE(ErrorOf([&] {
              table.ReadJson({{key, nlohmann::json::object()}}, "options.json", &other);
            }).find("options.json: key '" + key + "'"),
            std::string::npos);
}

}  // namespace codedvo::testing
