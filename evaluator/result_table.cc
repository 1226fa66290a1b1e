#include "evaluator/result_table.h"

#include <cstdio>
#include <set>
#include <sstream>

#include "core/error.h"
#include "core/json_fields.h"

namespace codedvo {
namespace {

const nlohmann::json* Lookup(const nlohmann::json& stats, const std::string& key) {
  const nlohmann::json* node = &stats;
  std::stringstream parts(key);
  std::string part;
  while (std::getline(parts, part, '.')) {
    if (!node->is_object()) return nullptr;
    const auto it = node->find(part);
    if (it == node->end()) return nullptr;
    node = &*it;
  }
  return node;
}

std::string Cell(const ResultRecord& record, const std::string& key, int digits) {
  const nlohmann::json* value = Lookup(record.stats, key);
  if (!value || !value->is_number()) return "-";
  if (value->is_number_integer()) return std::to_string(value->get<long long>());
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*g", digits, value->get<double>());
  return buffer;
}

std::string EscapeMarkdown(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '|' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}

std::string EscapeLatex(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '\\':
        out += "\\textbackslash{}";
        break;
      case '_':
      case '%':
      case '&':
      case '#':
      case '$':
      case '{':
      case '}':
        out += '\\';
        out += c;
        break;
      case '~':
        out += "\\textasciitilde{}";
        break;
      case '^':
        out += "\\textasciicircum{}";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string EscapeCsv(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

// Known figures first, in the order of the paper's tables; other numeric keys follow
// alphabetically.
std::vector<std::string> DefaultColumns(const std::vector<ResultRecord>& records) {
  const std::vector<std::string> preferred = {"ate_rmse",
                                              "ate_mean",
                                              "ate_median",
                                              "ate_std",
                                              "ate_min",
                                              "ate_max",
                                              "scale",
                                              "rpe_trans_rmse",
                                              "rpe_trans_mean",
                                              "rpe_trans_median",
                                              "rpe_rot_deg_rmse",
                                              "rpe_rot_deg_mean",
                                              "rpe_rot_deg_median",
                                              "delta1",
                                              "delta2",
                                              "delta3",
                                              "abs_rel",
                                              "sq_rel",
                                              "rmse",
                                              "rmse_log",
                                              "l1",
                                              "l1_lt3",
                                              "pairs",
                                              "frames"};
  std::set<std::string> numeric;
  for (const ResultRecord& r : records) {
    for (const auto& [key, value] : r.stats.items()) {
      if (value.is_number()) numeric.insert(key);
    }
  }
  std::vector<std::string> columns;
  for (const std::string& key : preferred) {
    if (numeric.erase(key)) columns.push_back(key);
  }
  columns.insert(columns.end(), numeric.begin(), numeric.end());
  return columns;
}

}  // namespace

ResultRecord ReadResultRecord(const std::filesystem::path& path) {
  const nlohmann::json json = ReadJsonFile(path.string());
  if (!json.is_object() || !json.contains("info") || !json["info"].is_object() ||
      !json.contains("stats") || !json["stats"].is_object()) {
    ThrowFileError(path,
                   "not a run record (expected an object with objects \"info\" and \"stats\")");
  }
  return {path, json["info"], json["stats"]};
}

void TableOptions::Check() const {
  Ensure(significant_digits >= 1 && significant_digits <= 17,
         "table options: significant_digits must be in 1..17, got " +
             std::to_string(significant_digits));
}

OptionTable<TableOptions> TableOptions::Table() {
  using O = TableOptions;
  OptionTable<O> t;
  t.AddEnum(
      "format", [](O& o) -> TableFormat& { return o.format; }, kTableFormatNames,
      "md (Markdown), tex (LaTeX) or csv");
  t.Add("columns", &O::columns,
        "Stats keys to show, in order ('a.b' reaches nested keys; none: every numeric top-level "
        "key)");
  t.Add("significant_digits", &O::significant_digits, "Significant digits per cell", {"digits"});
  return t;
}

std::string RecordLabel(const ResultRecord& record) {
  const auto label = record.info.find("label");
  if (label != record.info.end() && label->is_string() && !label->get<std::string>().empty())
    return label->get<std::string>();
  const auto inputs = record.info.find("inputs");
  if (inputs != record.info.end() && inputs->is_object()) {
    const auto est = inputs->find("est");
    if (est != inputs->end() && est->is_string())
      return std::filesystem::path(est->get<std::string>()).stem().string();
  }
  return record.path.stem().string();
}

std::string FormatResultTable(const std::vector<ResultRecord>& records,
                              const TableOptions& options) {
  options.Check();
  Ensure(!records.empty(), "table: no result records given");
  const std::vector<std::string> columns =
      options.columns.empty() ? DefaultColumns(records) : options.columns;
  Ensure(!columns.empty(), "table: the records have no numeric stats");
  for (const std::string& c : columns) {
    bool found = false;
    for (const ResultRecord& r : records)
      found = found || Lookup(r.stats, c) != nullptr;
    Ensure(found, "table: column '" + c + "' is in no record's stats");
  }
  std::ostringstream out;
  switch (options.format) {
    case TableFormat::kMarkdown: {
      out << "| run |";
      for (const std::string& c : columns)
        out << " " << EscapeMarkdown(c) << " |";
      out << " source |\n|---|";
      for (size_t i = 0; i < columns.size(); ++i)
        out << "---:|";
      out << "---|\n";
      for (const ResultRecord& r : records) {
        out << "| " << EscapeMarkdown(RecordLabel(r)) << " |";
        for (const std::string& c : columns)
          out << " " << Cell(r, c, options.significant_digits) << " |";
        out << " `" << r.path.string() << "` |\n";
      }
      break;
    }
    case TableFormat::kLatex: {
      out << "\\begin{tabular}{l" << std::string(columns.size(), 'r') << "l}\n\\hline\nrun";
      for (const std::string& c : columns)
        out << " & " << EscapeLatex(c);
      out << " & source \\\\\n\\hline\n";
      for (const ResultRecord& r : records) {
        out << EscapeLatex(RecordLabel(r));
        for (const std::string& c : columns)
          out << " & " << Cell(r, c, options.significant_digits);
        out << " & \\texttt{" << EscapeLatex(r.path.string()) << "} \\\\\n";
      }
      out << "\\hline\n\\end{tabular}\n";
      break;
    }
    case TableFormat::kCsv: {
      out << "run";
      for (const std::string& c : columns)
        out << "," << EscapeCsv(c);
      out << ",source\n";
      for (const ResultRecord& r : records) {
        out << EscapeCsv(RecordLabel(r));
        for (const std::string& c : columns) {
          const std::string cell = Cell(r, c, options.significant_digits);
          out << "," << (cell == "-" ? "" : cell);
        }
        out << "," << EscapeCsv(r.path.string()) << "\n";
      }
      break;
    }
  }
  return out.str();
}

}  // namespace codedvo
