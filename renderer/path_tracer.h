// Unidirectional path tracer (Kajiya 1986; Veach thesis 1997): next-event estimation to
// emissive triangles and punctual lights, and (with a nonzero environment) a cosine-weighted
// shadow ray to the sky, each combined with BSDF sampling by the power heuristic
// (Veach eq. 9.13, beta = 2), Russian roulette after a few bounces (Arvo & Kirk 1990) with
// survival probability min(0.95, sqrt(max component of the path throughput)). Every
// pixel's samples come from its own scrambled Sobol sequence (renderer/sampler.h), so the image
// is identical for any thread count. Radiance channels R, G, B are the monochromatic
// wavelengths 610, 530 and 470 nm of the optics: material and light colours are read as the
// spectral values at those wavelengths.
//
// Besides radiance, one frame holds planar z-depth of each pixel centre's first hit and, per
// depth layer k of the PSF bank that the pixel occupies, one deep sample (core/deep_layers.h):
// n_k of the pixel's N sub-pixel samples have their own first hit nearest (in inverse depth) to
// depth k, S_k is their radiance sum, and the sample holds OpenEXR's deep opacity
// A = n_k / (N - sum_{j<k} n_j) and premultiplied radiance S_k / (N - sum_{j<k} n_j), so that
// flattening front to back gives the pixel's share alpha_k = n_k / N and contribution S_k / N.
// Samples that hit nothing go to the farthest layer.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "core/deep_layers.h"
#include "core/image.h"
#include "core/option_table.h"
#include "renderer/bsdf.h"
#include "renderer/camera.h"
#include "renderer/denoiser.h"
#include "renderer/sky_guide.h"
#include "scenes/scene.h"

namespace codedvo::renderer {

struct RenderOptions {
  int spp = 64;             // Samples per pixel (a power of two stratifies best).
  int max_bounces = 8;      // Longest path, in surface bounces after the camera ray.
  int roulette_bounce = 3;  // Russian roulette starts at this bounce.
  uint64_t seed = 1;        // The one global seed of every sample.
  int threads = 0;          // Worker threads; <= 0 means all cores.
  int tile_px = 16;         // Square tile side: the unit of parallel work.
  std::array<float, 3> environment = {0.0f, 0.0f, 0.0f};  // Radiance of rays that escape.
  bool diffuse_only = false;     // Treat every material as Lambert with albedo = base colour.
  bool cosine_sky_rays = false;  // Sky NEE rays cosine-weighted, not by the sky guide.
  SkyGuideOptions sky_guide;     // Where the sky's NEE rays go (renderer/sky_guide.h).
  MaterialModel material_model = MaterialModel::kGltf;  // BSDF model (renderer/bsdf.h).
  std::vector<double> layer_depths_m;  // PSF-bank depth samples (increasing); empty: no layers.
  bool denoise = false;                // Denoise radiance and layers (renderer/denoiser.h).
  DenoiserOptions denoiser;            // The denoiser's parameters (used with denoise).

  // Throws codedvo::Error naming the first field out of range.
  void Check() const;
  // Every field but threads (the output does not depend on it), one line each: their JSON keys
  // (the field names), help and flags (core/option_table.h).
  static OptionTable<RenderOptions> Table();
  // Table()'s JSON plus "wavelengths_nm" [610, 530, 470], what the radiance channels mean (run
  // records, camera.json source.render).
  nlohmann::json ToJson() const;
};

struct RenderedFrame {
  Image linear;   // RenderWidth x RenderHeight x 3, linear radiance (R, G, B = 610/530/470 nm).
  Image depth_m;  // RenderWidth x RenderHeight x 1, planar z-depth of the pixel centre; 0 = miss.
  DeepLayers layers;    // RenderWidth x RenderHeight deep samples, near to far; empty without
                        // layer depths.
  GuideBuffers guides;  // RenderWidth x RenderHeight first-hit features (the denoiser's guides).
  uint64_t rays = 0;    // Rays traced (camera, bounce and shadow rays).
};

// Estimated peak memory of rendering and writing one frame, bytes: the frame buffers (linear
// radiance, depth), the cropped and encoded copies the writers make, and with layers the deep
// samples twice (per tile, then assembled) plus the writer's copy, assuming up to 2 occupied
// layers per pixel (rendered rooms average about 1.1).
uint64_t EstimateFrameBytes(const PinholeCamera& camera, const RenderOptions& options);

// Throws codedvo::Error ("render: a WxH frame ... needs about X of memory, more than the Y this
// machine has") if EstimateFrameBytes exceeds available_bytes (0: unknown, no check).
void CheckFrameMemory(const PinholeCamera& camera, const RenderOptions& options,
                      uint64_t available_bytes);

class GgxAlbedoTable;
class RayCaster;
struct LightTable;

class PathTracer {
 public:
  // Builds the acceleration structure and light tables. scene must outlive the tracer.
  PathTracer(const scenes::Scene& scene, const RenderOptions& options);
  ~PathTracer();
  PathTracer(const PathTracer&) = delete;
  PathTracer& operator=(const PathTracer&) = delete;

  // Renders frame frame_index (part of every sample's seed) from pose world_from_cam; with
  // options.denoise, linear holds the denoised radiance and the layers are rescaled to it.
  RenderedFrame Render(const PinholeCamera& camera, const Eigen::Isometry3d& world_from_cam,
                       int frame_index) const;

  const RayCaster& caster() const { return *caster_; }
  // The sky guide (null without an environment or with cosine_sky_rays) and its build time.
  const SkyGuide* sky_guide() const { return sky_guide_.get(); }
  double sky_guide_seconds() const { return sky_guide_seconds_; }
  const RenderOptions& options() const { return options_; }

 private:
  const scenes::Scene& scene_;
  RenderOptions options_;
  std::unique_ptr<RayCaster> caster_;
  std::unique_ptr<LightTable> lights_;
  std::unique_ptr<GgxAlbedoTable> albedo_table_;  // The gltf model's energy compensation.
  std::unique_ptr<SkyGuide> sky_guide_;
  double sky_guide_seconds_ = 0.0;
};

}  // namespace codedvo::renderer
