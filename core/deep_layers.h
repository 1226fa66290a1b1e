// Depth layers of one frame as an OpenEXR deep scanline image (sequence folder layers/): per
// pixel, one sample per occupied depth layer of the PSF bank, sorted near to far. Written by the
// renderer, read by the optics.
//
// Channels of each sample (OpenEXR "Interpreting OpenEXR Deep Pixels", Kainz & Hillman):
//   Z      FLOAT  depth d_k in metres of the sample's bank layer k (the depth the optics blurs it
//                 at; the pixel's exact depth is depth/). Non-decreasing along a pixel's samples.
//   A      FLOAT  opacity of the sample in OpenEXR's deep-compositing convention: the fraction of
//                 the light from behind it that it blocks, NOT the share of the pixel.
//   R G B  HALF   radiance premultiplied by A (FLOAT when a value exceeds half's range, 65504).
//   layer  UINT   bank layer index k (0 nearest); strictly increasing along a pixel's samples.
// Flattening composites front to back with "over": the pixel is sum_i T_i C_i with transmittance
// T_i = prod_{j<i} (1 - A_j), and sample i covers the share alpha_k = T_i A_i of the pixel. With
// n_k of a pixel's N sub-pixel samples in layer k and S_k their radiance sum, the renderer writes
//   A_i = n_k / (N - sum_{j<i} n_j),  C_i = S_k / (N - sum_{j<i} n_j),
// so that T_i = (N - sum_{j<i} n_j) / N, alpha_k = n_k / N and T_i C_i = S_k / N = alpha_k L_k
// (L_k the mean radiance of the layer's samples); the farthest sample has A = 1.
// Header: codedvo:layer_depths_m (JSON array of the bank's depths, metres) and codedvo:guard_px
// (the guard band the image is padded by on every side). Compression ZIPS (zlib per scanline; the
// only zip mode OpenEXR 3.1 allows for deep data); no timestamps.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "core/image.h"

namespace codedvo {

struct DeepLayers {
  int width = 0;                         // Pixels per row.
  int height = 0;                        // Rows.
  std::vector<double> layer_depths_m;    // Bank depth of layer k, metres, strictly increasing.
  int guard_px = 0;                      // Guard band on every side, pixels.
  std::vector<uint32_t> sample_offsets;  // width * height + 1: pixel p (= y * width + x) holds
                                         // samples [sample_offsets[p], sample_offsets[p + 1]).
  std::vector<uint32_t> layer;           // Per sample: bank layer index.
  std::vector<float> depth_m;            // Per sample: Z.
  std::vector<float> alpha;              // Per sample: A (deep opacity).
  std::vector<float> rgb;                // Per sample: R, G, B premultiplied by A, interleaved.

  size_t PixelCount() const { return static_cast<size_t>(width) * height; }
  size_t SampleCount() const { return layer.size(); }
};

// Throws codedvo::Error "<path>: <problem>" naming the first violation: a size or offset that
// does not fit, a layer index >= the number of layer depths, A outside (0, 1], a non-finite Z or
// radiance, samples not sorted near to far (layer increasing, Z non-decreasing), bad depths or a
// negative guard band.
void CheckDeepLayers(const DeepLayers& layers, const std::filesystem::path& path);

// Checks layers (as CheckDeepLayers) and writes them as a deep OpenEXR file, atomically.
void WriteDeepLayers(const std::filesystem::path& path, const DeepLayers& layers);

// Reads and checks a deep layer file. Throws naming the file if it is missing, not a deep
// scanline OpenEXR (a dense layer stack included), lacks a channel or header attribute, or fails
// CheckDeepLayers.
DeepLayers ReadDeepLayers(const std::filesystem::path& path);

// Why a deep layer file written earlier cannot be trusted (resume), or "" if it can: it must
// read and check completely (ReadDeepLayers) and be width x height.
std::string DeepLayersFileProblem(const std::filesystem::path& path, int width, int height);

// The header alone (size, layer depths, guard band; no samples), with the same checks.
DeepLayers ReadDeepLayersHeader(const std::filesystem::path& path);

// Per sample, the transmittance T_i = prod_{j<i} (1 - A_j) of the pixel's nearer samples.
std::vector<float> SampleTransmittance(const DeepLayers& layers);

// The flattened RGB image sum_i T_i C_i (OpenEXR's front-to-back "over").
Image FlattenDeepLayers(const DeepLayers& layers);

}  // namespace codedvo
