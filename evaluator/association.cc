#include "evaluator/association.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <tuple>

#include "core/error.h"

namespace codedvo {

void AssociationOptions::Check() const {
  Ensure(std::isfinite(max_diff_s) && max_diff_s >= 0,
         "association options: max_diff_s must be a finite number of seconds >= 0, got " +
             NumberText(max_diff_s));
  Ensure(std::isfinite(offset_s),
         "association options: offset_s must be a finite number of seconds, got " +
             NumberText(offset_s));
}

OptionTable<AssociationOptions> AssociationOptions::Table() {
  using O = AssociationOptions;
  OptionTable<O> t;
  t.Add("max_diff_s", &O::max_diff_s, "Largest timestamp difference of an associated pair, seconds",
        {"max-diff"});
  t.Add("offset_s", &O::offset_s, "Time offset added to the estimate's timestamps, seconds",
        {"offset"});
  return t;
}

std::vector<std::pair<int, int>> AssociateTimestamps(const std::vector<double>& ref_s,
                                                     const std::vector<double>& est_s,
                                                     const AssociationOptions& options) {
  options.Check();
  // Candidates within max_diff, found with a sliding window (both lists are increasing).
  std::vector<std::tuple<double, int, int>> candidates;
  size_t lo = 0;
  for (size_t a = 0; a < ref_s.size(); ++a) {
    while (lo < est_s.size() && est_s[lo] + options.offset_s < ref_s[a] - options.max_diff_s)
      ++lo;
    for (size_t b = lo; b < est_s.size(); ++b) {
      const double diff = std::fabs(ref_s[a] - (est_s[b] + options.offset_s));
      if (est_s[b] + options.offset_s > ref_s[a] + options.max_diff_s) break;
      if (diff <= options.max_diff_s) candidates.emplace_back(diff, int(a), int(b));
    }
  }
  std::sort(candidates.begin(), candidates.end());
  std::vector<char> ref_used(ref_s.size(), 0), est_used(est_s.size(), 0);
  std::vector<std::pair<int, int>> pairs;
  for (const auto& [diff, a, b] : candidates) {
    if (ref_used[a] || est_used[b]) continue;
    ref_used[a] = est_used[b] = 1;
    pairs.emplace_back(a, b);
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

AssociationReport ReportAssociation(const std::vector<double>& ref_s,
                                    const std::vector<double>& est_s,
                                    const std::vector<std::pair<int, int>>& pairs,
                                    const AssociationOptions& options) {
  AssociationReport report;
  report.matched = static_cast<int>(pairs.size());
  report.ref_poses = static_cast<int>(ref_s.size());
  report.est_poses = static_cast<int>(est_s.size());
  report.ref_unmatched = report.ref_poses - report.matched;
  report.est_unmatched = report.est_poses - report.matched;
  if (!ref_s.empty()) report.ref_span_s = ref_s.back() - ref_s.front();
  if (!est_s.empty()) report.est_span_s = est_s.back() - est_s.front();
  if (!pairs.empty()) {
    report.matched_span_s = ref_s[pairs.back().first] - ref_s[pairs.front().first];
    report.ref_coverage = report.ref_span_s > 0 ? report.matched_span_s / report.ref_span_s : 1.0;
    for (const auto& [a, b] : pairs) {
      report.max_abs_diff_s =
          std::max(report.max_abs_diff_s, std::fabs(ref_s[a] - (est_s[b] + options.offset_s)));
    }
  }
  return report;
}

std::string ExplainNoMatches(const std::vector<double>& ref_s, const std::vector<double>& est_s,
                             const AssociationOptions& options, const std::string& ref_name,
                             const std::string& est_name) {
  std::ostringstream out;
  out.precision(15);
  out << "no timestamps of " << est_name << " match " << ref_name << " within max_diff_s "
      << options.max_diff_s << " s (offset_s " << options.offset_s << " s): ";
  if (ref_s.empty() || est_s.empty()) {
    out << (ref_s.empty() ? ref_name : est_name) << " has no poses";
    return out.str();
  }
  const double est_first = est_s.front() + options.offset_s;
  const double est_last = est_s.back() + options.offset_s;
  out << ref_name << " spans [" << ref_s.front() << ", " << ref_s.back() << "] s, " << est_name
      << " spans [" << est_first << ", " << est_last << "] s";
  if (est_last < ref_s.front() || est_first > ref_s.back()) {
    out << " (the spans do not overlap";
    const double ratio = std::fabs(est_first) / std::max(1e-300, std::fabs(ref_s.front()));
    if (ratio > 1e6 || ratio < 1e-6) out << "; the files may use different time units";
    out << ")";
  } else {
    out << " (they overlap, but no pair is close enough: try a larger max_diff_s or offset_s)";
  }
  return out.str();
}

}  // namespace codedvo
