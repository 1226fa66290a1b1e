// The pipeline's track and score stages; see track_stages.h.
#include "apps/pipeline/track_stages.h"

#include <algorithm>

#include "apps/pipeline/content_hash.h"
#include "apps/pipeline/net_stages.h"
#include "apps/pipeline/peer_stage.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/progress.h"
#include "core/run_record.h"
#include "core/sequence_folder.h"
#include "core/statistics.h"
#include "core/trajectory.h"
#include "evaluator/datasets.h"
#include "evaluator/depth_eval.h"
#include "evaluator/trajectory_metrics.h"
#include "odometry/odometry.h"

namespace codedvo::apps {
namespace {

namespace fs = std::filesystem;

// The frames of test as method tracks them: colour and depth file per frame.
std::vector<odometry::FrameFiles> MethodFrames(const TrackMethod& method, const SequencePlan& test,
                                               const EvalDataset& d) {
  const fs::path pred =
      method.net.empty() ? fs::path() : SequenceFolder{test.folder}.PredDepthFolder(method.net);
  std::vector<odometry::FrameFiles> frames;
  for (size_t i = 0; i < d.listing.frames.size(); ++i) {
    const RgbdFrameFiles& f = d.listing.frames[i];
    odometry::FrameFiles frame;
    frame.timestamp_s = d.timestamps_s[i];
    frame.rgb = method.coded ? d.coded[i] : f.rgb;
    if (frame.rgb.empty())
      throw Error(d.coded_folder.string() + ": no coded image for frame " + f.stem);
    frame.depth = method.net.empty() ? f.depth : pred / (f.stem + ".exr");
    frame.depth_scale = d.listing.depth_scale;
    frames.push_back(frame);
  }
  return frames;
}

odometry::OdometryOptions MethodOptions(const PipelineRun& run, const TrackMethod& method) {
  odometry::OdometryOptions o;
  o.unsharp.enabled = method.coded;  // The paper sharpens the coded images only.
  o.threads = run.threads;
  o.Check();
  return o;
}

// gt_depth_scale: the dataset's depth PNGs' codes per metre (a sequence folder's EXRs are metres).
nlohmann::json DepthScores(const TrackMethod& method, const SequencePlan& test,
                           double gt_depth_scale) {
  const SequenceFolder folder{test.folder};
  DepthEvalOptions options;
  options.gt_depth_scale = gt_depth_scale;
  const DepthEvalResult r = EvaluateDepth(
      PairDepthFiles(test.folder / "depth", folder.PredDepthFolder(method.net)), options);
  const DepthMetrics& m = r.mean;  // Averaged over frames, the paper's convention.
  return {{"frames", r.frames.size()},
          {"abs_rel", m.abs_rel},
          {"delta1", m.delta1},
          {"rmse", m.rmse},
          {"l1", m.l1},
          {"l1_lt3", m.l1_lt3},
          {"bins", DepthBinsJson(r.bins)}};
}

}  // namespace

AteResult ScoreTrial(const Trajectory& gt, const Trajectory& est, std::string* alignment) {
  try {
    AteResult r = ComputeAte(gt, est, AteOptions());
    *alignment = "se3";
    return r;
  } catch (const Error&) {
    AteOptions none;
    none.align = AlignmentMode::kNone;
    AteResult r = ComputeAte(gt, est, none);
    *alignment = "none (degenerate for se3)";
    return r;
  }
}

DatasetKind SequenceKind(const SequencePlan& plan) {
  return plan.dataset.empty() ? DatasetKind::kSequence : DatasetKind::kIclNuim;
}

std::vector<TrackMethod> TrackMethods() {
  std::vector<TrackMethod> methods = {
      {"rgbd_gt", "RGB-D, ground-truth depth", "RGB-D, ground-truth depth", false, ""}};
  for (const NetPlan& net : PaperNets())
    methods.push_back({net.name, net.label, net.tex, net.coded, net.name});
  return methods;
}

fs::path TrialTrajectory(const SequencePlan& test, const TrackMethod& method, int trial) {
  return SequenceFolder{test.folder}.TrajectoryFile(method.name + "_trial" + std::to_string(trial));
}

StageResult TrackStage(const PipelineRun& run, const TrackMethod& method, const SequencePlan& test,
                       const std::string& coded_folder, const std::string& upstream_key,
                       const StageCache& cache) {
  const odometry::OdometryOptions options = MethodOptions(run, method);
  ContentHash key;
  key.Add(std::string("track ") + CodedvoVersion());
  key.Add(upstream_key);
  key.Add(odometry::OdometryOptions::Table().ToJson(options).dump());
  key.Add(std::to_string(run.config.trials) + (method.coded ? " coded " + coded_folder : " aif"));
  std::vector<fs::path> outputs;
  for (int t = 1; t <= run.config.trials; ++t)
    outputs.push_back(fs::relative(TrialTrajectory(test, method, t), run.out));
  return cache.Run("track/" + test.name + "/" + method.name, key.Hex(), outputs, [&] {
    const EvalDataset d =
        OpenEvalDataset(test.folder, SequenceKind(test), method.coded ? coded_folder : "");
    const std::vector<odometry::FrameFiles> frames = MethodFrames(method, test, d);
    odometry::Intrinsics k;
    ReadImageSize(frames.front().rgb, &k.width, &k.height);
    k.fx = d.intrinsics.fx;
    k.fy = d.intrinsics.fy;
    k.cx = d.intrinsics.cx;
    k.cy = d.intrinsics.cy;
    k.Check();
    // Started at the true first pose, so that a lost tracker's ATE means something unaligned.
    const Trajectory gt = ReadDatasetGroundTruth(d);
    const Eigen::Isometry3d world_from_first = gt.poses.front().WorldFromCam();
    nlohmann::json trials = nlohmann::json::array();
    for (int t = 1; t <= run.config.trials; ++t) {
      ProgressBar bar("track " + method.name, static_cast<int>(frames.size()), run.progress);
      const odometry::OdometryResult r = odometry::RunOdometry(frames, k, options, world_from_first,
                                                               [&](int, int) { bar.Advance(); });
      Trajectory trajectory = r.trajectory;
      const fs::path file = TrialTrajectory(test, method, t);
      trajectory.source = file.string();
      CreateFolder(file.parent_path());
      WriteTumTrajectory(file, trajectory);
      trials.push_back({{"tracked", r.tracked},
                        {"losses", r.losses},
                        {"keyframes", r.keyframes},
                        {"seconds", r.seconds}});
    }
    return nlohmann::json{{"frames", frames.size()}, {"trials", trials}};
  });
}

std::string ScoreStageName(const SequencePlan& test, const TrackMethod& method) {
  return "score/" + test.name + "/" + method.name;
}

StageResult ScoreStage(const PipelineRun& run, const TrackMethod& method, const SequencePlan& test,
                       bool with_peer, const std::string& upstream_key, const StageCache& cache) {
  ContentHash key;
  key.Add(std::string("score ") + CodedvoVersion());
  key.Add(upstream_key);
  return cache.Run(ScoreStageName(test, method), key.Hex(), {}, [&] {
    const EvalDataset d = OpenEvalDataset(test.folder, SequenceKind(test));
    const Trajectory gt = ReadDatasetGroundTruth(d);
    std::vector<double> ate;
    nlohmann::json alignments = nlohmann::json::array();
    for (int t = 1; t <= run.config.trials; ++t) {
      std::string alignment;
      ate.push_back(ScoreTrial(gt, ReadTumTrajectory(TrialTrajectory(test, method, t)), &alignment)
                        .stats.rmse);
      alignments.push_back(alignment);
    }
    nlohmann::json stats = {{"sequence", test.name},    {"method", method.name},
                            {"label", method.label},    {"ate_rmse_m", Median(ate)},
                            {"ate_rmse_m_trials", ate}, {"ate_alignment_trials", alignments}};
    if (!method.net.empty()) stats["depth"] = DepthScores(method, test, d.listing.depth_scale);
    if (with_peer) stats["orbslam2"] = PeerScores(run, method, test, gt);
    return stats;
  });
}

}  // namespace codedvo::apps
