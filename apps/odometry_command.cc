// codedvo odometry: tracks a sequence (our sequence folders, TUM RGB-D, ICL-NUIM, CodedVO) with
// the built-in RGB-D odometry (odometry/odometry.h) and writes a TUM trajectory plus its run
// record (the same name with .json).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <set>
#include <sstream>

#include <CLI/CLI.hpp>

#include "apps/commands.h"
#include "apps/eval_inputs.h"
#include "apps/flag_checks.h"
#include "apps/option_flags.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/json_fields.h"
#include "core/progress.h"
#include "core/rgbd_frames.h"
#include "core/run_record.h"
#include "core/trajectory.h"
#include "evaluator/datasets.h"
#include "odometry/odometry.h"

namespace codedvo::apps {
namespace {

namespace fs = std::filesystem;

struct OdometryFlags {
  fs::path seq;
  fs::path out;
  std::string rgb = "aif";
  std::string depth = "gt";
  std::string kind = "auto";
  std::string coded_folder;
  fs::path config;
  std::string unsharp;
  bool no_unsharp = false;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  bool quiet = false;
  std::unique_ptr<OptionFlags<odometry::OdometryOptions>> options;
};

// The file of `stem` in dir: the first of stem.<ext> for the extensions in order. Throws naming
// the folder and stem if none exists.
fs::path FileForStem(const fs::path& dir, const std::string& stem,
                     const std::vector<std::string>& extensions) {
  for (const std::string& ext : extensions) {
    const fs::path p = dir / (stem + ext);
    if (fs::exists(p)) return p;
  }
  throw Error(dir.string() + ": no frame " + stem + " (looked for " + stem + extensions[0] +
              " and the other image types)");
}

// The colour images: rgb/ (aif), the dataset's coded folder (coded) or a folder by stem.
std::vector<fs::path> ColourFiles(const OdometryFlags& f, const EvalDataset& d) {
  std::vector<fs::path> files;
  if (f.rgb == "aif") {
    for (const RgbdFrameFiles& frame : d.listing.frames)
      files.push_back(frame.rgb);
  } else if (f.rgb == "coded") {
    if (d.coded_folder.empty())
      throw Error(f.seq.string() + ": no Codedphasecam-* folder to track (--rgb coded)");
    for (size_t i = 0; i < d.coded.size(); ++i) {
      if (d.coded[i].empty())
        throw Error(d.coded_folder.string() + ": no coded image for frame " +
                    d.listing.frames[i].stem);
      files.push_back(d.coded[i]);
    }
  } else {
    if (!fs::is_directory(f.rgb)) throw Error(f.rgb + ": --rgb folder does not exist");
    for (const RgbdFrameFiles& frame : d.listing.frames)
      files.push_back(FileForStem(f.rgb, frame.stem, {".png", ".exr", ".jpg", ".npy"}));
  }
  return files;
}

// The depth maps: depth/ (gt) or a folder of predicted maps by stem.
std::vector<fs::path> DepthFiles(const OdometryFlags& f, const EvalDataset& d) {
  std::vector<fs::path> files;
  for (const RgbdFrameFiles& frame : d.listing.frames) {
    if (f.depth == "gt") {
      files.push_back(frame.depth);
    } else {
      if (!fs::is_directory(f.depth)) throw Error(f.depth + ": --depth folder does not exist");
      files.push_back(FileForStem(f.depth, frame.stem, {".exr", ".npy", ".png"}));
    }
  }
  return files;
}

odometry::OdometryOptions ResolveOptions(const OdometryFlags& f) {
  odometry::OdometryOptions o;
  if (!f.config.empty())
    odometry::OdometryOptions::Table().ReadJson(ReadJsonFile(f.config.string()), f.config.string(),
                                                &o);
  f.options->Apply(&o);
  if (!f.unsharp.empty()) {
    std::istringstream in(f.unsharp);
    char comma = 0;
    if (!(in >> o.unsharp.radius >> comma >> o.unsharp.amount) || comma != ',' || !in.eof())
      throw UsageError("--unsharp '" + f.unsharp + "': expected radius,amount, e.g. 1,0.8");
    o.unsharp.enabled = true;
  }
  if (f.no_unsharp) o.unsharp.enabled = false;
  o.Check();
  return o;
}

// Intrinsics: the flags if given, else the dataset's; the size from the first colour image.
odometry::Intrinsics ResolveIntrinsics(const OdometryFlags& f, const EvalDataset& d,
                                       const fs::path& first_rgb) {
  odometry::Intrinsics k;
  ReadImageSize(first_rgb, &k.width, &k.height);
  const bool flags = f.fx > 0 || f.fy > 0;
  if (!flags && !d.has_intrinsics)
    throw UsageError(f.seq.string() +
                     ": intrinsics unknown for this dataset; give --fx --fy "
                     "--cx --cy");
  const PinholeIntrinsics& p = d.intrinsics;
  k.fx = flags ? f.fx : p.fx;
  k.fy = flags ? f.fy : p.fy;
  k.cx = flags ? f.cx : p.cx;
  k.cy = flags ? f.cy : p.cy;
  k.Check();
  return k;
}

void RunOdometryCommand(const OdometryFlags& f, const CommandContext& context) {
  if (f.no_unsharp && !f.unsharp.empty())
    throw UsageError("--unsharp and --no-unsharp contradict each other");
  const odometry::OdometryOptions options = ResolveOptions(f);
  const EvalDataset d =
      OpenEvalDataset(f.seq, ParseDatasetKind(f.kind), f.rgb == "coded" ? f.coded_folder : "");
  const std::vector<fs::path> colour = ColourFiles(f, d), depth = DepthFiles(f, d);
  std::vector<odometry::FrameFiles> frames(colour.size());
  for (size_t i = 0; i < frames.size(); ++i)
    frames[i] = {d.timestamps_s[i], colour[i], depth[i], d.listing.depth_scale};
  const odometry::Intrinsics k = ResolveIntrinsics(f, d, colour.front());
  if (f.rgb == "coded" && !f.quiet)
    std::fprintf(stderr, "odometry: coded images from %s\n", d.coded_folder.string().c_str());
  ProgressBar bar("odometry", static_cast<int>(frames.size()), !f.quiet && StderrIsTerminal());
  const auto start = std::chrono::steady_clock::now();
  const odometry::OdometryResult r = odometry::RunOdometry(
      frames, k, options, Eigen::Isometry3d::Identity(), [&](int done, int tracked) {
        char status[64];
        std::snprintf(status, sizeof(status), "%.1f fps, %.1f %% tracked",
                      done / std::max(SecondsSince(start), 1e-9), 100.0 * tracked / done);
        bar.SetStatus(status);
        bar.Advance();
      });
  if (!f.out.parent_path().empty()) fs::create_directories(f.out.parent_path());
  Trajectory trajectory = r.trajectory;
  trajectory.source = f.out.string();
  WriteTumTrajectory(f.out, trajectory);
  RunRecord record;
  record.stage = "odometry";
  record.inputs = {{"seq", f.seq.string()},
                   {"dataset", DatasetKindName(d.kind)},
                   {"rgb", f.rgb == "coded" ? d.coded_folder.string() : f.rgb},
                   {"depth", f.depth},
                   {"intrinsics",
                    {{"width", k.width},
                     {"height", k.height},
                     {"fx", k.fx},
                     {"fy", k.fy},
                     {"cx", k.cx},
                     {"cy", k.cy}}}};
  record.options = odometry::OdometryOptions::Table().ToJson(options);
  record.outputs = {f.out.string()};
  const double fps = r.seconds > 0 ? r.frames / r.seconds : 0.0;
  record.stats = {{"frames", r.frames},
                  {"tracked", r.tracked},
                  {"tracked_fraction", static_cast<double>(r.tracked) / r.frames},
                  {"losses", r.losses},
                  {"keyframes", r.keyframes},
                  {"culled_keyframes", r.culled_keyframes},
                  {"triangulated_points", r.triangulated_points},
                  {"seconds", r.seconds},
                  {"fps", fps}};
  if (r.tracking_seconds > 0) {
    record.stats["tracking_seconds"] = r.tracking_seconds;
    record.stats["track_fps"] = r.frames / r.tracking_seconds;
    record.stats["mapping_seconds"] = r.mapping_seconds;
    record.stats["track_map_fps"] = r.frames / (r.tracking_seconds + r.mapping_seconds);
  }
  WriteRunRecord(RecordPathFor(f.out), context.command_line, record);
  if (!f.quiet)
    std::printf("odometry: %d frames, %d tracked (%.1f %%), %d lost, %.1f fps -> %s\n", r.frames,
                r.tracked, 100.0 * r.tracked / r.frames, r.losses, fps, f.out.string().c_str());
}

}  // namespace

void AddOdometryCommand(CLI::App& app, const CommandContext& context) {
  auto f = std::make_shared<OdometryFlags>();
  CLI::App* c = app.add_subcommand(
      "odometry", "RGB-D visual odometry of a sequence (coded or all-in-focus RGB + metric depth)");
  c->add_option("--seq", f->seq, "Sequence folder (ours, TUM RGB-D, ICL-NUIM or CodedVO)")
      ->required();
  c->add_option("--out", f->out, "Trajectory to write (TUM text); its run record goes beside it")
      ->required();
  c->add_option("--rgb", f->rgb,
                "Colour: aif (rgb/), coded (the sequence's Codedphasecam-* folder) or a folder")
      ->capture_default_str();
  c->add_option("--coded-folder", f->coded_folder,
                "With --rgb coded: which Codedphasecam-<D><Model> folder (default: the first)");
  c->add_option("--depth", f->depth, "Depth: gt (depth/) or a folder of predicted maps by stem")
      ->capture_default_str();
  c->add_option("--kind", f->kind, "Dataset layout: auto, sequence, tum, icl-nuim, codedvo")
      ->capture_default_str();
  c->add_option("--config", f->config,
                "JSON file of odometry options (keys as the run record's options); flags "
                "override it; an unknown key is an error")
      ->type_name("FILE");
  c->add_option("--unsharp", f->unsharp,
                "Unsharp mask radius,amount on luminance (MATLAB imsharpen) [default: 1,0.8]")
      ->type_name("R,A");
  c->add_flag("--no-unsharp", f->no_unsharp, "Track the colour images as they are");
  c->add_option("--fx", f->fx, "Focal length x, pixels (default: the dataset's)");
  c->add_option("--fy", f->fy, "Focal length y, pixels");
  c->add_option("--cx", f->cx, "Principal point x, pixels");
  c->add_option("--cy", f->cy, "Principal point y, pixels");
  c->add_flag("--quiet", f->quiet, "No progress bar or summary");
  f->options = std::make_unique<OptionFlags<odometry::OdometryOptions>>(
      c, odometry::OdometryOptions::Table(),
      std::set<std::string>{"unsharp.enabled", "unsharp.radius", "unsharp.amount"});
  c->callback([f, &context] { RunOdometryCommand(*f, context); });
}

}  // namespace codedvo::apps
