// Result tables from run records ({info, stats} JSON, core/run_record.h): one row per record,
// one column per statistic, and a source column naming the record file of the row so that every
// cell can be traced back to the JSON it came from.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/enum_names.h"
#include "core/option_table.h"

namespace codedvo {

struct ResultRecord {
  std::filesystem::path path;  // The JSON file.
  nlohmann::json info;         // Object.
  nlohmann::json stats;        // Object.
};

// Reads a record; throws naming the file if it is not JSON or lacks object "info" / "stats".
ResultRecord ReadResultRecord(const std::filesystem::path& path);

enum class TableFormat { kMarkdown, kLatex, kCsv };

// The formats' names (TableOptions.format; flags and run records).
inline constexpr EnumEntry<TableFormat> kTableFormatNames[] = {
    {TableFormat::kMarkdown, "md"}, {TableFormat::kLatex, "tex"}, {TableFormat::kCsv, "csv"}};

// Name <-> value through kTableFormatNames; throws "format 'x' is not one of md, tex, csv".
inline TableFormat ParseTableFormat(const std::string& name) {
  return ParseEnum(kTableFormatNames, name, "format");
}
inline std::string TableFormatName(TableFormat format) {
  return EnumName(kTableFormatNames, format);
}

struct TableOptions {
  TableFormat format = TableFormat::kMarkdown;
  // Stats keys to show, in order ("a.b" reaches into nested objects). Empty: every numeric
  // top-level stats key, in order of first appearance over the records.
  std::vector<std::string> columns;
  int significant_digits = 4;  // printf %.*g digits per cell.
  // Throws for digits outside 1..17.
  void Check() const;
  // Every field, one line each: JSON keys (the field names), help and flags
  // (core/option_table.h).
  static OptionTable<TableOptions> Table();
};

// The row label of a record: info.label, else the stem of info.inputs.est, else the record
// file's stem.
std::string RecordLabel(const ResultRecord& record);

// The table text. A missing or non-numeric cell is "-". Markdown and LaTeX escape their special
// characters; CSV quotes fields with commas or quotes. Throws when records is empty or a named
// column is in no record.
std::string FormatResultTable(const std::vector<ResultRecord>& records,
                              const TableOptions& options);

}  // namespace codedvo
