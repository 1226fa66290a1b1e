// Names of enum values. Each enum has ONE table of {value, "name"} pairs next to its declaration;
// its Parse / Name functions, its JSON spelling and the CLI's allowed values (CLI11's IsMember)
// all come from that table, so a new value is added in one place.
//
//   inline constexpr EnumEntry<BorderMode> kBorderModeNames[] = {
//       {BorderMode::kZero, "zero"}, {BorderMode::kReflect, "reflect"}};
//   ParseEnum(kBorderModeNames, "reflect", "border")  // BorderMode::kReflect
//   ParseEnum(kBorderModeNames, "wrap", "border")     // throws "border 'wrap' is not one of
//                                                     //   zero, reflect"
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace codedvo {

// One value of Enum and its name (lower case, '-' between words, as typed on the command line).
template <typename Enum>
struct EnumEntry {
  Enum value;
  const char* name;
};

// Throws codedvo::Error("<what> '<text>' is not one of <names, comma-separated>").
[[noreturn]] void ThrowNotOneOf(const std::string& what, const std::string& text,
                                const std::vector<std::string>& names);

// The names of table, in table order (e.g. for CLI::IsMember).
template <typename Enum, size_t N>
std::vector<std::string> EnumNames(const EnumEntry<Enum> (&table)[N]) {
  std::vector<std::string> names;
  names.reserve(N);
  for (const EnumEntry<Enum>& entry : table)
    names.push_back(entry.name);
  return names;
}

// The value named text (exact match); throws codedvo::Error naming what (the option field) and
// listing the names otherwise.
template <typename Enum, size_t N>
Enum ParseEnum(const EnumEntry<Enum> (&table)[N], const std::string& text,
               const std::string& what) {
  for (const EnumEntry<Enum>& entry : table) {
    if (text == entry.name) return entry.value;
  }
  ThrowNotOneOf(what, text, EnumNames(table));
}

// The name of value; throws codedvo::Error if the table lacks it (a table missing a value).
template <typename Enum, size_t N>
std::string EnumName(const EnumEntry<Enum> (&table)[N], Enum value) {
  for (const EnumEntry<Enum>& entry : table) {
    if (entry.value == value) return entry.name;
  }
  ThrowNotOneOf("enum value", std::to_string(static_cast<long long>(value)), EnumNames(table));
}

}  // namespace codedvo
