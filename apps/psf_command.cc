// codedvo psf: the PSF bank of a phase mask (optics/psf.h), written as a multi-part EXR and
// optionally CodedVO's .npy and a contact sheet, with a JSON run record next to --out. A loaded
// bank (--bank) is converted instead of computed.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "apps/bank_flags.h"
#include "apps/commands.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/run_record.h"
#include "optics/psf_bank_io.h"

namespace codedvo::apps {
namespace {

namespace fs = std::filesystem;

struct PsfCommandFlags {
  std::string out;
  std::string npy;
  std::string sheet;
  optics::ContactSheetOptions sheet_options;
};

void EnsureExtension(const std::string& path, const std::string& flag,
                     const std::vector<std::string>& allowed) {
  const std::string ext = LowerExtension(path);
  if (std::find(allowed.begin(), allowed.end(), ext) != allowed.end()) return;
  std::string list;
  for (const std::string& a : allowed)
    list += (list.empty() ? "" : " or ") + a;
  throw Error(path + ": " + flag + " must end in " + list);
}

// Per-layer figures for the run record: depth, sums and peaks per channel.
nlohmann::json BankStats(const optics::PsfBank& bank) {
  nlohmann::json layers = nlohmann::json::array();
  double peak = 0;
  for (int d = 0; d < bank.DepthCount(); ++d) {
    std::array<double, 3> sums{}, peaks{};
    for (int c = 0; c < 3; ++c) {
      sums[c] = bank.Sum(d, c);
      for (int r = 0; r < bank.kernel_size; ++r) {
        for (int col = 0; col < bank.kernel_size; ++col)
          peaks[c] = std::max(peaks[c], static_cast<double>(bank.At(d, r, col, c)));
      }
      peak = std::max(peak, peaks[c]);
    }
    layers.push_back({{"depth_m", bank.depths_m[d]}, {"sum_rgb", sums}, {"peak_rgb", peaks}});
  }
  return {{"depth_count", bank.DepthCount()},
          {"kernel_size", bank.kernel_size},
          {"peak", peak},
          {"layers", layers}};
}

void RunPsf(const BankFlags& bank_flags, const PsfCommandFlags& flags,
            const CommandContext& context) {
  // Check every output name before any work, so a bad name writes nothing.
  EnsureExtension(flags.out, "--out", {".exr"});
  if (!flags.npy.empty()) EnsureExtension(flags.npy, "--npy", {".npy"});
  if (!flags.sheet.empty()) EnsureExtension(flags.sheet, "--sheet", {".png"});
  flags.sheet_options.Check();

  const optics::OpticsOptions options = ResolveOpticsOptions(bank_flags);
  const optics::PsfBank bank = ResolveBank(bank_flags);

  // The bank, its copies and the record are committed together: a failure writes none.
  AtomicFileSet files;
  std::vector<std::string> written;
  files.Write(flags.out, [&](const fs::path& temp) { optics::WritePsfBankExr(temp, bank); });
  written.push_back(flags.out);
  if (!flags.npy.empty()) {
    files.Write(flags.npy, [&](const fs::path& temp) { optics::WritePsfBankNpy(temp, bank); });
    written.push_back(flags.npy);
  }
  if (!flags.sheet.empty()) {
    files.Write(flags.sheet, [&](const fs::path& temp) {
      optics::WritePsfContactSheet(temp, bank, flags.sheet_options);
    });
    written.push_back(flags.sheet);
  }
  RunRecord record;
  record.stage = "psf";
  record.inputs = BankInputsJson(bank_flags);
  record.options = {{"optics", options.ToJson()},
                    {"sheet_scale", flags.sheet_options.scale},
                    {"sheet_gap", flags.sheet_options.gap}};
  record.inputs["bank_parameters"] = bank.parameters;
  record.outputs = written;
  record.stats = BankStats(bank);
  const std::filesystem::path record_path =
      std::filesystem::path(flags.out).replace_extension(".json");
  files.Write(record_path,
              [&](const fs::path& temp) { WriteRunRecord(temp, context.command_line, record); });
  files.Commit();
  written.push_back(record_path.string());
  std::printf("codedvo psf: %d depth layers, %dx%d kernels, peak %.6g\n", bank.DepthCount(),
              bank.kernel_size, bank.kernel_size, record.stats["peak"].get<double>());
  for (const std::string& path : written)
    std::printf("wrote %s\n", path.c_str());
}

}  // namespace

void AddPsfCommand(CLI::App& app, const CommandContext& context) {
  CLI::App* command = app.add_subcommand(
      "psf",
      "PSF bank of a phase mask: h_d = |F(A exp(i(phi_DF(d) + phi_M)))|^2 per depth and "
      "colour (PhaseCam3D discretisation); --bank converts an existing bank instead");
  auto bank_flags = AddBankFlags(command, /*allow_bank=*/true);
  auto flags = std::make_shared<PsfCommandFlags>();
  command->add_option("--out", flags->out, "output bank, multi-part EXR (.exr)")
      ->type_name("FILE")
      ->required();
  command->add_option("--npy", flags->npy, "also write CodedVO's float32 (D, K, K, 3) .npy")
      ->type_name("FILE");
  command
      ->add_option("--sheet", flags->sheet,
                   "also write a contact sheet PNG: columns = depths (near to far), rows = R, "
                   "G, B, each tile normalised to its own maximum")
      ->type_name("FILE");
  command
      ->add_option("--sheet-scale", flags->sheet_options.scale,
                   "contact sheet: pixels per kernel sample")
      ->capture_default_str();
  command
      ->add_option("--sheet-gap", flags->sheet_options.gap, "contact sheet: pixels between tiles")
      ->capture_default_str();
  command->callback([bank_flags, flags, &context] { RunPsf(*bank_flags, *flags, context); });
}

}  // namespace codedvo::apps
