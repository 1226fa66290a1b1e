// Direct (spatial, non-FFT) evaluation of the models in coded_image.h, term by term, for tests
// and as the benchmark's in-run peer. Same equations, same border handling, same E_k guard;
// O(W H K^2) per layer and channel, so use it on small images or crops.
#pragma once

#include "core/image.h"
#include "optics/coded_image.h"
#include "optics/layer_scene.h"
#include "optics/psf_bank.h"

namespace codedvo::optics {

// A rectangle of output pixels.
struct PixelRegion {
  int x0 = 0;
  int y0 = 0;
  int width = 0;  // 0 (with height 0): the whole image.
  int height = 0;
};

// The coded image of scene restricted to region (a region.width x region.height image; the
// whole image when region is empty), evaluated directly. options.fft_size is ignored. Layers
// whose mask is zero over a pixel's whole kernel window are skipped there (they change
// nothing). num_threads rows run in parallel.
Image SimulateDirect(const PsfBank& bank, const LayerScene& scene, const CodedImageOptions& options,
                     const PixelRegion& region, int num_threads);

}  // namespace codedvo::optics
