// The path tracing integrator of one frame (equations and sources in path_tracer.h): traces every
// pixel's samples in parallel tiles and fills the frame buffers.
#pragma once

#include <Eigen/Geometry>

#include "renderer/camera.h"
#include "renderer/path_tracer.h"
#include "scenes/scene.h"

namespace codedvo::renderer {

class GgxAlbedoTable;
struct LightTable;
class RayCaster;
class SkyGuide;

// Renders frame frame_index of scene from world_from_cam: radiance, centre depth, deep layers
// (with options.layer_depths_m) and the denoiser's guide buffers, before any denoising.
// albedo_table: the gltf model's energy compensation (null: none). sky_guide: where the
// environment's next-event rays go (null: cosine-weighted about the normal). The result is
// identical for any options.threads.
RenderedFrame RenderFrame(const scenes::Scene& scene, const LightTable& lights,
                          const GgxAlbedoTable* albedo_table, const SkyGuide* sky_guide,
                          const RayCaster& caster, const RenderOptions& options,
                          const PinholeCamera& camera, const Eigen::Isometry3d& world_from_cam,
                          int frame_index);

}  // namespace codedvo::renderer
