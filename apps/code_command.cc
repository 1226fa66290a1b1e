// codedvo code: coded images from all-in-focus RGB + metric depth (or rendered layer stacks)
// with a PSF bank (optics/coded_image.h has the models' equations).
// - Single mode: --rgb A --depth D --out C; the run record is C with extension .json.
// - Batch mode: --dataset DIR [--out-dir DIR2] codes every frame of an RGB-D folder
//   (core/rgbd_frames.h layouts) into DIR2/Codedphasecam-<D><Model>/<stem>.png, CodedVO's folder
//   name for a D-layer bank, so its trainer reads the result unchanged. Finished outputs are
//   skipped (resume), frames run in parallel, and DIR2/Codedphasecam-<D><Model>.json records the
//   run.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "apps/bank_flags.h"
#include "apps/commands.h"
#include "apps/flag_checks.h"
#include "apps/flag_names.h"
#include "apps/option_flags.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/json_fields.h"
#include "core/limits.h"
#include "core/progress.h"
#include "core/run_record.h"
#include "optics/batch_coder.h"
#include "optics/coded_frame.h"

namespace codedvo::apps {
namespace {

namespace fs = std::filesystem;

struct CodeFlags {
  std::string rgb, depth, layers, out;
  std::string dataset, out_dir;
  std::string format = "png";
  bool overwrite = false;
  bool keep_going = false;
  std::string code_config;
  std::string fft_planning = "auto";
  int threads = 0;
  std::string shard = "0/1";
  bool quiet = false;
  int guard_px = 0;
  double exposure = 1.0;
  // The coding options' flags (CodeFrameOptions::Table()); they override --code-config.
  std::unique_ptr<OptionFlags<optics::CodeFrameOptions>> options;
};

optics::CodeFrameOptions ResolveOptions(const CodeFlags& f) {
  optics::CodeFrameOptions options;
  if (!f.code_config.empty()) options.ReadJson(ReadJsonFile(f.code_config), f.code_config);
  f.options->Apply(&options);
  options.Check();
  return options;
}

void EnsureImageExtension(const fs::path& path, const std::string& flag) {
  const std::string ext = LowerExtension(path);
  if (ext != ".png" && ext != ".exr" && ext != ".npy")
    throw Error(path.string() + ": " + flag + " must end in .png, .exr or .npy");
}

void RunSingle(const BankFlags& bank_flags, const CodeFlags& f, const CommandContext& context) {
  optics::CodeFrameOptions options = ResolveOptions(f);
  const bool layers_only =
      !f.layers.empty() && options.simulation.model == optics::CodingModel::kLayered;
  Ensure(!f.out.empty(), "code: --out is required with --rgb/--depth (or use --dataset)");
  Ensure(layers_only || (!f.rgb.empty() && !f.depth.empty()),
         "code: --rgb and --depth are required (or --layers with --model layered)");
  EnsureImageExtension(f.out, "--out");
  options.simulation.measure_plans =
      optics::ParseFftPlanning(f.fft_planning) == optics::FftPlanning::kMeasure;
  const auto start = std::chrono::steady_clock::now();
  const optics::PsfBank bank = ResolveBank(bank_flags);
  optics::CodeFrameFiles files{f.rgb, f.depth, f.layers,
                               fs::path(f.rgb.empty() ? f.layers : f.rgb).stem().string()};
  files.guard_px = f.guard_px;
  files.exposure = f.exposure;
  Ensure(f.guard_px >= 0 && f.exposure > 0,
         "code: --guard-px must be >= 0 and --exposure positive");
  for (const fs::path& p : {files.rgb, files.depth, files.layers}) {
    if (!p.empty() && !fs::exists(p)) ThrowFileError(p, "file not found");
  }
  int width = 0, height = 0;
  optics::ReadFrameSize(files, options, &width, &height);
  const optics::CodedImageSimulator simulator(bank, width, height, options.simulation);
  AtomicFileSet outputs;  // The coded image and its record are committed together.
  outputs.Write(f.out, [&](const fs::path& temp) {
    optics::CodeFrame(simulator, bank, files, options, temp, f.threads);
  });

  RunRecord record;
  record.stage = "code";
  record.inputs = {{"rgb", f.rgb},
                   {"depth", f.depth},
                   {"layers", f.layers},
                   {"radiance", optics::FrameInputName(optics::ChooseFrameInput(files, options))},
                   {"bank", BankInputsJson(bank_flags)}};
  record.options = options.ToJson();
  record.outputs = {f.out};
  record.stats = {{"width", width},
                  {"height", height},
                  {"layers", bank.DepthCount()},
                  {"fft_size", simulator.fft_size()},
                  {"seconds", SecondsSince(start)}};
  const fs::path record_path = fs::path(f.out).replace_extension(".json");
  outputs.Write(record_path,
                [&](const fs::path& temp) { WriteRunRecord(temp, context.command_line, record); });
  outputs.Commit();
  std::printf("codedvo code: %s model, %dx%d, %d layers\nwrote %s\nwrote %s\n",
              optics::CodingModelName(options.simulation.model).c_str(), width, height,
              bank.DepthCount(), f.out.c_str(), record_path.string().c_str());
}

// The batch's summary on stdout or, if frames failed, one error line (exit 1) naming the first
// failure and the run record (written already) that lists them all.
void PrintBatchSummary(const optics::BatchCodeResult& result, double seconds,
                       const fs::path& record_path) {
  if (!result.failures.empty()) {
    const optics::FrameFailure& first = result.failures.front();
    throw Error(first.error + " (frame " + first.frame + "; " +
                std::to_string(result.failures.size()) + " frame(s) failed" +
                (result.frames_not_attempted > 0
                     ? ", " + std::to_string(result.frames_not_attempted) +
                           " not attempted: rerun to resume, or add --keep-going"
                     : "") +
                "; " + record_path.string() + " lists them)");
  }
  std::printf("codedvo code: %s layout, %d frames: %d coded, %d already done",
              result.layout.c_str(), result.frames_total, result.frames_coded,
              result.frames_skipped);
  if (result.frames_redone > 0)
    std::printf(" (%d broken outputs coded again)", result.frames_redone);
  if (result.temporaries_removed > 0)
    std::printf(", %d stale temporaries removed", result.temporaries_removed);
  std::printf(" (%.2f s)\nwrote %s/\nwrote %s\n", seconds, result.folder.string().c_str(),
              record_path.string().c_str());
}

void RunBatch(const BankFlags& bank_flags, const CodeFlags& f, const CommandContext& context) {
  Ensure(f.rgb.empty() && f.depth.empty() && f.layers.empty() && f.out.empty(),
         "code: --dataset cannot be combined with --rgb, --depth, --layers or --out");
  const optics::CodeFrameOptions options = ResolveOptions(f);
  optics::BatchCodeOptions batch;
  batch.dataset = f.dataset;
  batch.out_dir = f.out_dir;
  batch.format = f.format;
  batch.overwrite = f.overwrite;
  batch.keep_going = f.keep_going;
  batch.threads = f.threads;
  batch.depth_scale = f.options->Given("depth_scale") ? options.depth_scale : 0.0;
  batch.fft_planning = optics::ParseFftPlanning(f.fft_planning);
  batch.progress = !f.quiet && StderrIsTerminal();
  ParseShard(f.shard, &batch.shard_index, &batch.shard_count);
  const auto start = std::chrono::steady_clock::now();
  const optics::PsfBank bank = ResolveBank(bank_flags);
  const optics::BatchCodeResult result = optics::CodeDataset(bank, batch, options);
  const double seconds = SecondsSince(start);
  RunRecord record;
  record.stage = "code";
  record.inputs = result.InputsJson();
  record.inputs["dataset"] = f.dataset;
  record.inputs["bank"] = BankInputsJson(bank_flags);
  record.options = options.ToJson();
  record.options["depth_scale"] = result.depth_scale;
  record.options.update(batch.ToJson());
  record.outputs = {result.folder.string()};
  record.stats = result.StatsJson();
  record.stats["layers"] = bank.DepthCount();
  record.stats["seconds_with_bank"] = seconds;
  record.options["shard"] = f.shard;
  const fs::path record_path =
      result.folder.string() + ShardRecordSuffix(batch.shard_index, batch.shard_count);
  WriteRunRecord(record_path, context.command_line, record);
  PrintBatchSummary(result, seconds, record_path);
}

// Single mode: one frame's inputs and output.
void AddSingleFrameFlags(CLI::App* command, CodeFlags* f) {
  command->add_option("--rgb", f->rgb,
                      "all-in-focus colour: PNG 8/16-bit sRGB, EXR linear or .npy float32 HxWx3");
  command->add_option("--depth", f->depth,
                      "metric depth: EXR float metres (channel Z), PNG 16-bit (metres x "
                      "--depth-scale) or .npy float32 HxW metres");
  command->add_option("--layers", f->layers,
                      "depth layers: a sequence folder's layers/ deep EXR (one sample per "
                      "occupied bank layer); the layered model uses it instead of --depth");
  command->add_option("--out", f->out, "coded image: .png (sRGB), .exr or .npy (linear)");
  command
      ->add_option("--guard-px", f->guard_px,
                   "--layers: guard band of the stack in pixels per side, cropped after coding "
                   "(batch mode: camera.json intrinsics.guard_px)")
      ->check(IntegerIn(0, 1024))
      ->capture_default_str();
  command
      ->add_option("--exposure", f->exposure,
                   "--layers: factor from the stack's linear radiance to the output, as rgb/ "
                   "(batch mode: camera.json exposure)")
      ->check(NumberAbove(0))
      ->capture_default_str();
}

// Batch mode: a dataset folder and its coded folder.
void AddBatchFlags(CLI::App* command, CodeFlags* f) {
  command->add_option("--dataset", f->dataset,
                      "batch mode: an RGB-D folder (rgb/ + depth/, sequence folder, CodedVO/NYU, "
                      "or ICL-NUIM/TUM with associations.txt)");
  command->add_option("--out-dir", f->out_dir,
                      "batch mode: folder that receives Codedphasecam-<D><Model>/ (default: "
                      "the dataset folder)");
  command->add_option("--format", f->format, "batch mode: output format")
      ->check(CLI::IsMember({"png", "exr", "npy"}))
      ->capture_default_str();
  command->add_flag("--overwrite", f->overwrite,
                    "batch mode: recode frames whose output exists (default: skip those that "
                    "decode completely; broken ones are coded again)");
  command
      ->add_option("--shard", f->shard,
                   "batch mode: i/N codes the frames whose index (a numbered stem's number) is i "
                   "mod N, as one task of an array job; its record is <folder>.shard-i-of-N.json")
      ->capture_default_str();
  command->add_flag("--keep-going", f->keep_going,
                    "batch mode: after a frame fails, code the others; the run record lists the "
                    "failed frames and the command still exits 1");
}

}  // namespace

void AddCodeCommand(CLI::App& app, const CommandContext& context) {
  CLI::App* command = app.add_subcommand(
      "code",
      "coded images from all-in-focus RGB + metric depth with a PSF bank. Linear model: I_c = "
      "sum_j (h_j * I) M_j; layered (Ikoma et al. 2021 eq. 5, occlusion-aware). Single frame "
      "(--rgb --depth --out) or a whole dataset (--dataset)");
  auto f = std::make_shared<CodeFlags>();
  AddSingleFrameFlags(command, f.get());
  AddBatchFlags(command, f.get());
  command->add_option("--code-config", f->code_config,
                      "JSON file with model, border, fft_size, colorspace, invalid_depth, "
                      "depth_scale, png_bits, png_compression_level, noise {model, sigma, "
                      "full_well_electrons, read_noise_electrons, seed}; flags override it");
  f->options = std::make_unique<OptionFlags<optics::CodeFrameOptions>>(
      command, optics::CodeFrameOptions::Table());
  command
      ->add_option("--fft-planning", f->fft_planning,
                   "FFTW planning: auto (= estimate: the same bytes every run) or measure (about "
                   "1 s more; plans chosen by timing, so outputs can differ between runs)")
      ->check(CLI::IsMember(EnumNames(optics::kFftPlanningNames)))
      ->capture_default_str();
  command
      ->add_option("--threads", f->threads,
                   "threads (0: all cores, at most 1024); batch mode runs frames in parallel")
      ->check(IntegerIn(0, kMaxThreads))
      ->capture_default_str();
  command->add_flag("--quiet", f->quiet, "no progress bar");
  auto bank_flags = AddBankFlags(command, /*allow_bank=*/true);
  const FieldFlags fields = {{"invalid_depth", "--invalid-depth"},
                             {"fft_size", "--fft-size"},
                             {"depth_scale", "--depth-scale"}};
  command->callback(NamingFlags(fields, [bank_flags, f, &context] {
    if (!f->dataset.empty()) {
      RunBatch(*bank_flags, *f, context);
    } else {
      RunSingle(*bank_flags, *f, context);
    }
  }));
}

}  // namespace codedvo::apps
