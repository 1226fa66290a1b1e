// Stages 5 and 6 of `codedvo bench` (issue 13): tracking every test sequence with our RGB-D
// odometry (odometry/odometry.h, ORB-SLAM2's RGB-D mode without loop closing, as the CodedVO
// paper runs it) and scoring it with the evaluator:
//   - track: `trials` runs per sequence and method, each into the sequence folder's
//     trajectories/<method>_trial<k>.txt. Coded RGB is unsharp-masked first (the paper's
//     imsharpen); AiF RGB is tracked as it is.
//   - score: the ATE RMSE of each trial after an SE(3) alignment (evaluator/trajectory_metrics.h)
//     and their median, as the paper reports (Table III); for a predicted depth, the depth metrics
//     of its maps against the rendered ground truth averaged over frames
//     (evaluator/depth_eval.h: AbsRel, delta1, RMSE, l1, l1 < 3 m within 6 m; Tables I and II).
// The score stage's record, stages/score/<seq>/<method>.json, is what every table cell links to.
#pragma once

#include <string>
#include <vector>

#include "apps/pipeline/pipeline.h"
#include "core/trajectory.h"
#include "evaluator/datasets.h"
#include "evaluator/trajectory_metrics.h"

namespace codedvo::apps {

// One way of tracking a test sequence.
struct TrackMethod {
  std::string name;    // rgbd_gt, or the net's name (its pred_depth_ folder).
  std::string label;   // Row label in the tables (Markdown, CSV).
  std::string tex;     // The same in LaTeX.
  bool coded = false;  // Coded RGB in (else the all-in-focus rgb/).
  std::string net;     // The net whose depth is used; empty: the ground-truth depth.
};

// How the evaluator reads a plan's folder: our sequence folder, or ICL-NUIM (--dataset: its
// frame-index timestamps, fy = +480 and the ground truth's reflection).
DatasetKind SequenceKind(const SequencePlan& plan);

// RGB-D with ground-truth depth (the upper bound), then one per net of PaperNets().
std::vector<TrackMethod> TrackMethods();

// Tracks test `trials` times with method. upstream_key: the key of the stages it reads.
StageResult TrackStage(const PipelineRun& run, const TrackMethod& method, const SequencePlan& test,
                       const std::string& coded_folder, const std::string& upstream_key,
                       const StageCache& cache);

// The name of the score stage of method on test, "score/<test>/<method>" (its record is
// stages/<name>.json).
std::string ScoreStageName(const SequencePlan& test, const TrackMethod& method);

// Scores the trials of method on test (and its depth maps, for a net; and the ORB-SLAM2 peer's
// trials, with_peer). Its record's stats hold ate_rmse_m_trials, trial by trial.
StageResult ScoreStage(const PipelineRun& run, const TrackMethod& method, const SequencePlan& test,
                       bool with_peer, const std::string& upstream_key, const StageCache& cache);

// The trial's ATE after an SE(3) alignment, or unaligned where that fit is degenerate (a lost
// tracker's poses stand still or move on a line; every trial starts at the ground truth's first
// pose, so its unaligned error is the honest figure). alignment receives "se3" or
// "none (degenerate for se3)". Throws naming both files when no timestamps match.
AteResult ScoreTrial(const Trajectory& gt, const Trajectory& est, std::string* alignment);

// The trial file of method: trajectories/<name>_trial<k>.txt (k from 1).
std::filesystem::path TrialTrajectory(const SequencePlan& test, const TrackMethod& method,
                                      int trial);

}  // namespace codedvo::apps
