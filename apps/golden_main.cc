// codedvo_golden: regenerates the golden PSF banks in tests/golden/ (`make golden`) and prints
// what changed against the files already there. Golden: the bank of PhaseCam3D's Fisher mask
// (FisherMask_HeightMap.txt) with the default optics, as a multi-part EXR. A bank is rewritten
// only when its values, depths or parameters changed, so unchanged goldens stay byte-identical.
// Like apps/main.cc this entry point catches errors, prints one line and exits non-zero.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "core/error.h"
#include "optics/bank_source.h"
#include "optics/phase_mask.h"
#include "optics/psf.h"
#include "optics/psf_bank_io.h"

#ifndef CODEDVO_SHARED_DIR
#define CODEDVO_SHARED_DIR "../shared"
#endif

namespace codedvo::apps {
namespace {

// Prints the per-layer max |delta| of fresh against old (relative to the layer's peak) and
// returns whether anything differs.
bool ReportChanges(const optics::PsfBank& fresh, const optics::PsfBank& old) {
  if (fresh.depths_m != old.depths_m || fresh.kernel_size != old.kernel_size) {
    std::printf("  layout changed: %d -> %d layers, kernel %d -> %d\n", old.DepthCount(),
                fresh.DepthCount(), old.kernel_size, fresh.kernel_size);
    return true;
  }
  bool changed = fresh.parameters != old.parameters || fresh.wavelengths_m != old.wavelengths_m;
  if (changed) std::printf("  parameters changed\n");
  const size_t layer = static_cast<size_t>(fresh.kernel_size) * fresh.kernel_size * 3;
  for (int d = 0; d < fresh.DepthCount(); ++d) {
    double delta = 0, peak = 0;
    for (size_t i = d * layer; i < (d + 1) * layer; ++i) {
      delta = std::max(delta, static_cast<double>(std::abs(fresh.values[i] - old.values[i])));
      peak = std::max(peak, static_cast<double>(old.values[i]));
    }
    if (delta > 0) {
      std::printf("  layer %2d (%.4f m): max |delta| = %.3g (%.3g x peak)\n", d, fresh.depths_m[d],
                  delta, delta / peak);
      changed = true;
    }
  }
  return changed;
}

void Regenerate(const std::filesystem::path& golden_dir, const std::filesystem::path& shared_dir) {
  const optics::PsfBank fresh = optics::FisherGoldenBank((shared_dir / "reference").string());

  const std::filesystem::path target = golden_dir / "fisher_bank.exr";
  std::printf("%s:\n", target.string().c_str());
  if (std::filesystem::exists(target)) {
    const optics::PsfBank old = optics::ReadPsfBank(target, {});
    if (!ReportChanges(fresh, old)) {
      std::printf("  unchanged\n");
      return;
    }
  } else {
    std::printf("  new\n");
  }
  optics::WritePsfBankExr(target, fresh);
  std::printf("  wrote %s (%d layers, %d x %d)\n", target.string().c_str(), fresh.DepthCount(),
              fresh.kernel_size, fresh.kernel_size);
}

}  // namespace
}  // namespace codedvo::apps

int main(int argc, char** argv) {
  CLI::App app{"codedvo_golden: regenerate the golden PSF banks and print what changed",
               "codedvo_golden"};
  std::string golden_dir;
  std::string shared_dir = CODEDVO_SHARED_DIR;
  app.add_option("dir", golden_dir, "golden folder (tests/golden)")->required();
  app.add_option("--shared", shared_dir, "shared data folder holding reference/")
      ->capture_default_str();
  try {
    app.parse(argc, argv);
    codedvo::apps::Regenerate(golden_dir, shared_dir);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "codedvo_golden: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
