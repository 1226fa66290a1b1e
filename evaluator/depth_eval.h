// Scoring a set of predicted depth maps against ground truth: pairs files by stem, reads them
// (core/depth_io.h: EXR float metres, 16-bit PNG / depth_scale, .npy metres), averages the
// per-frame metrics of evaluator/depth_metrics.h over frames and pools the depth bins of
// evaluator/depth_bins.h.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "evaluator/depth_bins.h"
#include "evaluator/depth_metrics.h"

namespace codedvo {

struct DepthFilePair {
  std::string stem;  // Shared file stem, e.g. "000042".
  std::filesystem::path gt;
  std::filesystem::path pred;
};

// Depth files (.exr, .png, .npy) in a folder by stem, sorted; a plain file gives itself. A stem
// held as both .exr and .png (a renderer depth/ folder: metres and x 5000) gives the EXR, the
// exact one. Throws naming the folder when it is missing or holds no depth file (two files of
// one stem otherwise fail when paired).
std::vector<std::filesystem::path> ListDepthFiles(const std::filesystem::path& dir_or_file);

// How many stems of folder dir ListDepthFiles takes as EXR over a PNG twin (0 for a file).
int CountExrPngTwins(const std::filesystem::path& dir);

// Pairs gt and pred files by stem. Two plain files are paired whatever their stems. Throws
// naming the stem and folder for a prediction without ground truth or ground truth without a
// prediction.
std::vector<DepthFilePair> PairDepthFiles(const std::filesystem::path& gt,
                                          const std::filesystem::path& pred);

// As PairDepthFiles, with the ground truth given as a file list (e.g. a dataset's depth frames);
// gt_name names it in errors.
std::vector<DepthFilePair> PairDepthFileList(const std::vector<std::filesystem::path>& gt_files,
                                             const std::string& gt_name,
                                             const std::filesystem::path& pred);

struct DepthEvalOptions {
  DepthMetricOptions metrics;        // Valid range and l1_lt3 limit.
  double gt_depth_scale = 1000.0;    // PNG code values per metre of the ground truth.
  double pred_depth_scale = 1000.0;  // PNG code values per metre of the prediction.
  int threads = 0;                   // Frames read in parallel (0: all cores).
  // Edges of the ground-truth depth ranges scored on their own (depth_bins.h); empty: none.
  std::vector<double> bin_edges_m = kDefaultDepthBinEdgesM;
  // Throws naming the option that is out of range.
  void Check() const;
  // Every field but threads (the figures do not depend on it), one line each: JSON keys (the
  // metrics' flat), help and flags (core/option_table.h).
  static OptionTable<DepthEvalOptions> Table();
};

struct DepthFrameResult {
  DepthFilePair files;
  DepthMetrics metrics;
};

struct DepthEvalResult {
  std::vector<DepthFrameResult> frames;  // In stem order.
  DepthMetrics mean;                     // Per-frame metrics averaged over frames.
  DepthMetrics pooled;                   // Every valid pixel of every frame pooled.
  int frames_without_valid_pixels = 0;   // Frames left out of the mean.
  DepthBinSums bins;                     // Pooled over frames, by options.bin_edges_m.
};

// Reads and scores every pair. Throws naming the files on a read error or size mismatch, and
// when no frame has a valid pixel.
DepthEvalResult EvaluateDepth(const std::vector<DepthFilePair>& pairs,
                              const DepthEvalOptions& options);

// "stem,valid_pixels,delta1,...,l1_lt3\n" then one row per frame (shortest round-trip numbers,
// empty cell for NaN).
std::string DepthPerFrameCsv(const DepthEvalResult& result);

}  // namespace codedvo
