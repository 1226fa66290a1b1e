// codedvo plot trajectory | depth: the benchmark's figures (evaluator/plots.h). Each writes a
// PNG and its run record beside it (same stem, .json).
#include <algorithm>
#include <cstdio>
#include <map>
#include <memory>

#include <CLI/CLI.hpp>

#include "apps/commands.h"
#include "apps/eval_inputs.h"
#include "apps/flag_names.h"
#include "apps/option_flags.h"
#include "core/atomic_file.h"
#include "core/depth_io.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/run_record.h"
#include "core/srgb.h"
#include "evaluator/datasets.h"
#include "evaluator/plots.h"
#include "evaluator/trajectory_metrics.h"

namespace codedvo::apps {
namespace fs = std::filesystem;
namespace {

struct TrajectoryPlotFlags {
  fs::path gt, out;
  std::vector<fs::path> est;
  std::vector<std::string> labels;
  bool icl_nuim = false;
  // One flag per table field (apps/option_flags.h).
  std::unique_ptr<OptionFlags<AteOptions>> ate;
  std::unique_ptr<OptionFlags<TrajectoryPlotOptions>> plot;
};

void RunTrajectoryPlot(const TrajectoryPlotFlags& flags, const CommandContext& context) {
  if (!flags.labels.empty() && flags.labels.size() != flags.est.size()) {
    throw UsageError("--label: give one label per --est (" + std::to_string(flags.est.size()) +
                     "), got " + std::to_string(flags.labels.size()));
  }
  AteOptions options;
  flags.ate->Apply(&options);
  options.Check();
  TrajectoryPlotOptions plot;
  flags.plot->Apply(&plot);
  plot.Check();
  const Trajectory gt = LoadGroundTruth(flags.gt, flags.icl_nuim);
  Eigen::Matrix3Xd gt_positions(3, static_cast<int>(gt.size()));
  for (size_t i = 0; i < gt.size(); ++i)
    gt_positions.col(static_cast<int>(i)) = gt.poses[i].translation_m;
  std::vector<TrajectoryPlotSeries> series;
  RunRecord record;
  record.stage = "plot trajectory";
  record.inputs = {{"gt", flags.gt.string()}, {"est", nlohmann::json::array()}};
  record.options = AteOptions::Table().ToJson(options);
  record.options.update(TrajectoryPlotOptions::Table().ToJson(plot));
  record.options["icl_nuim"] = flags.icl_nuim;
  record.outputs = {flags.out.string()};
  for (size_t i = 0; i < flags.est.size(); ++i) {
    const Trajectory est = LoadEstimate(flags.est[i]);
    const AteResult ate = ComputeAte(gt, est, options);
    TrajectoryPlotSeries s;
    s.label = flags.labels.empty() ? flags.est[i].stem().string() : flags.labels[i];
    s.positions_m = ate.est_aligned_positions_m;
    s.timestamps_s = ate.timestamps_s;
    s.ate_m = ate.errors_m;
    s.ate_rmse_m = ate.stats.rmse;
    record.inputs["est"].push_back(flags.est[i].string());
    record.stats["estimates"].push_back(
        {{"label", s.label}, {"ate_rmse", ate.stats.rmse}, {"pairs", ate.association.matched}});
    series.push_back(std::move(s));
  }
  AtomicFileSet outputs;  // The figure and its record together.
  outputs.Write(flags.out, [&](const fs::path& temp) {
    WriteTrajectoryPlot(temp, gt_positions, series, plot);
  });
  outputs.Write(RecordPathFor(flags.out),
                [&](const fs::path& temp) { WriteRunRecord(temp, context.command_line, record); });
  outputs.Commit();
  std::printf("wrote %s\n", flags.out.string().c_str());
}

struct DepthPlotFlags {
  fs::path gt, rgb, coded, out;
  std::vector<std::string> preds;  // LABEL=PATH
  std::vector<std::string> stems;
  double depth_scale = 5000.0;
  double pred_depth_scale = 0.0;                        // 0: same as depth_scale.
  std::unique_ptr<OptionFlags<DepthGridOptions>> grid;  // One flag per DepthGridOptions field.
};

// The file for stem in a folder (any of the extensions), or the path itself if it is a file.
fs::path FileForStem(const fs::path& dir_or_file, const std::string& stem,
                     const std::string& what) {
  if (fs::is_regular_file(dir_or_file)) return dir_or_file;
  if (!fs::is_directory(dir_or_file))
    ThrowFileError(dir_or_file, what + ": no such file or folder");
  for (const char* ext : {".png", ".exr", ".npy", ".jpg"}) {
    const fs::path candidate = dir_or_file / (stem + ext);
    if (fs::is_regular_file(candidate)) return candidate;
  }
  ThrowFileError(dir_or_file, what + ": no file for frame " + stem);
}

// Colour for display: PNG values as stored (sRGB), float files are linear and get encoded.
Image DisplayImage(const fs::path& path) {
  ImageFileInfo info;
  Image image = ReadImage(path, &info);
  if (info.floating_point) {
    for (float& v : image.pixels)
      v = LinearToSrgb(std::clamp(v, 0.0f, 1.0f));
  }
  if (image.channels == 2 || image.channels > 3) {
    Image rgb(image.width, image.height, 3);
    for (int y = 0; y < image.height; ++y)
      for (int x = 0; x < image.width; ++x)
        for (int c = 0; c < 3; ++c)
          rgb.At(x, y, c) = image.At(x, y, std::min(c, image.channels - 1));
    return rgb;
  }
  return image;
}

// --pred's LABEL=PATH specs as (label, path).
std::vector<std::pair<std::string, fs::path>> ParsePreds(const std::vector<std::string>& specs) {
  std::vector<std::pair<std::string, fs::path>> preds;
  for (const std::string& spec : specs) {
    const size_t eq = spec.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size()) {
      throw UsageError("--pred: expected LABEL=PATH, got '" + spec + "'");
    }
    preds.emplace_back(spec.substr(0, eq), spec.substr(eq + 1));
  }
  return preds;
}

// The frames of a depth plot: the rows' stems, the ground truth's scale, and the frame files
// when --gt is a dataset folder.
struct DepthPlotFrames {
  struct Files {
    fs::path rgb, depth, coded;
  };
  fs::path gt;
  std::map<std::string, Files> dataset;  // Empty unless --gt is a dataset folder.
  std::vector<std::string> stems;
  double gt_scale = 0.0;

  // The dataset's files of stem; throws naming the dataset if it has no such frame.
  const Files& Frame(const std::string& stem) const {
    const auto it = dataset.find(stem);
    if (it == dataset.end()) ThrowFileError(gt, "dataset has no frame " + stem);
    return it->second;
  }
};

DepthPlotFrames ResolveDepthPlotFrames(const DepthPlotFlags& flags) {
  DepthPlotFrames frames;
  frames.gt = flags.gt;
  frames.gt_scale = flags.depth_scale;
  frames.stems = flags.stems;
  const fs::path& gt = flags.gt;
  if (fs::is_directory(gt) &&
      (fs::is_directory(gt / "depth") || fs::is_regular_file(gt / "associations.txt"))) {
    const EvalDataset dataset = OpenEvalDataset(gt, DatasetKind::kAuto);
    frames.gt_scale = dataset.listing.depth_scale;
    for (size_t i = 0; i < dataset.listing.frames.size(); ++i) {
      const RgbdFrameFiles& f = dataset.listing.frames[i];
      frames.dataset[f.stem] = {f.rgb, f.depth, dataset.coded[i]};
    }
    if (frames.stems.empty()) frames.stems.push_back(dataset.listing.frames.front().stem);
  }
  if (frames.stems.empty())
    frames.stems.push_back(fs::is_regular_file(gt) ? gt.stem().string() : "000000");
  return frames;
}

// The grid's columns: RGB and coded (where given or in the dataset), GT, one per prediction.
std::vector<DepthGridColumn> DepthPlotColumns(
    const DepthPlotFlags& flags, const DepthPlotFrames& frames,
    const std::vector<std::pair<std::string, fs::path>>& preds) {
  const double pred_scale = flags.pred_depth_scale > 0 ? flags.pred_depth_scale : frames.gt_scale;
  const bool dataset = !frames.dataset.empty();
  std::vector<DepthGridColumn> columns;
  auto add_column = [&](const std::string& title, bool is_depth, auto file_of) {
    DepthGridColumn column;
    column.title = title;
    column.is_depth = is_depth;
    for (const std::string& stem : frames.stems)
      column.rows.push_back(file_of(stem));
    columns.push_back(std::move(column));
  };
  if (!flags.rgb.empty() || dataset) {
    add_column("RGB", false, [&](const std::string& stem) {
      return DisplayImage(flags.rgb.empty() ? frames.Frame(stem).rgb
                                            : FileForStem(flags.rgb, stem, "--rgb"));
    });
  }
  if (!flags.coded.empty() || (dataset && !frames.Frame(frames.stems[0]).coded.empty())) {
    add_column("coded", false, [&](const std::string& stem) {
      return DisplayImage(flags.coded.empty() ? frames.Frame(stem).coded
                                              : FileForStem(flags.coded, stem, "--coded"));
    });
  }
  add_column("GT", true, [&](const std::string& stem) {
    return ReadDepth(dataset ? frames.Frame(stem).depth : FileForStem(flags.gt, stem, "--gt"),
                     frames.gt_scale);
  });
  for (const auto& pred : preds) {
    // Plain references: lambdas cannot capture structured bindings before C++20 (clang says so).
    const auto& label = pred.first;
    const auto& path = pred.second;
    add_column(label, true, [&](const std::string& stem) {
      return ReadDepth(FileForStem(path, stem, "--pred " + label), pred_scale);
    });
  }
  return columns;
}

void RunDepthPlot(const DepthPlotFlags& flags, const CommandContext& context) {
  DepthGridOptions grid;
  flags.grid->Apply(&grid);
  grid.Check();
  Ensure(flags.depth_scale > 0, "--depth-scale must be positive");
  const std::vector<std::pair<std::string, fs::path>> preds = ParsePreds(flags.preds);
  const DepthPlotFrames frames = ResolveDepthPlotFrames(flags);
  const std::vector<DepthGridColumn> columns = DepthPlotColumns(flags, frames, preds);
  AtomicFileSet outputs;  // The figure and its record together.
  outputs.Write(flags.out, [&](const fs::path& temp) { WriteDepthGrid(temp, columns, grid); });
  RunRecord record;
  record.stage = "plot depth";
  record.inputs = {{"gt", flags.gt.string()}, {"preds", flags.preds}};
  record.options = DepthGridOptions::Table().ToJson(grid);
  record.options["stems"] = frames.stems;
  record.outputs = {flags.out.string()};
  record.stats["rows"] = static_cast<int>(frames.stems.size());
  record.stats["columns"] = static_cast<int>(columns.size());
  outputs.Write(RecordPathFor(flags.out),
                [&](const fs::path& temp) { WriteRunRecord(temp, context.command_line, record); });
  outputs.Commit();
  std::printf("wrote %s\n", flags.out.string().c_str());
}

void AddTrajectoryPlotCommand(CLI::App* plot, const CommandContext& context) {
  auto traj = std::make_shared<TrajectoryPlotFlags>();
  CLI::App* t = plot->add_subcommand(
      "trajectory", "Top view (x-z, metres) of ground truth and estimates, and ATE along time");
  t->add_option("--gt", traj->gt, "Ground truth: TUM file or dataset folder")->required();
  t->add_option("--est", traj->est, "Estimated trajectory (TUM); repeat for several")->required();
  t->add_option("--label", traj->labels, "Legend label per --est (default: file stem)");
  t->add_option("--out", traj->out, "Output PNG (run record beside it, .json)")->required();
  traj->ate = std::make_unique<OptionFlags<AteOptions>>(t, AteOptions::Table());
  t->add_flag("--icl-nuim", traj->icl_nuim, "Reflect ICL-NUIM ground truth (T' = S T S)");
  traj->plot =
      std::make_unique<OptionFlags<TrajectoryPlotOptions>>(t, TrajectoryPlotOptions::Table());
  FieldFlags fields = traj->ate->Fields();
  const FieldFlags plot_fields = traj->plot->Fields();
  fields.insert(fields.end(), plot_fields.begin(), plot_fields.end());
  t->callback(NamingFlags(fields, [traj, &context] { RunTrajectoryPlot(*traj, context); }));
}

void AddDepthPlotCommand(CLI::App* plot, const CommandContext& context) {
  auto depth = std::make_shared<DepthPlotFlags>();
  CLI::App* d = plot->add_subcommand(
      "depth", "Grid RGB | coded | GT | methods... (CodedVO Fig. 4 style), colour bar in metres");
  d->add_option("--gt", depth->gt, "Ground-truth depth: file, folder, or dataset folder")
      ->required();
  d->add_option("--rgb", depth->rgb, "RGB image file or folder (default: the dataset's)");
  d->add_option("--coded", depth->coded, "Coded image file or folder (default: the dataset's)");
  d->add_option("--pred", depth->preds, "LABEL=PATH: predicted depth file or folder; repeat");
  d->add_option("--stem", depth->stems,
                "Frame stems, one row each (default: the first frame / the --gt file's stem)");
  d->add_option("--out", depth->out, "Output PNG (run record beside it, .json)")->required();
  d->add_option("--depth-scale", depth->depth_scale,
                "PNG code values per metre of the ground truth (a dataset folder brings its "
                "own)")
      ->capture_default_str();
  d->add_option("--pred-depth-scale", depth->pred_depth_scale,
                "PNG code values per metre of predictions (0: as the ground truth)")
      ->capture_default_str();
  depth->grid = std::make_unique<OptionFlags<DepthGridOptions>>(d, DepthGridOptions::Table());
  d->callback(
      NamingFlags(depth->grid->Fields(), [depth, &context] { RunDepthPlot(*depth, context); }));
}

}  // namespace

void AddPlotCommand(CLI::App& app, const CommandContext& context) {
  CLI::App* plot = app.add_subcommand("plot", "Figures: trajectory top view + ATE, depth grid");
  plot->require_subcommand(1);
  AddTrajectoryPlotCommand(plot, context);
  AddDepthPlotCommand(plot, context);
}

}  // namespace codedvo::apps
