// CLI flags that choose a PSF bank: load one (--bank) or compute one from a phase mask
// (--height-map / --zernike) with optics parameters from --config and flags. Shared by
// `codedvo psf` and `codedvo code`. Precedence: defaults < --config file < per-parameter flags.
#pragma once

#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "optics/optics_options.h"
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

// The bank the flags describe (optics/bank_source.h): loaded (.npy/.exr; an .npy takes its
// depths from the optics parameters) or computed. Throws codedvo::Error naming the file, or the
// fields and flags at fault, e.g. when neither a bank nor a mask was given.
optics::PsfBank ResolveBank(const BankFlags& flags);

// The files and choices the flags name, for run records.
nlohmann::json BankInputsJson(const BankFlags& flags);

}  // namespace codedvo::apps
