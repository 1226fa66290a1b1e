// The benchmark's figures; see figures.h.
#include "apps/pipeline/figures.h"

#include <algorithm>
#include <numeric>

#include <nlohmann/json.hpp>

#include "apps/pipeline/net_stages.h"
#include "core/atomic_file.h"
#include "core/depth_io.h"
#include "core/image_io.h"
#include "core/sequence_folder.h"
#include "core/trajectory.h"
#include "evaluator/datasets.h"
#include "evaluator/plots.h"
#include "evaluator/trajectory_metrics.h"
#include "optics/psf_bank.h"
#include "optics/psf_bank_io.h"

namespace codedvo::apps {
namespace {

namespace fs = std::filesystem;

// The trial whose ATE is the median of the score record's (the lower middle one for an even
// count), aligned as it was scored.
TrajectoryPlotSeries MedianTrial(const Trajectory& gt, const SequencePlan& test,
                                 const TrackMethod& method, const StageCache& cache,
                                 Eigen::Matrix3Xd* gt_m) {
  const fs::path record = cache.RecordPath(ScoreStageName(test, method));
  const std::vector<double> ate =
      nlohmann::json::parse(ReadTextFile(record)).at("stats").at("ate_rmse_m_trials");
  std::vector<int> trials(ate.size());
  std::iota(trials.begin(), trials.end(), 1);
  std::stable_sort(trials.begin(), trials.end(),
                   [&](int a, int b) { return ate[a - 1] < ate[b - 1]; });
  std::string alignment;
  const AteResult r = ScoreTrial(
      gt, ReadTumTrajectory(TrialTrajectory(test, method, trials[(trials.size() - 1) / 2])),
      &alignment);
  if (gt_m->cols() < r.ref_positions_m.cols()) *gt_m = r.ref_positions_m;
  TrajectoryPlotSeries s;
  s.label = method.label;
  s.positions_m = r.est_aligned_positions_m;
  s.timestamps_s = r.timestamps_s;
  s.ate_m = r.errors_m;
  s.ate_rmse_m = r.stats.rmse;
  return s;
}

void TrajectoryFigure(const SequencePlan& test, const StageCache& cache, const fs::path& png) {
  const Trajectory gt = ReadDatasetGroundTruth(OpenEvalDataset(test.folder, SequenceKind(test)));
  Eigen::Matrix3Xd gt_m;
  std::vector<TrajectoryPlotSeries> series;
  for (const TrackMethod& m : TrackMethods())
    series.push_back(MedianTrial(gt, test, m, cache, &gt_m));
  TrajectoryPlotOptions options;
  options.title = test.name;
  WriteTrajectoryPlot(png, gt_m, series, options);
}

// Three frames: the first, the middle and the last.
std::vector<size_t> GridFrames(size_t count) {
  std::vector<size_t> frames = {0, count / 2, count - 1};
  frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  return frames;
}

void DepthFigure(const SequencePlan& test, const std::string& coded_folder, const fs::path& png) {
  const EvalDataset d = OpenEvalDataset(test.folder, SequenceKind(test), coded_folder);
  const SequenceFolder folder{test.folder};
  std::vector<DepthGridColumn> columns = {
      {"RGB", false, {}}, {"coded", false, {}}, {"GT", true, {}}};
  for (const NetPlan& net : PaperNets())
    columns.push_back({net.label, true, {}});
  for (size_t i : GridFrames(d.listing.frames.size())) {
    const RgbdFrameFiles& f = d.listing.frames[i];
    columns[0].rows.push_back(ReadImage(f.rgb));
    columns[1].rows.push_back(ReadImage(d.coded[i]));
    columns[2].rows.push_back(ReadDepth(f.depth, d.listing.depth_scale));
    for (size_t n = 0; n < PaperNets().size(); ++n)
      columns[3 + n].rows.push_back(
          ReadDepth(folder.PredDepthFolder(PaperNets()[n].name) / (f.stem + ".exr"), 1.0));
  }
  int width = 0, height = 0;
  ReadImageSize(d.listing.frames.front().rgb, &width, &height);
  DepthGridOptions options;
  options.tile_width_px = std::clamp(width, 32, 320);  // The frames' own size, up to 320 px.
  WriteDepthGrid(png, columns, options);
}

}  // namespace

std::vector<fs::path> WriteFigures(const PipelineRun& run, const std::vector<SequencePlan>& tests,
                                   const std::string& coded_folder, const optics::PsfBank& bank,
                                   const StageCache& cache) {
  const fs::path dir = run.out / "figures";
  std::vector<fs::path> written;
  for (const SequencePlan& test : tests) {
    const fs::path trajectory = dir / ("trajectory_" + test.name + ".png");
    TrajectoryFigure(test, cache, trajectory);
    const fs::path depth = dir / ("depth_" + test.name + ".png");
    DepthFigure(test, coded_folder, depth);
    written.push_back(fs::relative(trajectory, run.out));
    written.push_back(fs::relative(depth, run.out));
  }
  const fs::path psfs = dir / "psfs.png";
  optics::WritePsfContactSheet(psfs, bank);
  written.push_back(fs::relative(psfs, run.out));
  return written;
}

}  // namespace codedvo::apps
