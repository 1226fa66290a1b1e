// Trajectory errors with evo's semantics (Grupp, github.com/MichaelGrupp/evo, core/metrics.py):
// - ATE (evo_ape, translation part): e_i = |q_i - (s R p_i + t)| for associated reference
//   positions q_i and estimate positions p_i, after the Umeyama alignment (evaluator/alignment.h).
// - RPE (evo_rpe): E_ij = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j) for pose pairs (i, j) a fixed number of
//   frames or seconds apart; translation error |trans(E_ij)| in metres, rotation error the angle
//   of rot(E_ij) in degrees.
// Statistics as numpy: rmse = sqrt(mean(e^2)), mean, median (mean of the two middle values for
// an even count), population std (divide by n), min, max, sse.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "core/enum_names.h"
#include "core/trajectory.h"
#include "evaluator/alignment.h"
#include "evaluator/association.h"

namespace codedvo {

struct ErrorStats {
  int count = 0;
  double rmse = 0, mean = 0, median = 0, std = 0, min = 0, max = 0, sse = 0;
};

// Statistics of errors (numpy semantics, see the file comment); errors must be non-empty.
ErrorStats ComputeErrorStats(std::vector<double> errors);

// {"<prefix>rmse": ..., "<prefix>mean": ..., ...} (count excluded).
nlohmann::json ErrorStatsJson(const ErrorStats& stats, const std::string& prefix);

struct AteOptions {
  AlignmentMode align = AlignmentMode::kSe3;  // Alignment of the estimate onto the reference.
  AssociationOptions association;             // Timestamp matching.
  // Throws naming the association option that is out of range.
  void Check() const { association.Check(); }
  // Every field, one line each: JSON keys (align and the association's fields, flat), help and
  // flags (core/option_table.h).
  static OptionTable<AteOptions> Table();
};

struct AteResult {
  AssociationReport association;
  std::vector<std::pair<int, int>> pairs;    // (reference index, estimate index).
  Similarity3 alignment;                     // Applied to the estimate (identity for kNone).
  ErrorStats stats;                          // Metres.
  std::vector<double> errors_m;              // Per pair.
  std::vector<double> timestamps_s;          // Reference timestamp per pair.
  Eigen::Matrix3Xd ref_positions_m;          // Per pair.
  Eigen::Matrix3Xd est_aligned_positions_m;  // Per pair, after the alignment.
};

// Associates, aligns and scores. Throws codedvo::Error naming both files when no timestamps
// match (ExplainNoMatches) or the alignment is degenerate.
AteResult ComputeAte(const Trajectory& ref, const Trajectory& est, const AteOptions& options);

// How RPE pose pairs are chosen (on the associated reference poses, as evo).
enum class RpeDeltaUnit { kFrames, kSeconds };

// The units' names (RpeOptions.delta_unit; flags and run records): f frames, s seconds.
inline constexpr EnumEntry<RpeDeltaUnit> kRpeDeltaUnitNames[] = {{RpeDeltaUnit::kFrames, "f"},
                                                                 {RpeDeltaUnit::kSeconds, "s"}};

// Name <-> value through kRpeDeltaUnitNames; throws "delta_unit 'x' is not one of f, s".
inline RpeDeltaUnit ParseRpeDeltaUnit(const std::string& name) {
  return ParseEnum(kRpeDeltaUnitNames, name, "delta_unit");
}

struct RpeOptions {
  AlignmentMode align = AlignmentMode::kNone;  // evo_rpe default: none (only sim3 changes RPE).
  AssociationOptions association;              // Timestamp matching.
  double delta = 1.0;                          // Pair distance, in delta_unit.
  RpeDeltaUnit delta_unit = RpeDeltaUnit::kFrames;
  // false: consecutive pairs (0, d), (d, 2d), ... as evo's default; true: every (i, i + d).
  bool all_pairs = false;
  // Seconds mode: a partner j of i is the associated pose nearest to t_i + delta, accepted if
  // within delta * rel_tolerance (evo's rel_tol for metre deltas).
  double rel_tolerance = 0.1;
  // Throws naming the option that is out of range (delta must be a positive integer for frames).
  void Check() const;
  // Every field, one line each: JSON keys (the field names, the association's flat), help and
  // flags (core/option_table.h).
  static OptionTable<RpeOptions> Table();
};

struct RpeResult {
  AssociationReport association;
  std::vector<std::pair<int, int>> pose_pairs;  // Indices into the associated pair list.
  ErrorStats translation_m;
  ErrorStats rotation_deg;
  std::vector<double> translation_errors_m;
  std::vector<double> rotation_errors_deg;
};

// Associates, optionally aligns, and scores relative pose errors. Throws when nothing matches or
// the delta yields no pose pairs.
RpeResult ComputeRpe(const Trajectory& ref, const Trajectory& est, const RpeOptions& options);

// {"pairs", "matched", "ref_poses", ... } of a report, for JSON output and run records.
nlohmann::json AssociationJson(const AssociationReport& report);

}  // namespace codedvo
