// The benchmark's tables; see tables.h.
#include "apps/pipeline/tables.h"

#include <cmath>
#include <cstdio>
#include <optional>

#include "apps/pipeline/track_stages.h"

namespace codedvo::apps {
namespace {

// One figure of a table: where it is in a score record's stats and how it is shown.
struct Metric {
  std::string key;  // "ate_rmse_m", "depth.delta1", ...
  std::string md;   // Header text, Markdown / CSV.
  std::string tex;  // Header text, LaTeX.
  bool higher_is_better = false;
};

struct TableSpec {
  std::string number;  // "I", "II", "III".
  std::string title;
  std::vector<std::string> methods;  // Rows.
  std::vector<Metric> metrics;       // Per dataset.
  bool ate = false;                  // Table III: a mean column and the paper's column.
};

// A method's row labels (track_stages.h's, which name the nets of net_stages.h); a method of no
// plan is shown by its name.
TrackMethod NamesOf(const std::string& method) {
  for (const TrackMethod& m : TrackMethods())
    if (m.name == method) return m;
  return {method, method, method, false, ""};
}

// The paper's own figures (Shah et al., RA-L 2024): the abstract's 0.08 m average ATE on
// ICL-NUIM for CodedVO, and 0.05 m for ORB-SLAM2 with ground-truth depth. Shown only in Table
// III's "paper (reported)" column; never used in a claim.
std::string PaperReported(const std::string& method) {
  if (method == "coded_ldw") return "0.08 (ICL-NUIM mean)";
  if (method == "rgbd_gt") return "0.05 (ORB-SLAM2, ICL-NUIM)";
  return "-";
}

// The tables; Table III gets the ORB-SLAM2 peer's column per sequence where the peer ran
// (peer: a score record holds "orbslam2").
std::vector<TableSpec> Tables(bool peer) {
  std::vector<TableSpec> tables = {
      {"I",
       "Depth from all-in-focus and coded images (L_dw)",
       {"aif_ldw", "coded_ldw"},
       {{"depth.delta1", "δ1 ↑", "$\\delta_1\\uparrow$", true},
        {"depth.abs_rel", "AbsRel ↓", "AbsRel$\\downarrow$"},
        {"depth.rmse", "RMSE (m) ↓", "RMSE (m)$\\downarrow$"}},
       false},
      {"II",
       "L1 against L_dw on coded images",
       {"coded_l1", "coded_ldw"},
       {{"depth.l1", "l1 (m) ↓", "$l_1$ (m)$\\downarrow$"},
        {"depth.l1_lt3", "l1 < 3 m (m) ↓", "$l_1 < 3$ m (m)$\\downarrow$"},
        {"depth.delta1", "δ1 ↑", "$\\delta_1\\uparrow$", true}},
       false},
      {"III",
       "ATE RMSE (m) of our RGB-D odometry",
       {"rgbd_gt", "aif_ldw", "coded_l1", "coded_ldw"},
       {{"ate_rmse_m", "ours", "ours"}},
       true}};
  if (peer) tables.back().metrics.push_back({"orbslam2.ate_rmse_m", "ORB-SLAM2", "ORB-SLAM2"});
  return tables;
}

std::string DatasetName(const std::string& dataset) {
  const std::string prefix = "test_";
  return dataset.rfind(prefix, 0) == 0 ? dataset.substr(prefix.size()) : dataset;
}

const ScoreCell* FindCell(const TableInput& in, const std::string& dataset,
                          const std::string& method) {
  for (const ScoreCell& c : in.cells)
    if (c.dataset == dataset && c.method == method) return &c;
  return nullptr;
}

// The number at key ("a.b") in stats, if it is there and finite.
std::optional<double> ValueAt(const nlohmann::json& stats, const std::string& key) {
  const nlohmann::json* node = &stats;
  size_t start = 0;
  while (true) {
    const size_t dot = key.find('.', start);
    const std::string part = key.substr(start, dot == std::string::npos ? dot : dot - start);
    if (!node->is_object() || !node->contains(part)) return std::nullopt;
    node = &(*node)[part];
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  if (!node->is_number()) return std::nullopt;
  const double v = node->get<double>();
  return std::isfinite(v) ? std::optional<double>(v) : std::nullopt;
}

std::optional<double> CellValue(const TableInput& in, const std::string& dataset,
                                const std::string& method, const std::string& key) {
  const ScoreCell* c = FindCell(in, dataset, method);
  return c ? ValueAt(c->stats, key) : std::nullopt;
}

// The mean over the datasets, if every one has the value.
std::optional<double> MeanOverDatasets(const TableInput& in, const std::string& method,
                                       const std::string& key) {
  if (in.datasets.empty()) return std::nullopt;
  double sum = 0.0;
  for (const std::string& d : in.datasets) {
    const std::optional<double> v = CellValue(in, d, method, key);
    if (!v) return std::nullopt;
    sum += *v;
  }
  return sum / in.datasets.size();
}

std::string Number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4f", v);
  return text;
}

std::string EscapeTex(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '_' || c == '%' || c == '&' || c == '#') out += '\\';
    out += c;
  }
  return out;
}

std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text)
    out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string Title(const TableSpec& t, const TableInput& in) {
  std::string title = "Table " + t.number + ": " + t.title;
  if (t.ate && t.metrics.size() > 1)
    title += " and of the ORB-SLAM2 peer (a check column; self-trained vocabulary)";
  if (t.ate) title += ", median of " + std::to_string(in.trials) + " trial(s)";
  return title;
}

// One cell: its number (if present and finite) and the record it links to (none for a mean).
struct Cell {
  std::optional<double> value;
  std::string record;
};

// A row's cells: one per dataset and metric, then Table III's mean over the datasets.
std::vector<Cell> RowCells(const TableSpec& t, const TableInput& in, const std::string& method) {
  std::vector<Cell> cells;
  for (const std::string& d : in.datasets)
    for (const Metric& m : t.metrics) {
      const ScoreCell* c = FindCell(in, d, method);
      const std::optional<double> v = c ? ValueAt(c->stats, m.key) : std::nullopt;
      cells.push_back({v, v ? c->record : ""});
    }
  if (t.ate) cells.push_back({MeanOverDatasets(in, method, t.metrics[0].key), ""});
  return cells;
}

void AppendMarkdown(const TableSpec& t, const TableInput& in, std::string* md) {
  *md += "## " + Title(t, in) + "\n\n| method |";
  std::string rule = "| --- |";
  for (const std::string& d : in.datasets)
    for (const Metric& m : t.metrics) {
      *md += " " + DatasetName(d) + (t.metrics.size() == 1 && t.ate ? "" : " " + m.md) + " |";
      rule += " ---: |";
    }
  if (t.ate) {
    *md += " mean | paper (reported) |";
    rule += " ---: | ---: |";
  }
  *md += "\n" + rule + "\n";
  for (const std::string& method : t.methods) {
    *md += "| " + NamesOf(method).label + " |";
    for (const Cell& c : RowCells(t, in, method))
      *md += !c.value           ? " - |"
             : c.record.empty() ? " " + Number(*c.value) + " |"
                                : " [" + Number(*c.value) + "](" + c.record + ") |";
    if (t.ate) *md += " " + PaperReported(method) + " |";
    *md += "\n";
  }
  *md += "\n";
}

void AppendLatex(const TableSpec& t, const TableInput& in, std::string* tex) {
  const size_t columns = in.datasets.size() * t.metrics.size() + (t.ate ? 2 : 0);
  *tex += "\\begin{table}[t]\n\\centering\n\\caption{" + EscapeTex(Title(t, in)) +
          "}\n\\begin{tabular}{l" + std::string(columns, 'r') + "}\n\\hline\nmethod";
  for (const std::string& d : in.datasets)
    for (const Metric& m : t.metrics)
      *tex +=
          " & " + EscapeTex(DatasetName(d)) + (t.metrics.size() == 1 && t.ate ? "" : " " + m.tex);
  if (t.ate) *tex += " & mean & paper (reported)";
  *tex += " \\\\\n\\hline\n";
  for (const std::string& method : t.methods) {
    *tex += NamesOf(method).tex;
    for (const Cell& c : RowCells(t, in, method))
      *tex += !c.value           ? " & -"
              : c.record.empty() ? " & " + Number(*c.value)
                                 : " & \\href{" + c.record + "}{" + Number(*c.value) + "}";
    if (t.ate) *tex += " & " + EscapeTex(PaperReported(method));
    *tex += " \\\\\n";
  }
  *tex += "\\hline\n\\end{tabular}\n\\end{table}\n\n";
}

void AppendCsv(const TableSpec& t, const TableInput& in, std::string* csv) {
  for (const std::string& method : t.methods)
    for (const std::string& d : in.datasets)
      for (const Metric& m : t.metrics) {
        const ScoreCell* c = FindCell(in, d, method);
        const std::optional<double> v = c ? ValueAt(c->stats, m.key) : std::nullopt;
        *csv += t.number + "," + method + "," + CsvField(DatasetName(d)) + "," + m.key + "," +
                (v ? Number(*v) : std::string()) + "," + (c ? CsvField(c->record) : "") + "\n";
      }
}

// How a claim compares this run's two figures a and b.
enum class Comparison {
  kGreater,  // a > b.
  kLess,     // a < b.
  kWithin2,  // a <= 2 b.
};

// "<text>: <a> vs <b>: holds" (or "does not hold"); "cannot be judged" without both figures.
std::string Claim(const std::string& text, std::optional<double> a, std::optional<double> b,
                  Comparison comparison, const std::string& a_name, const std::string& b_name) {
  std::string line = text + ": ";
  if (!a || !b) return line + "cannot be judged (a figure is missing)";
  bool holds = false;
  std::string scale;
  switch (comparison) {
    case Comparison::kGreater:
      holds = *a > *b;
      break;
    case Comparison::kLess:
      holds = *a < *b;
      break;
    case Comparison::kWithin2:
      holds = *a <= 2.0 * *b;
      scale = "2 x ";
      break;
  }
  line += a_name + " " + Number(*a) + " vs " + scale + b_name + " " + Number(*b) + ": ";
  return line + (holds ? "holds" : "does not hold");
}

std::string Claims(const TableInput& in) {
  const auto mean = [&](const std::string& method, const std::string& key) {
    return MeanOverDatasets(in, method, key);
  };
  std::string text =
      "Claims of the paper, from this run's numbers (means over the test sequences):\n";
  text += "1. " +
          Claim("coded input beats AiF input in delta1", mean("coded_ldw", "depth.delta1"),
                mean("aif_ldw", "depth.delta1"), Comparison::kGreater, "coded", "AiF") +
          "\n";
  text +=
      "2. " +
      Claim("L_dw beats L1 for depth under 3 m (l1 < 3 m, m)", mean("coded_ldw", "depth.l1_lt3"),
            mean("coded_l1", "depth.l1_lt3"), Comparison::kLess, "L_dw", "L1") +
      "\n";
  text += "3. " +
          Claim("ATE with coded depth is within 2x of ATE with ground-truth depth (m)",
                mean("coded_ldw", "ate_rmse_m"), mean("rgbd_gt", "ate_rmse_m"),
                Comparison::kWithin2, "coded L_dw", "ground truth") +
          "\n";
  return text;
}

}  // namespace

TablesText FormatTables(const TableInput& input) {
  TablesText out;
  out.markdown =
      "# CodedVO benchmark: this run's tables\n\nEach number links to its score record. "
      "The paper's own figures appear only under \"paper (reported)\"; its Tables I "
      "and II score other datasets and are not repeated here.\n\n";
  out.latex = "% CodedVO benchmark: this run's tables (\\usepackage{hyperref} for the links).\n\n";
  out.csv = "table,method,dataset,metric,value,record\n";
  bool peer = false;
  for (const ScoreCell& c : input.cells)
    peer = peer || (c.stats.is_object() && c.stats.contains("orbslam2"));
  for (const TableSpec& t : Tables(peer)) {
    AppendMarkdown(t, input, &out.markdown);
    AppendLatex(t, input, &out.latex);
    AppendCsv(t, input, &out.csv);
  }
  out.claims = Claims(input);
  out.markdown += "## Claims\n\n" + out.claims;
  return out;
}

}  // namespace codedvo::apps
