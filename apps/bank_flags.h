// CLI flags that choose a PSF bank: load one (--bank) or compute one from a phase mask
// (--height-map / --zernike) with optics parameters from --config and flags. Shared by
// `codedvo psf` and `codedvo code`. Precedence: defaults < --config file < per-parameter flags.
#pragma once

#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "optics/optics_options.h"
#include "optics/phase_mask.h"
#include "optics/psf_bank.h"

namespace CLI {
class App;
}

namespace codedvo::apps {

struct BankFlags;  // Defined in bank_flags.cc.

// Registers the mask, aperture and optics-parameter flags on command (each with unit and
// default in its help) and returns the storage they fill. allow_bank adds --bank FILE.
std::shared_ptr<BankFlags> AddBankFlags(CLI::App* command, bool allow_bank);

// The optics parameters: defaults, overridden by --config FILE (JSON OpticsOptions; an unknown
// key is an error naming it), overridden by the per-parameter flags. Checked.
optics::OpticsOptions ResolveOpticsOptions(const BankFlags& flags);

// True when the flags name a phase mask (--height-map or --zernike).
bool HasMask(const BankFlags& flags);

// A phase mask on the pupil grid.
struct MaskMaps {
  optics::PupilMap height_m;  // Height map, metres.
  optics::PupilMap aperture;  // Transmission in [0, 1].
};

// The mask's height map (--height-map, or --zernike with --zernike-basis) and the aperture
// (circular, or --aperture FILE) on options' pupil grid. Throws naming the file or flag at
// fault, e.g. when no mask was given.
MaskMaps ResolveMask(const BankFlags& flags, const optics::OpticsOptions& options);

// The bank the flags describe: loaded (.npy/.exr; an .npy takes its depths from the optics
// parameters) or computed. Throws codedvo::Error naming the file or flag at fault, e.g. when
// neither a bank nor a mask was given.
optics::PsfBank ResolveBank(const BankFlags& flags);

// The files and choices the flags name, for run records.
nlohmann::json BankInputsJson(const BankFlags& flags);

}  // namespace codedvo::apps
