// Every evaluator Options::Check names the wrong FIELD and the value, never a CLI flag (the CLI
// adds the flag, apps/flag_names.h; tests/evaluator/cli_test.cc checks that), and the enums'
// name tables parse what they print.
#include <gtest/gtest.h>

#include <cmath>

#include "evaluator/association.h"
#include "evaluator/datasets.h"
#include "evaluator/depth_eval.h"
#include "evaluator/plots.h"
#include "evaluator/result_table.h"
#include "evaluator/trajectory_metrics.h"
#include "tests/option_table_test_util.h"
#include "tests/test_util.h"

namespace codedvo {
namespace {

using testing::ErrorOf;

template <typename Options, typename Change>
std::string CheckError(Change change) {
  Options options;
  change(options);
  return ErrorOf([&] { options.Check(); });
}

TEST(EvaluatorOptions, ChecksNameTheFieldAndValue) {
  EXPECT_EQ(CheckError<AssociationOptions>([](auto& o) { o.max_diff_s = -1; }),
            "association options: max_diff_s must be a finite number of seconds >= 0, got -1");
  EXPECT_EQ(CheckError<AssociationOptions>([](auto& o) { o.offset_s = NAN; }),
            "association options: offset_s must be a finite number of seconds, got nan");
  EXPECT_EQ(CheckError<RpeOptions>([](auto& o) { o.delta = 0; }),
            "rpe options: delta must be positive, got 0");
  EXPECT_EQ(CheckError<RpeOptions>([](auto& o) { o.delta = 1.5; }),
            "rpe options: delta must be a whole number of frames, got 1.5");
  EXPECT_EQ(CheckError<RpeOptions>([](auto& o) { o.rel_tolerance = 2; }),
            "rpe options: rel_tolerance must be in [0, 1), got 2");
  EXPECT_EQ(CheckError<DepthMetricOptions>([](auto& o) { o.max_depth_m = -2; }),
            "depth metrics options: max_depth_m must be positive (metres), got -2");
  EXPECT_EQ(CheckError<DepthEvalOptions>([](auto& o) { o.gt_depth_scale = 0; }),
            "depth eval options: gt_depth_scale must be positive, got 0");
  EXPECT_EQ(CheckError<DepthEvalOptions>([](auto& o) { o.pred_depth_scale = -5; }),
            "depth eval options: pred_depth_scale must be positive, got -5");
  EXPECT_EQ(CheckError<TableOptions>([](auto& o) { o.significant_digits = 30; }),
            "table options: significant_digits must be in 1..17, got 30");
  EXPECT_EQ(CheckError<TrajectoryPlotOptions>([](auto& o) { o.width_px = 10; }),
            "trajectory plot options: width_px must be in 400..8000, got 10");
  EXPECT_EQ(CheckError<TrajectoryPlotOptions>([](auto& o) { o.height_px = 9000; }),
            "trajectory plot options: height_px must be in 300..8000, got 9000");
  EXPECT_EQ(CheckError<DepthGridOptions>([](auto& o) { o.tile_width_px = 8; }),
            "depth grid options: tile_width_px must be in 32..2048, got 8");
  EXPECT_EQ(CheckError<DepthGridOptions>([](auto& o) { o.min_depth_m = 3, o.max_depth_m = 2; }),
            "depth grid options: need 0 <= min_depth_m < max_depth_m, got 3 and 2");
}

TEST(EvaluatorOptions, NoMatchExplanationNamesFields) {
  const std::string what = ExplainNoMatches({1, 2}, {1.5}, AssociationOptions{0.1, 0}, "gt", "est");
  EXPECT_EQ(what,
            "no timestamps of est match gt within max_diff_s 0.1 s (offset_s 0 s): gt spans [1, 2] "
            "s, est spans [1.5, 1.5] s (they overlap, but no pair is close enough: try a larger "
            "max_diff_s or offset_s)");
}

TEST(EvaluatorOptions, EnumTablesRoundTripAndListTheNames) {
  for (const auto& [mode, name] : kAlignmentModeNames) {
    EXPECT_EQ(ParseAlignmentMode(name), mode);
    EXPECT_EQ(AlignmentModeName(mode), name);
  }
  for (const auto& [kind, name] : kDatasetKindNames)
    EXPECT_EQ(DatasetKindName(ParseDatasetKind(name)), name);
  for (const auto& [format, name] : kTableFormatNames)
    EXPECT_EQ(TableFormatName(ParseTableFormat(name)), name);
  EXPECT_EQ(ParseRpeDeltaUnit("s"), RpeDeltaUnit::kSeconds);
  EXPECT_EQ(ErrorOf([] { ParseAlignmentMode("affine"); }),
            "align 'affine' is not one of none, se3, sim3");
  EXPECT_EQ(ErrorOf([] { ParseTableFormat("html"); }), "format 'html' is not one of md, tex, csv");
  EXPECT_EQ(ErrorOf([] { ParseRpeDeltaUnit("m"); }), "delta_unit 'm' is not one of f, s");
  EXPECT_EQ(ErrorOf([] { ParseDatasetKind("nyu"); }),
            "dataset kind 'nyu' is not one of auto, sequence, tum, icl-nuim, codedvo");
}

// Each options struct binds its fields once (Table()): their JSON keys are the run records'
// (flat, the nested association and metrics options included), read back strictly.
TEST(EvaluatorOptions, TablesRoundTripTheirJsonAndNameUnknownKeys) {
  AssociationOptions association;
  association.offset_s = 0.5;
  testing::ExpectJsonRoundTrip(AssociationOptions::Table(), association);
  AteOptions ate;
  ate.align = AlignmentMode::kSim3;
  ate.association.max_diff_s = 0.01;
  testing::ExpectJsonRoundTrip(AteOptions::Table(), ate);
  EXPECT_EQ(AteOptions::Table().ToJson(ate),
            (nlohmann::json{{"align", "sim3"}, {"max_diff_s", 0.01}, {"offset_s", 0.0}}));
  RpeOptions rpe;
  rpe.delta = 2.5;
  rpe.delta_unit = RpeDeltaUnit::kSeconds;
  rpe.all_pairs = true;
  rpe.rel_tolerance = 0.2;
  testing::ExpectJsonRoundTrip(RpeOptions::Table(), rpe);
  EXPECT_EQ(RpeOptions::Table().ToJson(rpe)["delta_unit"], "s");
  DepthMetricOptions metrics;
  metrics.near_limit_m = 2.0;
  testing::ExpectJsonRoundTrip(DepthMetricOptions::Table(), metrics);
  DepthEvalOptions depth;
  depth.metrics.max_depth_m = 10.0;
  depth.pred_depth_scale = 5000.0;
  testing::ExpectJsonRoundTrip(DepthEvalOptions::Table(), depth);
  EXPECT_EQ(DepthEvalOptions::Table().ToJson(depth)["max_depth_m"], 10.0);
  TableOptions table;
  table.format = TableFormat::kLatex;
  table.columns = {"ate_rmse", "association.matched"};
  testing::ExpectJsonRoundTrip(TableOptions::Table(), table);
  TrajectoryPlotOptions plot;
  plot.title = "livingroom";
  testing::ExpectJsonRoundTrip(TrajectoryPlotOptions::Table(), plot);
  DepthGridOptions grid;
  grid.tile_width_px = 128;
  testing::ExpectJsonRoundTrip(DepthGridOptions::Table(), grid);
  // A bad enum name is an error naming the key.
  EXPECT_EQ(ErrorOf([&] {
              RpeOptions::Table().ReadJson({{"delta_unit", "m"}}, "r.json", &rpe);
            }),
            "r.json: key 'delta_unit': delta_unit 'm' is not one of f, s");
}

}  // namespace
}  // namespace codedvo
