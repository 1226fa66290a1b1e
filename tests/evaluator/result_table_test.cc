// Result tables: golden Markdown / LaTeX / CSV text from two records, with the source column.
#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "core/error.h"
#include "evaluator/result_table.h"
#include "tests/core/test_dir.h"

namespace codedvo {
namespace {

std::vector<ResultRecord> Records() {
  ResultRecord a{"results/orb_kt0.json",
                 {{"label", "ORB-SLAM2"}, {"inputs", {{"est", "orb.txt"}}}},
                 {{"ate_rmse", 0.0123456}, {"pairs", 880}, {"scale", 1.0}, {"note", "x"}}};
  ResultRecord b{"results/ours_kt0.json",
                 {{"inputs", {{"est", "traj/coded_vo.txt"}}}},
                 {{"ate_rmse", 0.00871}, {"pairs", 881}, {"ate_max", 0.02}}};
  return {a, b};
}

TEST(ResultTable, MarkdownGolden) {
  EXPECT_EQ(FormatResultTable(Records(), {}),
            "| run | ate_rmse | ate_max | scale | pairs | source |\n"
            "|---|---:|---:|---:|---:|---|\n"
            "| ORB-SLAM2 | 0.01235 | - | 1 | 880 | `results/orb_kt0.json` |\n"
            "| coded_vo | 0.00871 | 0.02 | - | 881 | `results/ours_kt0.json` |\n");
}

TEST(ResultTable, LatexGolden) {
  TableOptions options;
  options.format = TableFormat::kLatex;
  options.columns = {"ate_rmse", "pairs"};
  options.significant_digits = 3;
  EXPECT_EQ(FormatResultTable(Records(), options),
            "\\begin{tabular}{lrrl}\n\\hline\n"
            "run & ate\\_rmse & pairs & source \\\\\n\\hline\n"
            "ORB-SLAM2 & 0.0123 & 880 & \\texttt{results/orb\\_kt0.json} \\\\\n"
            "coded\\_vo & 0.00871 & 881 & \\texttt{results/ours\\_kt0.json} \\\\\n"
            "\\hline\n\\end{tabular}\n");
}

TEST(ResultTable, CsvGoldenAndErrors) {
  TableOptions options;
  options.format = TableFormat::kCsv;
  options.columns = {"ate_max", "ate_rmse"};
  EXPECT_EQ(FormatResultTable(Records(), options),
            "run,ate_max,ate_rmse,source\n"
            "ORB-SLAM2,,0.01235,results/orb_kt0.json\n"
            "coded_vo,0.02,0.00871,results/ours_kt0.json\n");
  options.columns = {"nope"};
  EXPECT_THROW(FormatResultTable(Records(), options), Error);
  EXPECT_THROW(ParseTableFormat("html"), Error);
  testing::TempDir dir;
  WriteTextFileAtomically(dir / "bad.json", "{\"info\": {}}");
  try {
    ReadResultRecord(dir / "bad.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json: not a run record"), std::string::npos);
  }
}

}  // namespace
}  // namespace codedvo
