#include "evaluator/depth_eval.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <set>

#include "core/depth_io.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/parallel.h"

namespace codedvo {
namespace {

bool IsDepthExtension(const std::string& ext) {
  return ext == ".exr" || ext == ".png" || ext == ".npy";
}

// The depth files of a folder (not hidden), sorted.
std::vector<std::filesystem::path> DepthFilesIn(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_regular_file() || name.empty() || name[0] == '.') continue;
    if (IsDepthExtension(LowerExtension(entry.path()))) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// The stems that files hold both as .exr and as .png.
std::set<std::string> ExrPngTwinStems(const std::vector<std::filesystem::path>& files) {
  std::set<std::string> exr, twins;
  for (const auto& p : files)
    if (LowerExtension(p) == ".exr") exr.insert(p.stem().string());
  for (const auto& p : files)
    if (LowerExtension(p) == ".png" && exr.count(p.stem().string()))
      twins.insert(p.stem().string());
  return twins;
}

std::map<std::string, std::filesystem::path> ByStem(const std::vector<std::filesystem::path>& files,
                                                    const std::filesystem::path& dir) {
  std::map<std::string, std::filesystem::path> by_stem;
  for (const auto& path : files) {
    const std::string stem = path.stem().string();
    auto [it, inserted] = by_stem.emplace(stem, path);
    if (!inserted) {
      ThrowFileError(dir, "two depth files share the stem '" + stem + "' (" +
                              it->second.filename().string() + ", " + path.filename().string() +
                              ")");
    }
  }
  return by_stem;
}

std::string Format(double v) {
  if (!std::isfinite(v)) return "";
  char buffer[64];
  const auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof(buffer), v);
  return std::string(buffer, ptr);
}

}  // namespace

void DepthEvalOptions::Check() const {
  metrics.Check();
  if (!bin_edges_m.empty()) CheckDepthBinEdges(bin_edges_m, "depth eval options: bin_edges_m");
  Ensure(std::isfinite(gt_depth_scale) && gt_depth_scale > 0,
         "depth eval options: gt_depth_scale must be positive, got " + NumberText(gt_depth_scale));
  Ensure(
      std::isfinite(pred_depth_scale) && pred_depth_scale > 0,
      "depth eval options: pred_depth_scale must be positive, got " + NumberText(pred_depth_scale));
}

OptionTable<DepthEvalOptions> DepthEvalOptions::Table() {
  using O = DepthEvalOptions;
  OptionTable<O> t;
  t.Include(DepthMetricOptions::Table(), [](O& o) -> DepthMetricOptions& { return o.metrics; });
  t.Add("gt_depth_scale", &O::gt_depth_scale, "PNG code values per metre of the ground truth",
        {"depth-scale"});
  t.Add("pred_depth_scale", &O::pred_depth_scale, "PNG code values per metre of the prediction");
  t.Add("bin_edges_m", &O::bin_edges_m,
        "Edges of the ground-truth depth bins scored on their own, metres");
  return t;
}

std::vector<std::filesystem::path> ListDepthFiles(const std::filesystem::path& dir_or_file) {
  if (std::filesystem::is_regular_file(dir_or_file)) {
    if (!IsDepthExtension(LowerExtension(dir_or_file))) {
      ThrowFileError(dir_or_file, "not a depth file (expected .exr, .png or .npy)");
    }
    return {dir_or_file};
  }
  if (!std::filesystem::is_directory(dir_or_file)) {
    ThrowFileError(dir_or_file, "no such depth file or folder");
  }
  std::vector<std::filesystem::path> files = DepthFilesIn(dir_or_file);
  if (files.empty()) ThrowFileError(dir_or_file, "folder holds no .exr, .png or .npy depth file");
  // A renderer depth/ folder holds each frame twice, metres in EXR and x 5000 in PNG: the EXR.
  const std::set<std::string> twins = ExrPngTwinStems(files);
  files.erase(std::remove_if(files.begin(), files.end(),
                             [&](const std::filesystem::path& p) {
                               return LowerExtension(p) == ".png" && twins.count(p.stem().string());
                             }),
              files.end());
  return files;
}

int CountExrPngTwins(const std::filesystem::path& dir) {
  if (!std::filesystem::is_directory(dir)) return 0;
  return static_cast<int>(ExrPngTwinStems(DepthFilesIn(dir)).size());
}

std::vector<DepthFilePair> PairDepthFiles(const std::filesystem::path& gt,
                                          const std::filesystem::path& pred) {
  const bool gt_file = std::filesystem::is_regular_file(gt);
  const bool pred_file = std::filesystem::is_regular_file(pred);
  if (gt_file && pred_file) {
    ListDepthFiles(gt);
    ListDepthFiles(pred);
    return {{pred.stem().string(), gt, pred}};
  }
  return PairDepthFileList(ListDepthFiles(gt), gt.string(), pred);
}

std::vector<DepthFilePair> PairDepthFileList(const std::vector<std::filesystem::path>& gt_files,
                                             const std::string& gt_name,
                                             const std::filesystem::path& pred) {
  const auto gt_by_stem = ByStem(gt_files, gt_name);
  const auto pred_by_stem = ByStem(ListDepthFiles(pred), pred);
  std::vector<DepthFilePair> pairs;
  for (const auto& [stem, pred_path] : pred_by_stem) {
    const auto it = gt_by_stem.find(stem);
    if (it == gt_by_stem.end()) {
      ThrowFileError(pred_path,
                     "prediction has no ground truth with stem '" + stem + "' in " + gt_name);
    }
    pairs.push_back({stem, it->second, pred_path});
  }
  int missing = 0;
  std::string first_missing;
  for (const auto& [stem, gt_path] : gt_by_stem) {
    if (pred_by_stem.count(stem)) continue;
    if (!missing++) first_missing = gt_path.string();
  }
  if (missing) {
    ThrowFileError(first_missing, "ground truth has no prediction in " + pred.string() + " (" +
                                      std::to_string(missing) + " of " +
                                      std::to_string(gt_by_stem.size()) + " frames missing)");
  }
  return pairs;
}

DepthEvalResult EvaluateDepth(const std::vector<DepthFilePair>& pairs,
                              const DepthEvalOptions& options) {
  options.Check();
  Ensure(!pairs.empty(), "depth evaluation: no frame pairs");
  DepthEvalResult result;
  result.frames.resize(pairs.size());
  std::vector<DepthSums> sums(pairs.size());
  const DepthBinSums no_pixels =
      options.bin_edges_m.empty() ? DepthBinSums() : DepthBinSums(options.bin_edges_m);
  std::vector<DepthBinSums> bins(pairs.size(), no_pixels);
  ParallelFor(static_cast<int>(pairs.size()), options.threads, [&](int i, int) {
    const DepthFilePair& pair = pairs[i];
    const Image gt = ReadDepth(pair.gt, options.gt_depth_scale);
    const Image pred = ReadDepth(pair.pred, options.pred_depth_scale);
    const std::string context = pair.pred.string() + " vs " + pair.gt.string();
    sums[i] = AccumulateDepth(gt, pred, options.metrics, context);
    if (bins[i].BinCount() > 0) AccumulateDepthBins(gt, pred, options.metrics, context, &bins[i]);
    result.frames[i] = {pair, MetricsFromSums(sums[i])};
  });
  DepthSums pooled;
  result.bins = no_pixels;
  std::vector<DepthMetrics> per_frame;
  for (size_t i = 0; i < pairs.size(); ++i) {
    pooled.Add(sums[i]);
    result.bins.Add(bins[i]);
    per_frame.push_back(result.frames[i].metrics);
    result.frames_without_valid_pixels += sums[i].valid == 0;
  }
  if (pooled.valid == 0) {
    throw Error(pairs.front().gt.parent_path().string() +
                ": no valid pixels in any frame (need finite 0 < gt <= " +
                Format(options.metrics.max_depth_m) + " m and finite prediction > 0)");
  }
  result.mean = MeanOverFrames(per_frame);
  result.pooled = MetricsFromSums(pooled);
  return result;
}

std::string DepthPerFrameCsv(const DepthEvalResult& result) {
  std::string csv = "stem,valid_pixels";
  for (const std::string& name : DepthMetricNames())
    csv += "," + name;
  csv += "\n";
  for (const DepthFrameResult& f : result.frames) {
    const DepthMetrics& m = f.metrics;
    csv += f.files.stem + "," + std::to_string(m.valid_pixels);
    for (double v :
         {m.delta1, m.delta2, m.delta3, m.abs_rel, m.sq_rel, m.rmse, m.rmse_log, m.l1, m.l1_lt3})
      csv += "," + Format(v);
    csv += "\n";
  }
  return csv;
}

}  // namespace codedvo
