// The PSF-bank flags of `codedvo psf` and `codedvo code`: mask inputs, --config and one flag
// per optics parameter, millimetres and nanometres converted to metres here (docs/design.md: units
// other than SI appear only at the CLI, in the flag's name).
#include "apps/bank_flags.h"

#include <CLI/CLI.hpp>

#include <sstream>
#include <vector>

#include "core/error.h"
#include "core/image_io.h"
#include "core/json_fields.h"
#include "optics/psf.h"
#include "optics/psf_bank_io.h"
#include "optics/zernike.h"

namespace codedvo::apps {

struct BankFlags {
  bool allow_bank = false;
  std::string bank;
  std::string height_map;
  std::string zernike;
  std::string zernike_basis = "noll";
  std::string zernike_basis_file;
  std::string aperture;
  std::string config;

  // Per-parameter flag storage, in the flags' units; applied only when the flag was given.
  std::vector<double> wavelengths_nm;
  double reference_wavelength_nm = 0;
  double refractive_index = 0;
  double focal_length_mm = 0;
  double f_number = 0;
  double focus_distance_m = 0;
  double depth_min_m = 0;
  double depth_max_m = 0;
  int depth_count = 0;
  std::vector<double> depths_m;
  std::vector<int> grid_sizes;
  int pupil_samples = 0;
  double pupil_extent = 0;
  int kernel_size = 0;

  // The parameter options, to tell whether each was given.
  CLI::Option* wavelengths_option = nullptr;
  CLI::Option* reference_wavelength_option = nullptr;
  CLI::Option* refractive_index_option = nullptr;
  CLI::Option* focal_length_option = nullptr;
  CLI::Option* f_number_option = nullptr;
  CLI::Option* focus_distance_option = nullptr;
  CLI::Option* depth_min_option = nullptr;
  CLI::Option* depth_max_option = nullptr;
  CLI::Option* depth_count_option = nullptr;
  CLI::Option* depths_option = nullptr;
  CLI::Option* grid_sizes_option = nullptr;
  CLI::Option* pupil_samples_option = nullptr;
  CLI::Option* pupil_extent_option = nullptr;
  CLI::Option* kernel_size_option = nullptr;
};

namespace {

bool Given(const CLI::Option* option) {
  return option != nullptr && option->count() > 0;
}

std::string Number(double value) {
  std::ostringstream text;
  text << value;
  return text.str();
}

void AddMaskFlags(CLI::App* command, BankFlags* flags) {
  if (flags->allow_bank) {
    command
        ->add_option("--bank", flags->bank,
                     "PSF bank file to load (.exr with its depths, or CodedVO's .npy "
                     "(D, K, K, 3) whose depths come from the depth flags); instead of a mask")
        ->type_name("FILE");
  }
  command
      ->add_option("--height-map", flags->height_map,
                   "phase-mask height map: text, N x N numbers in metres (N = "
                   "--pupil-samples)")
      ->type_name("FILE");
  command
      ->add_option("--zernike", flags->zernike,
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
      ->add_option("--zernike-basis-file", flags->zernike_basis_file,
                   "PhaseCam3D basis text file (N^2 rows, one column per mode), e.g. "
                   "zernike_basis_u2.txt; needed with --zernike-basis phasecam3d")
      ->type_name("FILE");
  command
      ->add_option("--aperture", flags->aperture,
                   "aperture transmission: text, N x N values in [0, 1] (default: the disc "
                   "r <= 1 on the pupil grid)")
      ->type_name("FILE");
  command
      ->add_option("--config", flags->config,
                   "JSON file of optics parameters (keys as in the run record's "
                   "options.optics, SI units); flags override it; an unknown key is an error")
      ->type_name("FILE");
}

void AddParameterFlags(CLI::App* command, BankFlags* flags) {
  const optics::OpticsOptions d;
  flags->wavelengths_option = command
                                  ->add_option("--wavelengths-nm", flags->wavelengths_nm,
                                               "wavelengths of R, G, B in nanometres [default: " +
                                                   Number(d.wavelengths_m[0] * 1e9) + " " +
                                                   Number(d.wavelengths_m[1] * 1e9) + " " +
                                                   Number(d.wavelengths_m[2] * 1e9) + "]")
                                  ->expected(3);
  flags->reference_wavelength_option = command->add_option(
      "--reference-wavelength-nm", flags->reference_wavelength_nm,
      "wavelength at which the defocus phase is defined, nanometres [default: " +
          Number(d.reference_wavelength_m * 1e9) + "]");
  flags->refractive_index_option = command->add_option(
      "--refractive-index", flags->refractive_index,
      "refractive index of the mask material [default: " + Number(d.refractive_index) + "]");
  flags->focal_length_option = command->add_option(
      "--focal-length-mm", flags->focal_length_mm,
      "lens focal length f, millimetres [default: " + Number(d.focal_length_m * 1e3) + "]");
  flags->f_number_option = command->add_option(
      "--f-number", flags->f_number,
      "f-number N; aperture radius = f / (2 N) [default: " + Number(d.f_number) + "]");
  flags->focus_distance_option = command->add_option(
      "--focus-distance-m", flags->focus_distance_m,
      "distance the lens is focused at, metres [default: " + Number(d.focus_distance_m) + "]");
  flags->depth_min_option =
      command->add_option("--depth-min-m", flags->depth_min_m,
                          "nearest depth sample, metres [default: " + Number(d.depth_min_m) + "]");
  flags->depth_max_option =
      command->add_option("--depth-max-m", flags->depth_max_m,
                          "farthest depth sample, metres [default: " + Number(d.depth_max_m) + "]");
  flags->depth_count_option =
      command->add_option("--depth-count", flags->depth_count,
                          "number of depth samples, linspace(min, max, count) [default: " +
                              std::to_string(d.depth_count) + "]");
  flags->depths_option = command->add_option(
      "--depths-m", flags->depths_m,
      "explicit, increasing depth samples in metres (overrides min/max/count) [default: none]");
  flags->grid_sizes_option =
      command
          ->add_option("--grid-sizes", flags->grid_sizes,
                       "FFT grid per channel R G B, samples (pupil zero-padded to it) [default: " +
                           std::to_string(d.grid_sizes[0]) + " " + std::to_string(d.grid_sizes[1]) +
                           " " + std::to_string(d.grid_sizes[2]) + "]")
          ->expected(3);
  flags->pupil_samples_option = command->add_option(
      "--pupil-samples", flags->pupil_samples,
      "pupil grid samples per side, N [default: " + std::to_string(d.pupil_samples) + "]");
  flags->pupil_extent_option = command->add_option(
      "--pupil-extent", flags->pupil_extent,
      "pupil grid half-width, aperture radii [default: " + Number(d.pupil_extent) + "]");
  flags->kernel_size_option = command->add_option(
      "--kernel-size", flags->kernel_size,
      "PSF kernel side after centre crop, odd, pixels [default: " + std::to_string(d.kernel_size) +
          "]");
}

// Applies the given per-parameter flags on top of options.
void ApplyParameterFlags(const BankFlags& f, optics::OpticsOptions* o) {
  if (Given(f.wavelengths_option)) {
    for (int c = 0; c < 3; ++c)
      o->wavelengths_m[c] = f.wavelengths_nm[c] * 1e-9;
  }
  if (Given(f.reference_wavelength_option))
    o->reference_wavelength_m = f.reference_wavelength_nm * 1e-9;
  if (Given(f.refractive_index_option)) o->refractive_index = f.refractive_index;
  if (Given(f.focal_length_option)) o->focal_length_m = f.focal_length_mm * 1e-3;
  if (Given(f.f_number_option)) o->f_number = f.f_number;
  if (Given(f.focus_distance_option)) o->focus_distance_m = f.focus_distance_m;
  // A range flag replaces explicit depths from the config file.
  if (Given(f.depth_min_option) || Given(f.depth_max_option) || Given(f.depth_count_option)) {
    o->depths_m.clear();
  }
  if (Given(f.depth_min_option)) o->depth_min_m = f.depth_min_m;
  if (Given(f.depth_max_option)) o->depth_max_m = f.depth_max_m;
  if (Given(f.depth_count_option)) o->depth_count = f.depth_count;
  if (Given(f.depths_option)) o->depths_m = f.depths_m;
  if (Given(f.grid_sizes_option)) {
    for (int c = 0; c < 3; ++c)
      o->grid_sizes[c] = f.grid_sizes[c];
  }
  if (Given(f.pupil_samples_option)) o->pupil_samples = f.pupil_samples;
  if (Given(f.pupil_extent_option)) o->pupil_extent = f.pupil_extent;
  if (Given(f.kernel_size_option)) o->kernel_size = f.kernel_size;
}

optics::PupilMap ResolveHeightMap(const BankFlags& flags, const optics::OpticsOptions& options) {
  if (!flags.height_map.empty())
    return optics::ReadHeightMap(flags.height_map, options.pupil_samples);
  const std::vector<double> coefficients = optics::ReadZernikeCoefficients(flags.zernike);
  optics::PupilMap map;
  if (ParseEnum(optics::kZernikeBasisNames, flags.zernike_basis, "zernike basis") ==
      optics::ZernikeBasisKind::kNoll) {
    Ensure(flags.zernike_basis_file.empty(),
           "--zernike-basis-file needs --zernike-basis phasecam3d (noll polynomials are computed)");
    map = optics::HeightMapFromNoll(coefficients, options.pupil_samples, options.pupil_extent);
  } else {
    Ensure(!flags.zernike_basis_file.empty(),
           "--zernike-basis phasecam3d needs --zernike-basis-file FILE (e.g. "
           "zernike_basis_u2.txt)");
    const optics::ZernikeBasis basis =
        optics::ReadZernikeBasis(flags.zernike_basis_file, options.pupil_samples);
    map = optics::HeightMapFromPhaseCam3D(coefficients, basis, options.reference_wavelength_m);
  }
  map.provenance["file"] = flags.zernike;
  return map;
}

}  // namespace

std::shared_ptr<BankFlags> AddBankFlags(CLI::App* command, bool allow_bank) {
  auto flags = std::make_shared<BankFlags>();
  flags->allow_bank = allow_bank;
  AddMaskFlags(command, flags.get());
  AddParameterFlags(command, flags.get());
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

bool HasMask(const BankFlags& flags) {
  return !flags.height_map.empty() || !flags.zernike.empty();
}

MaskMaps ResolveMask(const BankFlags& flags, const optics::OpticsOptions& options) {
  Ensure(!(flags.height_map.empty() && flags.zernike.empty()),
         "no phase mask: give --height-map FILE or --zernike FILE");
  Ensure(flags.height_map.empty() || flags.zernike.empty(),
         "give either --height-map or --zernike, not both");
  MaskMaps maps;
  maps.height_m = ResolveHeightMap(flags, options);
  maps.aperture = flags.aperture.empty()
                      ? optics::CircularAperture(options.pupil_samples, options.pupil_extent)
                      : optics::ReadAperture(flags.aperture, options.pupil_samples);
  return maps;
}

optics::PsfBank ResolveBank(const BankFlags& flags) {
  const optics::OpticsOptions options = ResolveOpticsOptions(flags);
  if (!flags.bank.empty()) {
    Ensure(!HasMask(flags) && flags.aperture.empty(),
           "give either --bank or a phase mask (--height-map/--zernike/--aperture), not both");
    optics::PsfBank bank = optics::ReadPsfBank(flags.bank, options.DepthsM());
    if (LowerExtension(flags.bank) == ".npy") {
      // CodedVO's .npy stores only values: its depths and wavelengths are the options'.
      bank.wavelengths_m = options.wavelengths_m;
      bank.parameters["optics"] = options.ToJson();
    }
    return bank;
  }
  if (!HasMask(flags)) {
    throw Error(flags.allow_bank
                    ? "no PSF bank: give --bank FILE, --height-map FILE or --zernike FILE"
                    : "no phase mask: give --height-map FILE or --zernike FILE");
  }
  const MaskMaps maps = ResolveMask(flags, options);
  return optics::ComputePsfBank(maps.height_m, maps.aperture, options);
}

nlohmann::json BankInputsJson(const BankFlags& flags) {
  nlohmann::json inputs = nlohmann::json::object();
  auto put = [&](const char* key, const std::string& value) {
    if (!value.empty()) inputs[key] = value;
  };
  put("bank", flags.bank);
  put("height_map", flags.height_map);
  put("zernike", flags.zernike);
  if (!flags.zernike.empty()) inputs["zernike_basis"] = flags.zernike_basis;
  put("zernike_basis_file", flags.zernike_basis_file);
  put("aperture", flags.aperture);
  put("config", flags.config);
  return inputs;
}

}  // namespace codedvo::apps
