#include "evaluator/trajectory_metrics.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/error.h"

namespace codedvo {
namespace {

struct Associated {
  std::vector<std::pair<int, int>> pairs;
  AssociationReport report;
};

Associated Associate(const Trajectory& ref, const Trajectory& est,
                     const AssociationOptions& options) {
  const std::vector<double> ref_s = ref.Timestamps();
  const std::vector<double> est_s = est.Timestamps();
  Associated out;
  out.pairs = AssociateTimestamps(ref_s, est_s, options);
  if (out.pairs.empty()) {
    throw Error(ExplainNoMatches(ref_s, est_s, options, ref.source.empty() ? "GT" : ref.source,
                                 est.source.empty() ? "EST" : est.source));
  }
  out.report = ReportAssociation(ref_s, est_s, out.pairs, options);
  return out;
}

Similarity3 Align(const Eigen::Matrix3Xd& est, const Eigen::Matrix3Xd& ref, AlignmentMode mode) {
  if (mode == AlignmentMode::kNone) return Similarity3{};
  return UmeyamaAlignment(est, ref, mode == AlignmentMode::kSim3);
}

// evo's trajectory.align: scale the positions, then left-multiply by SE(3)(R, t).
Eigen::Isometry3d ApplyToPose(const Similarity3& sim, const Eigen::Isometry3d& pose) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = sim.rotation * pose.linear();
  out.translation() = sim.Apply(pose.translation());
  return out;
}

double RotationAngleRad(const Eigen::Matrix3d& r) {
  const Eigen::Quaterniond q(r);
  return 2.0 * std::atan2(q.vec().norm(), std::fabs(q.w()));
}

}  // namespace

ErrorStats ComputeErrorStats(std::vector<double> errors) {
  Ensure(!errors.empty(), "error statistics of an empty set");
  ErrorStats s;
  s.count = static_cast<int>(errors.size());
  const double n = static_cast<double>(errors.size());
  double sum = 0, sse = 0;
  for (double e : errors) {
    sum += e;
    sse += e * e;
  }
  s.sse = sse;
  s.mean = sum / n;
  s.rmse = std::sqrt(sse / n);
  double var = 0;
  for (double e : errors)
    var += (e - s.mean) * (e - s.mean);
  s.std = std::sqrt(var / n);
  std::sort(errors.begin(), errors.end());
  s.min = errors.front();
  s.max = errors.back();
  const size_t mid = errors.size() / 2;
  s.median = errors.size() % 2 ? errors[mid] : 0.5 * (errors[mid - 1] + errors[mid]);
  return s;
}

nlohmann::json ErrorStatsJson(const ErrorStats& s, const std::string& prefix) {
  return {{prefix + "rmse", s.rmse}, {prefix + "mean", s.mean}, {prefix + "median", s.median},
          {prefix + "std", s.std},   {prefix + "min", s.min},   {prefix + "max", s.max},
          {prefix + "sse", s.sse}};
}

nlohmann::json AssociationJson(const AssociationReport& r) {
  return {{"pairs", r.matched},
          {"ref_poses", r.ref_poses},
          {"est_poses", r.est_poses},
          {"ref_unmatched", r.ref_unmatched},
          {"est_unmatched", r.est_unmatched},
          {"ref_span_s", r.ref_span_s},
          {"est_span_s", r.est_span_s},
          {"matched_span_s", r.matched_span_s},
          {"ref_coverage", r.ref_coverage},
          {"max_abs_time_diff_s", r.max_abs_diff_s}};
}

AteResult ComputeAte(const Trajectory& ref, const Trajectory& est, const AteOptions& options) {
  options.Check();
  const Associated assoc = Associate(ref, est, options.association);
  AteResult result;
  result.association = assoc.report;
  result.pairs = assoc.pairs;
  const int n = static_cast<int>(assoc.pairs.size());
  Eigen::Matrix3Xd ref_p(3, n), est_p(3, n);
  for (int i = 0; i < n; ++i) {
    ref_p.col(i) = ref.poses[assoc.pairs[i].first].translation_m;
    est_p.col(i) = est.poses[assoc.pairs[i].second].translation_m;
    result.timestamps_s.push_back(ref.poses[assoc.pairs[i].first].timestamp_s);
  }
  result.alignment = Align(est_p, ref_p, options.align);
  result.est_aligned_positions_m.resize(3, n);
  for (int i = 0; i < n; ++i) {
    result.est_aligned_positions_m.col(i) = result.alignment.Apply(est_p.col(i));
    result.errors_m.push_back((ref_p.col(i) - result.est_aligned_positions_m.col(i)).norm());
  }
  result.ref_positions_m = ref_p;
  result.stats = ComputeErrorStats(result.errors_m);
  return result;
}

namespace {
constexpr char kAlignHelp[] =
    "Alignment of the estimate onto the reference: se3 (evo -a), sim3 (evo -as) or none";
}  // namespace

OptionTable<AteOptions> AteOptions::Table() {
  using O = AteOptions;
  OptionTable<O> t;
  t.AddEnum(
      "align", [](O& o) -> AlignmentMode& { return o.align; }, kAlignmentModeNames, kAlignHelp);
  t.Include(AssociationOptions::Table(), [](O& o) -> AssociationOptions& { return o.association; });
  return t;
}

OptionTable<RpeOptions> RpeOptions::Table() {
  using O = RpeOptions;
  OptionTable<O> t;
  t.AddEnum(
      "align", [](O& o) -> AlignmentMode& { return o.align; }, kAlignmentModeNames, kAlignHelp);
  t.Include(AssociationOptions::Table(), [](O& o) -> AssociationOptions& { return o.association; });
  t.Add("delta", &O::delta, "Pose pair distance, in delta_unit (frames: a whole number)");
  t.AddEnum(
      "delta_unit", [](O& o) -> RpeDeltaUnit& { return o.delta_unit; }, kRpeDeltaUnitNames,
      "Unit of delta: f frames (evo), s seconds");
  t.Add("all_pairs", &O::all_pairs,
        "Use every pair (i, i+delta) instead of consecutive pairs (evo --all_pairs)");
  t.Add("rel_tolerance", &O::rel_tolerance,
        "Seconds deltas: accept a partner within delta x this of t_i + delta (evo's rel_tol)");
  return t;
}

void RpeOptions::Check() const {
  association.Check();
  Ensure(std::isfinite(delta) && delta > 0,
         "rpe options: delta must be positive, got " + NumberText(delta));
  if (delta_unit == RpeDeltaUnit::kFrames) {
    Ensure(delta == std::floor(delta),
           "rpe options: delta must be a whole number of frames, got " + NumberText(delta));
  }
  Ensure(rel_tolerance >= 0 && rel_tolerance < 1,
         "rpe options: rel_tolerance must be in [0, 1), got " + NumberText(rel_tolerance));
}

namespace {

std::vector<std::pair<int, int>> FramePairs(int n, int delta, bool all_pairs) {
  std::vector<std::pair<int, int>> pairs;
  if (all_pairs) {
    for (int i = 0; i + delta < n; ++i)
      pairs.emplace_back(i, i + delta);
  } else {
    for (int i = 0; i + delta < n; i += delta)
      pairs.emplace_back(i, i + delta);
  }
  return pairs;
}

std::vector<std::pair<int, int>> SecondPairs(const std::vector<double>& t, double delta,
                                             double tolerance, bool all_pairs) {
  std::vector<std::pair<int, int>> pairs;
  const int n = static_cast<int>(t.size());
  int i = 0;
  while (i < n) {
    const double target = t[i] + delta;
    const auto it = std::lower_bound(t.begin() + i + 1, t.end(), target);
    int j = -1;
    double best = tolerance;
    for (auto c : {it - 1, it}) {
      if (c <= t.begin() + i || c >= t.end()) continue;
      const double diff = std::fabs(*c - target);
      if (diff <= best) {
        best = diff;
        j = static_cast<int>(c - t.begin());
        if (diff == 0) break;
      }
    }
    if (j >= 0) pairs.emplace_back(i, j);
    if (all_pairs || j < 0) {
      ++i;
    } else {
      i = j;
    }
  }
  return pairs;
}

}  // namespace

RpeResult ComputeRpe(const Trajectory& ref, const Trajectory& est, const RpeOptions& options) {
  options.Check();
  const Associated assoc = Associate(ref, est, options.association);
  RpeResult result;
  result.association = assoc.report;
  const int n = static_cast<int>(assoc.pairs.size());
  std::vector<Eigen::Isometry3d> q(n), p(n);
  std::vector<double> t(n);
  Eigen::Matrix3Xd ref_p(3, n), est_p(3, n);
  for (int i = 0; i < n; ++i) {
    q[i] = ref.poses[assoc.pairs[i].first].WorldFromCam();
    p[i] = est.poses[assoc.pairs[i].second].WorldFromCam();
    t[i] = ref.poses[assoc.pairs[i].first].timestamp_s;
    ref_p.col(i) = q[i].translation();
    est_p.col(i) = p[i].translation();
  }
  if (options.align != AlignmentMode::kNone) {
    const Similarity3 sim = Align(est_p, ref_p, options.align);
    for (auto& pose : p)
      pose = ApplyToPose(sim, pose);
  }
  result.pose_pairs =
      options.delta_unit == RpeDeltaUnit::kFrames
          ? FramePairs(n, static_cast<int>(options.delta), options.all_pairs)
          : SecondPairs(t, options.delta, options.delta * options.rel_tolerance, options.all_pairs);
  if (result.pose_pairs.empty()) {
    throw Error("rpe: delta " + NumberText(options.delta) +
                (options.delta_unit == RpeDeltaUnit::kFrames ? " frames" : " s") +
                " yields no pose pairs among " + std::to_string(n) +
                " associated poses; try a smaller delta");
  }
  for (const auto& [i, j] : result.pose_pairs) {
    const Eigen::Isometry3d e = (q[i].inverse() * q[j]).inverse() * (p[i].inverse() * p[j]);
    result.translation_errors_m.push_back(e.translation().norm());
    result.rotation_errors_deg.push_back(RotationAngleRad(e.linear()) * 180.0 / M_PI);
  }
  result.translation_m = ComputeErrorStats(result.translation_errors_m);
  result.rotation_deg = ComputeErrorStats(result.rotation_errors_deg);
  return result;
}

}  // namespace codedvo
