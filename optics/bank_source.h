// Where a PSF bank comes from: a bank file (.exr with its depths, or CodedVO's .npy whose depths
// come from the optics options), or a phase mask (a height map, or Zernike coefficients in the
// Noll or PhaseCam3D basis) and an aperture, from which psf.h computes the bank. Shared by
// `codedvo psf`, `codedvo code`, the golden generator and the tests.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "optics/optics_options.h"
#include "optics/phase_mask.h"
#include "optics/psf_bank.h"
#include "optics/zernike.h"  // ZernikeBasisKind and its names.

namespace codedvo::optics {

struct BankSource {
  std::string bank;                                          // PSF bank file; instead of a mask.
  std::string height_map;                                    // Height-map text file, N x N metres.
  std::string zernike;                                       // Zernike coefficients file, metres.
  ZernikeBasisKind zernike_basis = ZernikeBasisKind::kNoll;  // Basis of zernike.
  std::string zernike_basis_file;                            // PhaseCam3D basis (kPhaseCam3D only).
  std::string aperture;                                      // Aperture text file; empty: a disc.
  // Sensor pixel pitch over the bank's sample pitch: > 1 integrates the kernels over larger
  // pixels (psf_resample.h), for a camera with the lens and field of view of the bank's but
  // fewer pixels. 1: the kernels as loaded or computed.
  double pixel_pitch_ratio = 1.0;

  // True when a phase mask is named (height_map or zernike).
  bool HasMask() const;
  // Throws codedvo::Error naming the fields that conflict or are missing: neither a bank nor a
  // mask, a bank and a mask, height_map and zernike, a basis file that does not fit the basis,
  // or a pixel_pitch_ratio below 1. allow_bank false: a bank file is not accepted.
  void Check(bool allow_bank) const;
  // The files and choices named, for run records (empty fields left out).
  nlohmann::json ToJson() const;
};

// A phase mask on the pupil grid.
struct MaskMaps {
  PupilMap height_m;  // Height map, metres.
  PupilMap aperture;  // Transmission in [0, 1].
};

// The mask's height map and aperture on options' pupil grid. Throws naming the file or field
// at fault.
MaskMaps ResolveMask(const BankSource& source, const OpticsOptions& options);

// The bank the source describes: loaded (an .npy takes its depths and wavelengths from
// options) or computed from the mask, then resampled to pixel_pitch_ratio. Throws naming the
// file or field at fault.
PsfBank ResolveBank(const BankSource& source, const OpticsOptions& options);

// The golden bank (tests/golden/fisher_bank.exr, `make golden`): PhaseCam3D's Fisher mask,
// reference_dir/phasecam3d/FisherMask_HeightMap.txt, with the default optics and a circular
// aperture. Its provenance names the mask by file name only, so the golden does not depend on
// where the checkout is.
PsfBank FisherGoldenBank(const std::string& reference_dir);

}  // namespace codedvo::optics
