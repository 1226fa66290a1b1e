// PSF bank files.
//  - EXR (.exr): multi-part, one part per depth layer (part name "depth_NN"), each K x K with
//    float32 channels R, G, B (zip compression). Each part's header holds
//    codedvo:depth_m (double, metres), codedvo:layer (int), codedvo:wavelengths_m (JSON array,
//    metres, of R, G, B) and codedvo:parameters (JSON object: optics options and mask
//    provenance).
//  - NumPy (.npy): CodedVO's layout, float32 (D, K, K, 3); depths are not stored and come from
//    the optics options.
// Readers validate the dtype, the rank, odd square kernels, 3 channels and finite values, and
// every error names the file.
#pragma once

#include <filesystem>
#include <vector>

#include "core/npy.h"
#include "optics/psf_bank.h"

namespace codedvo::optics {

// Writes bank as a multi-part EXR, atomically. Throws naming the file on failure.
void WritePsfBankExr(const std::filesystem::path& path, const PsfBank& bank);

// Writes bank as CodedVO's float32 (D, K, K, 3) .npy, atomically.
void WritePsfBankNpy(const std::filesystem::path& path, const PsfBank& bank);

// Writes by extension (.exr or .npy).
void WritePsfBank(const std::filesystem::path& path, const PsfBank& bank);

// Reads a bank by extension. An .exr carries its depths; an .npy takes fallback_depths_m, and a
// layer count different from fallback_depths_m.size() is an error saying so. Throws naming the
// file for a missing, corrupt or invalid bank.
PsfBank ReadPsfBank(const std::filesystem::path& path,
                    const std::vector<double>& fallback_depths_m);

// Validates an array as a (D, K, K, 3) bank with the given depths (see ReadPsfBank).
PsfBank PsfBankFromArray(NpyArray array, const std::vector<double>& depths_m,
                         const std::filesystem::path& path);

// Contact-sheet layout.
struct ContactSheetOptions {
  int scale = 4;  // Each kernel sample becomes scale x scale pixels (>= 1).
  int gap = 2;    // Pixels between tiles and around the sheet (>= 0).

  // Throws codedvo::Error unless scale >= 1 and gap >= 0.
  void Check() const;
};

// Writes a greyscale PNG with one tile per depth (columns, near to far) and channel (rows R, G,
// B), each tile divided by its own maximum (linear, no gamma), on a mid-grey background,
// atomically.
void WritePsfContactSheet(const std::filesystem::path& path, const PsfBank& bank,
                          const ContactSheetOptions& options = {});

}  // namespace codedvo::optics
