// A PSF bank on a coarser sensor. A bank's kernels are sampled at the pixel pitch of the camera
// it was made for (the CodedVO bank: PhaseCam3D's discretisation, the paper's 640 x 480 sensor).
// A camera with the same lens and field of view but s times fewer pixels per side has pixels
// s times larger, pitch ratio s = new pitch / bank pitch, and sees each kernel shrunk by s: a
// new pixel integrates the kernel over its area. With the bank's pixels constant over unit
// squares and both kernel centres at their grid's middle (K / 2 and K' / 2 pixels in),
//   h'(k, l) = sum_{i, j} h(i, j) w_k(i) w_l(j),
//   w_k(i) = | [ (k - K'/2) s + K/2, (k + 1 - K'/2) s + K/2 ) intersected with [i, i + 1) |,
// where K' is the smallest odd size with K' s >= K, so the new pixels cover every old one and
// each kernel keeps its sum (its energy). s = 1 returns the bank unchanged.
#pragma once

#include "optics/psf_bank.h"

namespace codedvo::optics {

// K', the kernel side after resampling a side of kernel_size pixels by pitch_ratio (>= 1).
int ResampledKernelSize(int kernel_size, double pitch_ratio);

// The bank's kernels integrated over pixels pitch_ratio times larger (the equation above);
// depths, wavelengths and parameters are kept, with parameters["pixel_pitch_ratio"] added when
// pitch_ratio != 1. Throws codedvo::Error unless pitch_ratio is finite and in [1, K].
PsfBank ResamplePsfBank(const PsfBank& bank, double pitch_ratio);

}  // namespace codedvo::optics
