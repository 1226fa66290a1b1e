// PSFs of a phase-mask camera by Fourier optics (PhaseCam3D, Wu et al. 2019, eqs. 1-3):
//   h_d = |F{ A exp(i (phi_DF(d) + phi_M)) }|^2,
// discretised exactly as PhaseCam3D's gen_PSFs (see ../shared/reference/README.md):
//   phase_c(x, y) = 2 pi / lambda_c (n - 1) h(x, y) + Phi(d) r^2 lambda_ref / lambda_c,
//   the N x N pupil zero-padded (centred) to the channel's grid N_c (31 / 27 / 23 for R / G / B),
//   PSF = fftshift(|FFT2(pupil)|^2) / (N_c^2 sum A^2)   (forward FFT, e^{-i 2 pi k x / N_c}),
//   centre-cropped to K x K about the zero-frequency sample (index N_c / 2).
// By Parseval the uncropped PSF sums to 1. Row = pupil/image y, column = x.
#pragma once

#include <vector>

#include "optics/optics_options.h"
#include "optics/phase_mask.h"
#include "optics/psf_bank.h"

namespace codedvo::optics {

// The pupil phase in radians of height map h (metres) for wavelength_m at defocus defocus_rad
// (Phi, radians at the pupil rim at reference_wavelength_m); r^2 on the grid
// linspace(-pupil_extent, pupil_extent, N).
std::vector<double> PupilPhaseRad(const PupilMap& height_m, double wavelength_m,
                                  double refractive_index, double defocus_rad,
                                  double reference_wavelength_m, double pupil_extent);

// The general entry point (arbitrary pupil sampling and padding): the uncropped grid_size x
// grid_size PSF of the pupil field aperture * exp(i phase_rad), zero-padded to grid_size,
// centred (zero frequency at row = column = grid_size / 2) and normalised to sum 1. Throws
// codedvo::Error if grid_size < aperture.size, the sizes of aperture and phase differ, or the
// aperture is zero.
std::vector<double> ComputePsf(const PupilMap& aperture, const std::vector<double>& phase_rad,
                               int grid_size);

// The K x K centre of a grid_size x grid_size map (rows/columns grid/2 - K/2 ...), so the zero
// frequency stays at the kernel centre.
std::vector<double> CenterCrop(const std::vector<double>& map, int grid_size, int kernel_size);

// The cropped PSF of one channel (0 = R, 1 = G, 2 = B) at depth_m, K x K row-major.
std::vector<double> ComputeChannelPsf(const PupilMap& height_m, const PupilMap& aperture,
                                      const OpticsOptions& options, double depth_m, int channel);

// The PSF bank of a mask: one layer per options.DepthsM(), channels R, G, B on grids
// options.grid_sizes, cropped to options.kernel_size. Fills depths_m, wavelengths_m and
// parameters ({"optics": options.ToJson(), "mask": ..., "aperture": ...}, the provenances).
// Throws codedvo::Error if options fail Check() or the maps are not pupil_samples square.
PsfBank ComputePsfBank(const PupilMap& height_m, const PupilMap& aperture,
                       const OpticsOptions& options);

}  // namespace codedvo::optics
