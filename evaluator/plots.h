// Figures for the benchmark: a trajectory plot (top view x-z of ground truth and estimates, plus
// the ATE along time) and a depth grid in the style of the CodedVO paper's Fig. 4 (columns RGB |
// coded | GT | methods..., one row per frame, depth in a colour map with a colour bar in
// metres). Written as 8-bit PNG through core/image_io.h (atomic).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/image.h"
#include "core/option_table.h"

namespace codedvo {

// One estimate, already associated and aligned onto the ground truth (see ComputeAte).
struct TrajectoryPlotSeries {
  std::string label;                 // Legend text.
  Eigen::Matrix3Xd positions_m;      // Aligned positions, world frame.
  std::vector<double> timestamps_s;  // Per position (ATE panel x axis).
  std::vector<double> ate_m;         // Per position (ATE panel y axis).
  double ate_rmse_m = 0.0;           // Shown in the legend and title.
};

struct TrajectoryPlotOptions {
  int width_px = 1600;  // Whole figure: top view on the left, ATE along time on the right.
  int height_px = 700;
  std::string title;  // Prefix of the title; the ATE RMSE of each estimate is appended.
  // Throws unless 400 <= width_px <= 8000 and 300 <= height_px <= 8000.
  void Check() const;
  // Every field, one line each: JSON keys (the field names), help and flags
  // (core/option_table.h).
  static OptionTable<TrajectoryPlotOptions> Table();
};

// Writes the trajectory figure. gt_positions_m may be empty (no ground truth line).
void WriteTrajectoryPlot(const std::filesystem::path& png, const Eigen::Matrix3Xd& gt_positions_m,
                         const std::vector<TrajectoryPlotSeries>& series,
                         const TrajectoryPlotOptions& options);

// One column of the depth grid: images are either display-ready colour/grey values in [0, 1]
// (1 or 3 channels) or metric depth (1 channel, metres; <= 0 or non-finite drawn black).
struct DepthGridColumn {
  std::string title;
  bool is_depth = false;
  std::vector<Image> rows;  // Same count in every column.
};

struct DepthGridOptions {
  int tile_width_px = 320;   // Width of each cell; the height follows the first image's aspect.
  double min_depth_m = 0.0;  // Colour map range (near end), metres.
  double max_depth_m = 6.0;  // Colour map range (far end), metres.
  // Throws for a tile width outside 32..2048 or an empty depth range.
  void Check() const;
  // Every field, one line each: JSON keys (the field names), help and flags
  // (core/option_table.h).
  static OptionTable<DepthGridOptions> Table();
};

// Writes the grid: a header with column titles, the cells, and a colour bar (metres) on the
// right. Near depths are bright (magma colour map). Throws if columns are empty or their row
// counts differ.
void WriteDepthGrid(const std::filesystem::path& png, const std::vector<DepthGridColumn>& columns,
                    const DepthGridOptions& options);

}  // namespace codedvo
