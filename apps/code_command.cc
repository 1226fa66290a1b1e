// codedvo code: coded images from all-in-focus RGB + metric depth (or rendered layer stacks)
// with a PSF bank (optics/coded_image.h has the models' equations).
// - Single mode: --rgb A --depth D --out C; the run record is C with extension .json.
// - Batch mode: --dataset DIR [--out-dir DIR2] codes every frame of an RGB-D folder
//   (core/rgbd_frames.h layouts) into DIR2/Codedphasecam-<D><Model>/<stem>.png, CodedVO's folder
//   name for a D-layer bank, so its trainer reads the result unchanged. Finished outputs are
//   skipped (resume), frames run in parallel, and DIR2/Codedphasecam-<D><Model>.json records the
//   run, with the seconds spent reading, simulating and writing summed over the frames.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <vector>

#include "apps/bank_flags.h"
#include "apps/commands.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/json_fields.h"
#include "core/parallel.h"
#include "core/progress.h"
#include "core/rgbd_frames.h"
#include "core/run_record.h"
#include "optics/coded_frame.h"

namespace codedvo::apps {
namespace {

namespace fs = std::filesystem;

// Batch runs with more frames than this plan FFTs with FFTW_MEASURE (about a second once).
constexpr int kMeasurePlansAbove = 20;

struct CodeFlags {
  std::string rgb, depth, layers, out;
  std::string dataset, out_dir;
  std::string format = "png";
  bool overwrite = false;
  std::string code_config;
  std::string model = "linear", border = "zero", colorspace = "srgb", invalid_depth = "error";
  std::string noise = "none", fft_planning = "auto";
  double depth_scale = 5000.0;
  int png_bits = 8, fft_size = 0, threads = 0;
  double noise_sigma = 0.01, full_well = 10000.0, read_noise = 5.0;
  uint64_t seed = 0;
  bool quiet = false;
  int guard_px = 0;
  double exposure = 1.0;
  // Options the user gave explicitly (they override --code-config).
  CLI::Option *model_opt, *border_opt, *colorspace_opt, *invalid_opt, *scale_opt, *bits_opt,
      *fft_opt, *noise_opt, *sigma_opt, *well_opt, *read_opt, *seed_opt;
};

bool Given(const CLI::Option* option) {
  return option && option->count() > 0;
}

optics::CodeFrameOptions ResolveOptions(const CodeFlags& f) {
  optics::CodeFrameOptions options;
  if (!f.code_config.empty()) options.ReadJson(ReadJsonFile(f.code_config), f.code_config);
  if (Given(f.model_opt)) options.simulation.model = optics::ParseCodingModel(f.model);
  if (Given(f.border_opt)) options.simulation.border = optics::ParseBorderMode(f.border);
  if (Given(f.fft_opt)) options.simulation.fft_size = f.fft_size;
  if (Given(f.colorspace_opt)) options.colorspace = optics::ParseColorspace(f.colorspace);
  if (Given(f.invalid_opt))
    options.invalid_depth = optics::ParseInvalidDepthPolicy(f.invalid_depth);
  if (Given(f.scale_opt)) options.depth_scale = f.depth_scale;
  if (Given(f.bits_opt)) options.png_bits = f.png_bits;
  if (Given(f.noise_opt)) options.noise.model = optics::ParseNoiseModel(f.noise);
  if (Given(f.sigma_opt)) options.noise.gaussian_sigma = f.noise_sigma;
  if (Given(f.well_opt)) options.noise.full_well_electrons = f.full_well;
  if (Given(f.read_opt)) options.noise.read_noise_electrons = f.read_noise;
  if (Given(f.seed_opt)) options.noise.seed = f.seed;
  options.Check();
  return options;
}

void EnsureImageExtension(const fs::path& path, const std::string& flag) {
  const std::string ext = LowerExtension(path);
  if (ext != ".png" && ext != ".exr" && ext != ".npy")
    throw Error(path.string() + ": " + flag + " must end in .png, .exr or .npy");
}

void SetPlanning(const std::string& planning, int frames, optics::CodeFrameOptions* options) {
  options->simulation.measure_plans =
      planning == "measure" || (planning == "auto" && frames > kMeasurePlansAbove);
}

// CodedVO's folder name: Codedphasecam-27Linear / Codedphasecam-27Layered.
std::string OutputFolderName(int layers, optics::CodingModel model) {
  return "Codedphasecam-" + std::to_string(layers) +
         (model == optics::CodingModel::kLayered ? "Layered" : "Linear");
}

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// A sequence folder's layers/ must have been rendered for the bank's depths.
void CheckLayerDepths(const RgbdDataset& dataset, const optics::PsfBank& bank) {
  const std::vector<double>& layers = dataset.layer_depths_m;
  if (layers.empty()) return;
  bool same = layers.size() == bank.depths_m.size();
  for (size_t i = 0; same && i < layers.size(); ++i)
    same = std::abs(layers[i] - bank.depths_m[i]) <= 1e-6 * bank.depths_m[i];
  if (!same) {
    ThrowFileError(dataset.root / "camera.json",
                   "layers/ were rendered for " + std::to_string(layers.size()) +
                       " depths (render.layer_depths_m) that differ from the PSF bank's " +
                       std::to_string(bank.depths_m.size()) +
                       "; re-render with --depths-m or use the matching bank");
  }
}

void RunSingle(const BankFlags& bank_flags, const CodeFlags& f, const CommandContext& context) {
  optics::CodeFrameOptions options = ResolveOptions(f);
  const bool layers_only =
      !f.layers.empty() && options.simulation.model == optics::CodingModel::kLayered;
  Ensure(!f.out.empty(), "code: --out is required with --rgb/--depth (or use --dataset)");
  Ensure(layers_only || (!f.rgb.empty() && !f.depth.empty()),
         "code: --rgb and --depth are required (or --layers with --model layered)");
  EnsureImageExtension(f.out, "--out");
  SetPlanning(f.fft_planning, 1, &options);
  const auto start = std::chrono::steady_clock::now();
  const optics::PsfBank bank = ResolveBank(bank_flags);
  optics::CodeFrameFiles files{f.rgb, f.depth, f.layers,
                               fs::path(f.rgb.empty() ? f.layers : f.rgb).stem().string()};
  files.layers_guard_px = f.guard_px;
  files.layers_exposure = f.exposure;
  Ensure(f.guard_px >= 0 && f.exposure > 0,
         "code: --guard-px must be >= 0 and --exposure positive");
  for (const fs::path& p : {files.rgb, files.depth, files.layers}) {
    if (!p.empty() && !fs::exists(p)) ThrowFileError(p, "file not found");
  }
  int width = 0, height = 0;
  optics::ReadFrameSize(files, options, &width, &height);
  const optics::CodedImageSimulator simulator(bank, width, height, options.simulation);
  optics::CodeFrame(simulator, bank, files, options, f.out, f.threads);

  RunRecord record;
  record.info["inputs"] = {{"rgb", f.rgb},
                           {"depth", f.depth},
                           {"layers", f.layers},
                           {"bank", BankInputsJson(bank_flags)}};
  record.info["options"] = options.ToJson();
  record.info["outputs"] = {f.out};
  record.stats = {{"width", width},
                  {"height", height},
                  {"layers", bank.DepthCount()},
                  {"fft_size", simulator.fft_size()},
                  {"used_layer_stack", !f.layers.empty() && layers_only},
                  {"seconds", SecondsSince(start)}};
  const fs::path record_path = fs::path(f.out).replace_extension(".json");
  WriteRunRecord(record_path, context.command_line, record);
  std::printf("codedvo code: %s model, %dx%d, %d layers\nwrote %s\nwrote %s\n",
              optics::CodingModelName(options.simulation.model).c_str(), width, height,
              bank.DepthCount(), f.out.c_str(), record_path.string().c_str());
}

void RunBatch(const BankFlags& bank_flags, const CodeFlags& f, const CommandContext& context) {
  Ensure(f.rgb.empty() && f.depth.empty() && f.layers.empty() && f.out.empty(),
         "code: --dataset cannot be combined with --rgb, --depth, --layers or --out");
  optics::CodeFrameOptions options = ResolveOptions(f);
  const RgbdDataset dataset = ListRgbdFrames(f.dataset, Given(f.scale_opt) ? f.depth_scale : 0);
  options.depth_scale = dataset.depth_scale;
  const std::string ext = "." + f.format;
  const auto start = std::chrono::steady_clock::now();
  const optics::PsfBank bank = ResolveBank(bank_flags);
  const fs::path out_root = f.out_dir.empty() ? fs::path(f.dataset) : fs::path(f.out_dir);
  const std::string folder_name = OutputFolderName(bank.DepthCount(), options.simulation.model);
  const fs::path folder = out_root / folder_name;

  std::vector<const RgbdFrameFiles*> todo;
  int layer_stacks = 0;
  for (const RgbdFrameFiles& frame : dataset.frames) {
    layer_stacks += !frame.layers.empty();
    if (f.overwrite || !fs::exists(folder / (frame.stem + ext))) todo.push_back(&frame);
  }
  const int total = static_cast<int>(dataset.frames.size());
  const int todo_count = static_cast<int>(todo.size());
  int fft_size = 0;
  std::vector<optics::CodeFrameSeconds> stage_seconds(todo.size());  // Per frame.
  if (!todo.empty()) {
    SetPlanning(f.fft_planning, todo_count, &options);
    const bool use_layers = options.simulation.model == optics::CodingModel::kLayered;
    if (use_layers && layer_stacks > 0) CheckLayerDepths(dataset, bank);
    auto files_of = [&](const RgbdFrameFiles& frame) {
      return optics::CodeFrameFiles{
          frame.rgb,  frame.depth,      use_layers ? frame.layers : fs::path(),
          frame.stem, dataset.guard_px, dataset.exposure};
    };
    int width = 0, height = 0;
    optics::ReadFrameSize(files_of(*todo[0]), options, &width, &height);
    const optics::CodedImageSimulator simulator(bank, width, height, options.simulation);
    fft_size = simulator.fft_size();
    const int threads = ResolveThreadCount(f.threads);
    const int frame_threads = std::min(threads, todo_count);
    const int within = std::max(1, threads / frame_threads);
    fs::create_directories(folder);
    ProgressBar progress("code " + folder_name, todo_count, !f.quiet && StderrIsTerminal());
    ParallelFor(todo_count, frame_threads, [&](int i, int) {
      const RgbdFrameFiles& frame = *todo[i];
      stage_seconds[i] = optics::CodeFrame(simulator, bank, files_of(frame), options,
                                           folder / (frame.stem + ext), within);
      progress.Advance();
    });
  }
  const double seconds = SecondsSince(start);
  optics::CodeFrameSeconds stages;  // Summed over frames: thread-seconds when they overlap.
  for (const optics::CodeFrameSeconds& s : stage_seconds) {
    stages.read += s.read;
    stages.simulate += s.simulate;
    stages.write += s.write;
  }
  RunRecord record;
  record.info["inputs"] = {{"dataset", f.dataset},
                           {"layout", dataset.layout},
                           {"frames", total},
                           {"layer_stacks", layer_stacks},
                           {"bank", BankInputsJson(bank_flags)}};
  record.info["options"] = options.ToJson();
  record.info["options"]["threads"] = ResolveThreadCount(f.threads);
  record.info["options"]["format"] = f.format;
  record.info["outputs"] = {folder.string()};
  record.stats = {{"frames_total", total},
                  {"frames_coded", todo_count},
                  {"frames_skipped", total - todo_count},
                  {"layers", bank.DepthCount()},
                  {"fft_size", fft_size},
                  {"seconds", seconds},
                  {"seconds_per_frame", todo_count ? seconds / todo_count : 0.0},
                  {"read_seconds", stages.read},
                  {"simulate_seconds", stages.simulate},
                  {"write_seconds", stages.write}};
  const fs::path record_path = out_root / (folder_name + ".json");
  WriteRunRecord(record_path, context.command_line, record);
  std::printf(
      "codedvo code: %s layout, %d frames: %d coded, %d already done (%.2f s)\n"
      "wrote %s/\nwrote %s\n",
      dataset.layout.c_str(), total, todo_count, total - todo_count, seconds,
      folder.string().c_str(), record_path.string().c_str());
}

}  // namespace

void AddCodeCommand(CLI::App& app, const CommandContext& context) {
  CLI::App* command = app.add_subcommand(
      "code",
      "coded images from all-in-focus RGB + metric depth with a PSF bank. Linear model: I_c = "
      "sum_j (h_j * I) M_j; layered (Ikoma et al. 2021 eq. 5, occlusion-aware). Single frame "
      "(--rgb --depth --out) or a whole dataset (--dataset)");
  auto f = std::make_shared<CodeFlags>();
  command->add_option("--rgb", f->rgb,
                      "all-in-focus colour: PNG 8/16-bit sRGB, EXR linear or .npy float32 HxWx3");
  command->add_option("--depth", f->depth,
                      "metric depth: EXR float metres (channel Z), PNG 16-bit (metres x "
                      "--depth-scale) or .npy float32 HxW metres");
  command->add_option("--layers", f->layers,
                      "layer stack EXR (A.k, R.k G.k B.k per bank layer k); the layered model "
                      "uses it instead of bucketing --depth");
  command->add_option("--out", f->out, "coded image: .png (sRGB), .exr or .npy (linear)");
  command
      ->add_option("--guard-px", f->guard_px,
                   "--layers: guard band of the stack in pixels per side, cropped after coding "
                   "(batch mode: camera.json intrinsics.guard_px)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  command
      ->add_option("--exposure", f->exposure,
                   "--layers: factor from the stack's linear radiance to the output, as rgb/ "
                   "(batch mode: camera.json exposure)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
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
                    "batch mode: recode frames whose output exists (default: skip them)");
  command->add_option("--code-config", f->code_config,
                      "JSON file with model, border, fft_size, colorspace, invalid_depth, "
                      "depth_scale, png_bits, noise {model, sigma, full_well_electrons, "
                      "read_noise_electrons, seed}; flags override it");
  f->model_opt = command->add_option("--model", f->model, "image formation model")
                     ->check(CLI::IsMember({"linear", "layered"}))
                     ->capture_default_str();
  f->border_opt = command->add_option("--border", f->border, "values outside the image")
                      ->check(CLI::IsMember({"zero", "reflect"}))
                      ->capture_default_str();
  f->colorspace_opt =
      command
          ->add_option("--colorspace", f->colorspace,
                       "srgb: linearise 8/16-bit PNG inputs and sRGB-encode PNG outputs; "
                       "srgb-as-linear: blur raw code values like CodedVO")
          ->check(CLI::IsMember({"srgb", "srgb-as-linear"}))
          ->capture_default_str();
  f->invalid_opt = command
                       ->add_option("--invalid-depth", f->invalid_depth,
                                    "depth 0, negative, NaN or inf: error, or map to the far / "
                                    "near layer")
                       ->check(CLI::IsMember({"error", "far", "near"}))
                       ->capture_default_str();
  f->scale_opt = command
                     ->add_option("--depth-scale", f->depth_scale,
                                  "integer depth PNGs: code values per metre (5000 ICL-NUIM/TUM, "
                                  "1000 NYU/CodedVO); batch default: the layout's")
                     ->check(CLI::PositiveNumber)
                     ->capture_default_str();
  f->bits_opt = command->add_option("--png-bits", f->png_bits, "PNG output bits per sample")
                    ->check(CLI::IsMember({8, 16}))
                    ->capture_default_str();
  f->noise_opt = command->add_option("--noise", f->noise, "sensor noise model (default off)")
                     ->check(CLI::IsMember({"none", "gaussian", "poisson-gaussian"}))
                     ->capture_default_str();
  f->sigma_opt = command
                     ->add_option("--noise-sigma", f->noise_sigma,
                                  "gaussian noise: standard deviation, full-scale units (1 = "
                                  "white, linear)")
                     ->capture_default_str();
  f->well_opt = command
                    ->add_option("--full-well-electrons", f->full_well,
                                 "poisson-gaussian noise: electrons at full scale (e-)")
                    ->capture_default_str();
  f->read_opt = command
                    ->add_option("--read-noise-electrons", f->read_noise,
                                 "poisson-gaussian noise: read noise standard deviation (e-)")
                    ->capture_default_str();
  f->seed_opt =
      command->add_option("--seed", f->seed, "noise seed; noise depends only on (seed, frame stem)")
          ->capture_default_str();
  f->fft_opt = command
                   ->add_option("--fft-size", f->fft_size,
                                "tile FFT size in pixels (0: automatic, 64 for 23x23 PSFs)")
                   ->check(CLI::NonNegativeNumber)
                   ->capture_default_str();
  command
      ->add_option("--fft-planning", f->fft_planning,
                   "FFTW planning: estimate, measure (about 1 s more, faster frames), or auto "
                   "(measure for batches of more than 20 frames)")
      ->check(CLI::IsMember({"auto", "estimate", "measure"}))
      ->capture_default_str();
  command
      ->add_option("--threads", f->threads,
                   "threads (0: all cores); batch mode runs frames in parallel")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  command->add_flag("--quiet", f->quiet, "no progress bar");
  auto bank_flags = AddBankFlags(command, /*allow_bank=*/true);
  command->callback([bank_flags, f, &context] {
    if (!f->dataset.empty()) {
      RunBatch(*bank_flags, *f, context);
    } else {
      RunSingle(*bank_flags, *f, context);
    }
  });
}

}  // namespace codedvo::apps
