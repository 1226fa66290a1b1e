// Timestamp association of two trajectories, as TUM RGB-D's associate.py (Sturm et al., IROS
// 2012): every pair (a, b) with |a - (b + offset)| <= max_diff is a candidate; candidates are
// taken nearest first and each timestamp is used at most once (one-to-one). On regularly sampled
// trajectories this equals evo's sync.associate_trajectories (nearest neighbour within max_diff).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "core/option_table.h"

namespace codedvo {

struct AssociationOptions {
  double max_diff_s = 0.02;  // Largest accepted |t_ref - (t_est + offset)|, seconds.
  double offset_s = 0.0;     // Added to the estimate's timestamps, seconds.

  // Throws codedvo::Error for a negative or non-finite max_diff_s or offset_s.
  void Check() const;
  // Both fields, one line each: JSON keys (the field names), help and flags
  // (core/option_table.h).
  static OptionTable<AssociationOptions> Table();
};

// What the association found: counts, and how much of each trajectory's time span it covers.
struct AssociationReport {
  int matched = 0;              // One-to-one pairs.
  int ref_poses = 0;            // Poses in the reference.
  int est_poses = 0;            // Poses in the estimate.
  int ref_unmatched = 0;        // Reference poses without a partner.
  int est_unmatched = 0;        // Estimate poses without a partner.
  double ref_span_s = 0.0;      // Last minus first reference timestamp.
  double est_span_s = 0.0;      // Last minus first estimate timestamp (after the offset).
  double matched_span_s = 0.0;  // Last minus first matched reference timestamp.
  double ref_coverage = 0.0;    // matched_span_s / ref_span_s (1 if ref_span_s is 0 and matched).
  double max_abs_diff_s = 0.0;  // Largest |t_ref - (t_est + offset)| among the pairs.
};

// Pairs (reference index, estimate index), sorted by reference index. Both timestamp lists must
// be strictly increasing. Ties in distance go to the earlier reference, then the earlier estimate
// timestamp (as Python's tuple sort in associate.py).
std::vector<std::pair<int, int>> AssociateTimestamps(const std::vector<double>& ref_s,
                                                     const std::vector<double>& est_s,
                                                     const AssociationOptions& options);

// The report of pairs found by AssociateTimestamps.
AssociationReport ReportAssociation(const std::vector<double>& ref_s,
                                    const std::vector<double>& est_s,
                                    const std::vector<std::pair<int, int>>& pairs,
                                    const AssociationOptions& options);

// One line explaining why no timestamps matched (spans, overlap, likely unit mix-up), naming
// ref_name and est_name.
std::string ExplainNoMatches(const std::vector<double>& ref_s, const std::vector<double>& est_s,
                             const AssociationOptions& options, const std::string& ref_name,
                             const std::string& est_name);

}  // namespace codedvo
