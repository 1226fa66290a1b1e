// libFuzzer target: TUM trajectories (core/trajectory.h) and their association
// (evaluator/association.h). The input is the reference text, optionally followed by a NUL byte
// and the estimate's text; both are parsed and, if valid, associated and reported.
#include <string>

#include "core/trajectory.h"
#include "evaluator/association.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const size_t split = text.find('\0');
  const std::string ref_text = text.substr(0, split);
  const std::string est_text = split == std::string::npos ? ref_text : text.substr(split + 1);
  codedvo::fuzz::AcceptOrReject([&] {
    const codedvo::Trajectory ref = codedvo::ParseTumTrajectory(ref_text, "ref.txt");
    const codedvo::Trajectory est = codedvo::ParseTumTrajectory(est_text, "est.txt");
    const std::vector<double> ref_s = ref.Timestamps();
    const std::vector<double> est_s = est.Timestamps();
    const codedvo::AssociationOptions options;
    const auto pairs = codedvo::AssociateTimestamps(ref_s, est_s, options);
    for (const auto& [r, e] : pairs)
      if (r < 0 || e < 0 || r >= static_cast<int>(ref_s.size()) ||
          e >= static_cast<int>(est_s.size()))
        __builtin_trap();
    codedvo::ReportAssociation(ref_s, est_s, pairs, options);
    if (pairs.empty()) codedvo::ExplainNoMatches(ref_s, est_s, options, "ref.txt", "est.txt");
    const std::string formatted = codedvo::FormatTumTrajectory(ref);
    if (codedvo::ParseTumTrajectory(formatted, "again.txt").size() != ref.size()) __builtin_trap();
  });
  return 0;
}
