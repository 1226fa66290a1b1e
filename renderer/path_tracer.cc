// Path tracer options and frame rendering; the integrator is in integrator.cc, the light table in
// lights.cc.
#include "renderer/path_tracer.h"

#include <chrono>
#include <cmath>

#include "core/depth_layers.h"
#include "core/error.h"
#include "core/limits.h"
#include "core/parallel.h"
#include "core/progress.h"
#include "renderer/ggx_albedo.h"
#include "renderer/integrator.h"
#include "renderer/lights.h"
#include "renderer/ray_caster.h"
#include "renderer/sky_guide.h"

namespace codedvo::renderer {

void RenderOptions::Check() const {
  Ensure(spp >= 1 && spp <= (1 << 20), "render: spp must be in [1, 1048576]");
  Ensure(max_bounces >= 0 && max_bounces <= 1024, "render: max_bounces must be in [0, 1024]");
  Ensure(roulette_bounce >= 1, "render: roulette_bounce must be at least 1");
  Ensure(tile_px >= 1 && tile_px <= 1024, "render: tile_px must be in [1, 1024]");
  for (float e : environment)
    Ensure(std::isfinite(e) && e >= 0.0f, "render: environment radiance must be >= 0");
  if (!layer_depths_m.empty()) CheckDepthSamples(layer_depths_m, "render: layer_depths_m");
  denoiser.Check();
  sky_guide.Check();
}

uint64_t EstimateFrameBytes(const PinholeCamera& camera, const RenderOptions& options) {
  const uint64_t pixels = static_cast<uint64_t>(camera.RenderWidth()) * camera.RenderHeight();
  // linear 12 + depth 4, rgb/ crop 12 + codes 3, depth/ crop 4, linear/ half copy 6 (+ slack).
  // Guide buffers 28; the denoiser's planes, iteration buffers and output about 100.
  uint64_t per_pixel = 48 + 28 + (options.denoise ? 100 : 0);
  if (!options.layer_depths_m.empty()) {
    const uint64_t samples = std::min<uint64_t>(options.layer_depths_m.size(), 2);
    const uint64_t sample_bytes = 4 + 4 + 4 + 12;  // layer, Z, A, R G B.
    per_pixel += 4 + 3 * sample_bytes * samples;   // Offsets; tiles, assembled, writer.
  }
  return pixels * per_pixel;
}

void CheckFrameMemory(const PinholeCamera& camera, const RenderOptions& options,
                      uint64_t available_bytes) {
  CheckMemoryNeed("render: a " + std::to_string(camera.RenderWidth()) + "x" +
                      std::to_string(camera.RenderHeight()) + " frame with " +
                      std::to_string(options.layer_depths_m.size()) + " layers",
                  EstimateFrameBytes(camera, options), available_bytes);
}

OptionTable<RenderOptions> RenderOptions::Table() {
  using O = RenderOptions;
  OptionTable<O> t;
  t.Add("spp", &O::spp, "Samples per pixel (a power of two stratifies best)");
  t.Add("max_bounces", &O::max_bounces, "Longest path, surface bounces after the camera ray");
  t.Add("roulette_bounce", &O::roulette_bounce, "Bounce at which Russian roulette starts");
  t.Add("seed", &O::seed, "The one global sampling seed");
  t.Add("tile_px", &O::tile_px, "Square tile side, pixels: the unit of parallel work");
  t.Add("environment", &O::environment, "Radiance of rays that escape, R G B");
  t.Add("diffuse_only", &O::diffuse_only, "Render every material as Lambert (validation)");
  t.Add("cosine_sky_rays", &O::cosine_sky_rays,
        "Draw the sky's next-event rays cosine-weighted, without the sky guide (validation)");
  t.Include(
      SkyGuideOptions::Table(), [](O& o) -> SkyGuideOptions& { return o.sky_guide; }, "sky_guide.");
  t.AddEnum(
      "material_model", [](O& o) -> MaterialModel& { return o.material_model; },
      kMaterialModelNames,
      "BSDF: gltf (the glTF specification's) or blender (Principled v1, as Blender's importer)");
  t.Add("layer_depths_m", &O::layer_depths_m,
        "PSF-bank depth samples of the deep layers, increasing metres (empty: no layers)");
  t.Add("denoise", &O::denoise, "Denoise the radiance (A-Trous, variance-guided), layers too");
  t.Include(
      DenoiserOptions::Table(), [](O& o) -> DenoiserOptions& { return o.denoiser; }, "denoiser.");
  return t;
}

nlohmann::json RenderOptions::ToJson() const {
  nlohmann::json json = Table().ToJson(*this);
  json["wavelengths_nm"] = {610, 530, 470};
  return json;
}

PathTracer::PathTracer(const scenes::Scene& scene, const RenderOptions& options)
    : scene_(scene), options_(options) {
  options_.Check();
  scene_.Check();
  Ensure(!scene_.triangles.empty(), "scene '" + scene_.name + "' has no triangles");
  caster_ = std::make_unique<RayCaster>(scene_);
  lights_ = std::make_unique<LightTable>(BuildLightTable(scene_));
  if (options_.material_model == MaterialModel::kGltf && !options_.diffuse_only)
    albedo_table_ = std::make_unique<GgxAlbedoTable>();
  if (scenes::MaxComponent(
          {options_.environment[0], options_.environment[1], options_.environment[2]}) > 0.0f &&
      !options_.cosine_sky_rays) {
    const auto start = std::chrono::steady_clock::now();
    sky_guide_ = std::make_unique<SkyGuide>(scene_, *caster_, options_.sky_guide, options_.threads);
    sky_guide_seconds_ = SecondsSince(start);
  }
}

PathTracer::~PathTracer() = default;

RenderedFrame PathTracer::Render(const PinholeCamera& camera,
                                 const Eigen::Isometry3d& world_from_cam, int frame_index) const {
  camera.Check();
  RenderedFrame frame = RenderFrame(scene_, *lights_, albedo_table_.get(), sky_guide_.get(),
                                    *caster_, options_, camera, world_from_cam, frame_index);
  if (options_.denoise) {
    Image denoised = Denoise(frame.linear, frame.depth_m, frame.guides, options_.denoiser,
                             ResolveThreadCount(options_.threads));
    if (!options_.layer_depths_m.empty()) RescaleLayers(frame.linear, denoised, &frame.layers);
    frame.linear = std::move(denoised);
  }
  return frame;
}

}  // namespace codedvo::renderer
