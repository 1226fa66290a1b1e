// The ORB-SLAM2 peer's stage; see peer_stage.h.
#include "apps/pipeline/peer_stage.h"

#include <sys/wait.h>
#include <algorithm>

#include <cstdio>
#include <system_error>

#include "apps/pipeline/content_hash.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/run_record.h"
#include "core/sequence_folder.h"
#include "core/statistics.h"
#include "evaluator/trajectory_metrics.h"
#include "odometry/unsharp_mask.h"

namespace codedvo::apps {
namespace {

namespace fs = std::filesystem;

// 'text' for sh, single quotes inside escaped.
std::string ShellQuote(const std::string& text) {
  std::string out = "'";
  for (char c : text)
    out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

void Link(const fs::path& target, const fs::path& link) {
  fs::create_directory_symlink(fs::absolute(target), link);
}

// The view the peer reads: rgb/, depth/ (PNG x 5000), associations.txt, camera.json.
fs::path MakeView(const PipelineRun& run, const TrackMethod& method, const SequencePlan& test,
                  const EvalDataset& d) {
  const fs::path view = run.out / "peer_views" / test.name / method.name;
  fs::remove_all(view);
  CreateFolder(view);
  if (method.coded) {  // Sharpened as our odometry sharpens them (the paper's imsharpen).
    CreateFolder(view / "rgb");
    for (size_t i = 0; i < d.coded.size(); ++i)
      WriteImage(view / "rgb" / (d.listing.frames[i].stem + ".png"),
                 odometry::UnsharpMask(ReadImage(d.coded[i]), odometry::UnsharpOptions()));
  } else {
    Link(d.listing.frames.front().rgb.parent_path(), view / "rgb");
  }
  Link(method.net.empty() ? d.listing.frames.front().depth.parent_path()
                          : SequenceFolder{test.folder}.PredDepthFolder(method.net),
       view / "depth");
  std::string associations;
  char stamp[32];
  for (size_t i = 0; i < d.listing.frames.size(); ++i) {
    const RgbdFrameFiles& f = d.listing.frames[i];
    std::snprintf(stamp, sizeof stamp, "%.9g", d.timestamps_s[i]);
    const std::string rgb = method.coded ? f.stem + ".png" : f.rgb.filename().string();
    associations +=
        std::string(stamp) + " rgb/" + rgb + " " + stamp + " depth/" + f.stem + ".png\n";
  }
  WriteTextFileAtomically(view / "associations.txt", associations);
  int width = 0, height = 0;
  ReadImageSize(d.listing.frames.front().rgb, &width, &height);
  const nlohmann::json camera = {{"intrinsics",
                                  {{"fx", d.intrinsics.fx},
                                   {"fy", d.intrinsics.fy},
                                   {"cx", d.intrinsics.cx},
                                   {"cy", d.intrinsics.cy},
                                   {"width", width},
                                   {"height", height}}}};
  WriteTextFileAtomically(view / "camera.json", camera.dump(2) + "\n");
  return view;
}

// One run of the peer: its JSON line of stats, or {"error": ...} when it wrote no trajectory.
nlohmann::json RunPeerOnce(const PeerTracker& peer, const fs::path& view, const fs::path& out) {
  fs::remove(out);
  const std::string command = "ORB_NO_PACING=1 bash " + ShellQuote(peer.run_sh.string()) + " " +
                              ShellQuote(peer.orb_dir.string()) + " " + ShellQuote(view.string()) +
                              " " + ShellQuote(out.string()) + " 2>&1";
  std::string output;
  int status = -1;
  if (FILE* pipe = popen(command.c_str(), "r")) {
    char buffer[4096];
    size_t n = 0;
    while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0)
      output.append(buffer, n);
    const int raw = pclose(pipe);
    status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    if (status == 0 && fs::exists(out) && !output.empty() && output[0] == '{') {
      try {
        return nlohmann::json::parse(output.substr(0, output.find('\n')));
      } catch (const std::exception&) {
      }
    }
  }
  fs::remove(out);
  const std::string log = (out.parent_path() / (out.stem().string() + ".log")).string();
  // 139: a crash (SIGSEGV), as on 160x120 frames with its 8-level pyramid.
  return {{"error", "ORB-SLAM2 wrote no trajectory (exit status " + std::to_string(status) +
                        "; its log: " + log + ")"},
          {"exit_status", status}};
}

}  // namespace

std::optional<PeerTracker> FindPeer(const PipelineRun& run) {
  const std::string& setting = run.config.orbslam2;
  if (setting.empty()) return std::nullopt;
  const fs::path run_sh = run.shared / "peers/orbslam2/run.sh";
  fs::path dir = setting;
  if (setting == "auto") {
    std::error_code error;
    const fs::path program = fs::read_symlink("/proc/self/exe", error);
    if (error) return std::nullopt;
    dir = program.parent_path().parent_path() / "bench-cache/orbslam2/ORB_SLAM2";
    if (!fs::exists(dir / "Examples/Peer/rgbd_seq") || !fs::exists(run_sh)) return std::nullopt;
  } else if (!fs::exists(dir / "Examples/Peer/rgbd_seq")) {
    ThrowFileError(dir,
                   "no ORB-SLAM2 build here (Examples/Peer/rgbd_seq): build it with "
                   "../shared/peers/orbslam2/build.sh DEST and give DEST/ORB_SLAM2");
  }
  if (!fs::exists(run_sh)) ThrowFileError(run_sh, "the ORB-SLAM2 peer's run script is missing");
  return PeerTracker{fs::absolute(dir), fs::absolute(run_sh)};
}

fs::path PeerTrialTrajectory(const SequencePlan& test, const TrackMethod& method, int trial) {
  return SequenceFolder{test.folder}.TrajectoryFile(method.name + "_orbslam2_trial" +
                                                    std::to_string(trial));
}

StageResult PeerStage(const PipelineRun& run, const PeerTracker& peer, const TrackMethod& method,
                      const SequencePlan& test, const std::string& coded_folder,
                      const std::string& upstream_key, const StageCache& cache) {
  ContentHash key;
  key.Add(std::string("orbslam2 ") + CodedvoVersion());
  key.Add(upstream_key);
  key.Add(peer.orb_dir.string());
  key.Add(std::to_string(run.config.trials));
  const fs::path view = run.out / "peer_views" / test.name / method.name;
  return cache.Run(
      "orbslam2/" + test.name + "/" + method.name, key.Hex(), {fs::relative(view, run.out)}, [&] {
        const EvalDataset d =
            OpenEvalDataset(test.folder, SequenceKind(test), method.coded ? coded_folder : "");
        MakeView(run, method, test, d);
        nlohmann::json trials = nlohmann::json::array();
        for (int t = 1; t <= run.config.trials; ++t) {
          const fs::path out = PeerTrialTrajectory(test, method, t);
          CreateFolder(out.parent_path());
          trials.push_back(RunPeerOnce(peer, view, out));
        }
        return nlohmann::json{{"trials", trials}};
      });
}

nlohmann::json PeerScores(const PipelineRun& run, const TrackMethod& method,
                          const SequencePlan& test, const Trajectory& gt) {
  std::vector<double> ate;
  nlohmann::json trials = nlohmann::json::array();
  int failed = 0;
  for (int t = 1; t <= run.config.trials; ++t) {
    const fs::path file = PeerTrialTrajectory(test, method, t);
    try {
      if (!fs::exists(file)) throw Error("no trajectory");
      ate.push_back(ComputeAte(gt, ReadTumTrajectory(file), AteOptions()).stats.rmse);
      trials.push_back(ate.back());
    } catch (const Error&) {  // Lost from the start, or too few tracked frames to align.
      ++failed;
      trials.push_back(nullptr);
    }
  }
  nlohmann::json scores = {{"ate_rmse_m_trials", trials}, {"failed_trials", failed}};
  if (!ate.empty()) scores["ate_rmse_m"] = Median(ate);
  return scores;
}

}  // namespace codedvo::apps
