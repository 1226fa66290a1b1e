// The PSF-bank flags of `codedvo psf` and `codedvo code`: mask inputs, --config and one flag
// per optics parameter, millimetres and nanometres converted to metres here (docs/design.md: units
// other than SI appear only at the CLI, in the flag's name).
#include "apps/bank_flags.h"

#include <CLI/CLI.hpp>

#include <memory>

#include "apps/option_flags.h"
#include "core/error.h"
#include "core/json_fields.h"
#include "optics/bank_source.h"

namespace codedvo::apps {

struct BankFlags {
  bool allow_bank = false;
  optics::BankSource source;           // Filled by the mask flags except the basis:
  std::string zernike_basis = "noll";  // parsed into source after parsing.
  std::string config;

  // The optics parameters' flags (OpticsOptions::Table()).
  std::unique_ptr<OptionFlags<optics::OpticsOptions>> optics;
};

namespace {

void AddMaskFlags(CLI::App* command, BankFlags* flags) {
  if (flags->allow_bank) {
    command
        ->add_option("--bank", flags->source.bank,
                     "PSF bank file to load (.exr with its depths, or CodedVO's .npy "
                     "(D, K, K, 3) whose depths come from the depth flags); instead of a mask")
        ->type_name("FILE");
  }
  command
      ->add_option("--height-map", flags->source.height_map,
                   "phase-mask height map: text, N x N numbers in metres (N = "
                   "--pupil-samples)")
      ->type_name("FILE");
  command
      ->add_option("--zernike", flags->source.zernike,
                   "Zernike coefficients of the mask in metres, one per line (see "
                   "--zernike-basis)")
      ->type_name("FILE");
  command
      ->add_option("--zernike-basis", flags->zernike_basis,
                   "noll: coefficient i multiplies the Noll polynomial Z_{i+1} (first = piston), "
                   "h = sum a Z on the unit disc; phasecam3d: PhaseCam3D's sampled basis "
                   "(--zernike-basis-file), h = max(0, u2 a + reference wavelength)")
      ->check(CLI::IsMember(EnumNames(optics::kZernikeBasisNames)))
      ->capture_default_str();
  command
      ->add_option("--zernike-basis-file", flags->source.zernike_basis_file,
                   "PhaseCam3D basis text file (N^2 rows, one column per mode), e.g. "
                   "zernike_basis_u2.txt; needed with --zernike-basis phasecam3d")
      ->type_name("FILE");
  command
      ->add_option("--aperture", flags->source.aperture,
                   "aperture transmission: text, N x N values in [0, 1] (default: the disc "
                   "r <= 1 on the pupil grid)")
      ->type_name("FILE");
  command
      ->add_option("--pixel-pitch-ratio", flags->source.pixel_pitch_ratio,
                   "sensor pixel pitch over the bank's, >= 1: each kernel integrated over pixels "
                   "this many times larger (a camera with the bank's lens and field of view but "
                   "fewer pixels, e.g. 4 for 160x120 frames with the paper's 640x480 bank)")
      ->capture_default_str();
  command
      ->add_option("--config", flags->config,
                   "JSON file of optics parameters (keys as in the run record's "
                   "options.optics, SI units); flags override it; an unknown key is an error")
      ->type_name("FILE");
}

// Applies the given per-parameter flags on top of options. A depth-range flag replaces
// explicit depths from the config file.
void ApplyParameterFlags(const BankFlags& f, optics::OpticsOptions* o) {
  const auto& flags = *f.optics;
  if (flags.Given("depth_min_m") || flags.Given("depth_max_m") || flags.Given("depth_count"))
    o->depths_m.clear();
  flags.Apply(o);
}

// The bank source the flags name, checked; a conflict names the flags.
optics::BankSource Source(const BankFlags& flags) {
  optics::BankSource source = flags.source;
  source.zernike_basis =
      ParseEnum(optics::kZernikeBasisNames, flags.zernike_basis, "zernike basis");
  try {
    source.Check(flags.allow_bank);
  } catch (const Error& e) {
    throw Error(std::string(e.what()) + " (flags: " + (flags.allow_bank ? "--bank, " : "") +
                "--height-map, --zernike, --zernike-basis, --zernike-basis-file, --aperture, "
                "--pixel-pitch-ratio)");
  }
  return source;
}

}  // namespace

std::shared_ptr<BankFlags> AddBankFlags(CLI::App* command, bool allow_bank) {
  auto flags = std::make_shared<BankFlags>();
  flags->allow_bank = allow_bank;
  AddMaskFlags(command, flags.get());
  flags->optics =
      std::make_unique<OptionFlags<optics::OpticsOptions>>(command, optics::OpticsOptions::Table());
  return flags;
}

optics::OpticsOptions ResolveOpticsOptions(const BankFlags& flags) {
  optics::OpticsOptions options;
  if (!flags.config.empty()) {
    options = optics::OpticsOptions::FromJson(ReadJsonFile(flags.config), flags.config);
  }
  ApplyParameterFlags(flags, &options);
  options.Check();
  return options;
}

optics::PsfBank ResolveBank(const BankFlags& flags) {
  const optics::BankSource source = Source(flags);
  return optics::ResolveBank(source, ResolveOpticsOptions(flags));
}

nlohmann::json BankInputsJson(const BankFlags& flags) {
  nlohmann::json inputs = Source(flags).ToJson();
  if (!flags.config.empty()) inputs["config"] = flags.config;
  return inputs;
}

}  // namespace codedvo::apps
