// Embree 3 scene over the triangles, with RAII ownership of RTCDevice and RTCScene.
#include "renderer/ray_caster.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <initializer_list>
#include <limits>
#include <string>
#include <vector>

#include "core/error.h"
#include "renderer/sampler.h"

namespace codedvo::renderer {

using scenes::FloatBits;

struct RayCaster::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  const scenes::Scene* source = nullptr;
  // Scene triangle index of each Embree primitive, per geometry (0: opaque, 1: cutout); empty
  // when there is one geometry holding every triangle in scene order.
  std::vector<uint32_t> triangles[2];
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
  uint32_t SceneTriangle(unsigned geometry, unsigned primitive) const {
    return triangles[geometry].empty() ? primitive : triangles[geometry][primitive];
  }
};

namespace {

void ThrowIfError(RTCDevice device, const std::string& what) {
  const RTCError e = rtcGetDeviceError(device);
  if (e != RTC_ERROR_NONE)
    throw Error("embree: " + what + " failed (error " + std::to_string(e) + ")");
}

// A uniform number in [0, 1) from the ray and the primitive, for stochastic (blend) alpha: the
// same ray always makes the same decision, so renders stay deterministic.
float HashToUnit(std::initializer_list<uint32_t> words) {
  uint64_t h = 0;
  for (uint32_t w : words)
    h = Mix64(h ^ w);
  return ToUnitFloat(static_cast<uint32_t>(h >> 32));
}

// The intersection context of a query, with whether cutouts count as solid (Embree passes the
// context to filter functions; the standard one must come first).
struct QueryContext {
  RTCIntersectContext context;
  bool solid_cutouts = false;
};

// Embree filter (intersection and occlusion) of the cutout geometry: invalidates the hits where
// the surface is absent.
void CutoutFilter(const RTCFilterFunctionNArguments* args) {
  if (reinterpret_cast<const QueryContext*>(args->context)->solid_cutouts) return;
  const auto* impl = static_cast<const RayCaster::Impl*>(args->geometryUserPtr);
  const scenes::Scene& scene = *impl->source;
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const unsigned primitive = RTCHitN_primID(args->hit, args->N, i);
    const scenes::Triangle& tri = scene.triangles[impl->triangles[1][primitive]];
    const scenes::Vec2f uv =
        scene.Uv(tri, RTCHitN_u(args->hit, args->N, i), RTCHitN_v(args->hit, args->N, i));
    const float u_blend = HashToUnit({primitive, FloatBits(RTCRayN_org_x(args->ray, args->N, i)),
                                      FloatBits(RTCRayN_org_y(args->ray, args->N, i)),
                                      FloatBits(RTCRayN_org_z(args->ray, args->N, i)),
                                      FloatBits(RTCRayN_dir_x(args->ray, args->N, i)),
                                      FloatBits(RTCRayN_dir_y(args->ray, args->N, i)),
                                      FloatBits(RTCRayN_dir_z(args->ray, args->N, i))});
    if (!SurfacePresent(scene, scene.materials[tri.material], uv, u_blend)) args->valid[i] = 0;
  }
}

// Attaches the given triangles (all, in scene order, when indices is null) as Embree triangle
// geometry id (0 opaque, 1 cutout with the alpha filter).
void AddGeometry(RayCaster::Impl* impl, const std::vector<uint32_t>* indices, unsigned id) {
  const scenes::Scene& scene = *impl->source;
  const size_t count = indices ? indices->size() : scene.triangles.size();
  RTCGeometry geom = rtcNewGeometry(impl->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                               RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                               scene.positions.size()));
  auto* index_buffer = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), count));
  if (!vertices || !index_buffer) {
    rtcReleaseGeometry(geom);
    ThrowIfError(impl->device, "buffer allocation");
    throw Error("embree: buffer allocation failed");
  }
  for (size_t i = 0; i < scene.positions.size(); ++i) {
    vertices[3 * i] = scene.positions[i].x;
    vertices[3 * i + 1] = scene.positions[i].y;
    vertices[3 * i + 2] = scene.positions[i].z;
  }
  for (size_t i = 0; i < count; ++i)
    for (int k = 0; k < 3; ++k)
      index_buffer[3 * i + k] = scene.triangles[indices ? (*indices)[i] : i].v[k];
  if (id == 1) {
    rtcSetGeometryUserData(geom, impl);
    rtcSetGeometryIntersectFilterFunction(geom, CutoutFilter);
    rtcSetGeometryOccludedFilterFunction(geom, CutoutFilter);
  }
  rtcCommitGeometry(geom);
  rtcAttachGeometryByID(impl->scene, geom, id);
  rtcReleaseGeometry(geom);
}

// The Embree ray origin + t dir, t in (t_min, t_max).
RTCRay MakeRay(scenes::Vec3f o, scenes::Vec3f d, float t_min, float t_max) {
  return {o.x, o.y, o.z, t_min, d.x, d.y, d.z, 0.0f, t_max, 0xFFFFFFFFu, 0u, 0u};
}

RTCRayHit MakeRayHit(scenes::Vec3f o, scenes::Vec3f d, float t_min, float t_max) {
  RTCRayHit rh;
  rh.ray = MakeRay(o, d, t_min, t_max);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  return rh;
}

// Our hit record of a traced Embree query, with the scene's triangle index.
RayHit ToHit(const RayCaster::Impl& impl, const RTCRayHit& rh) {
  RayHit hit;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return hit;
  hit.hit = true;
  hit.t = rh.ray.tfar;
  hit.triangle = impl.SceneTriangle(rh.hit.geomID, rh.hit.primID);
  hit.b1 = rh.hit.u;
  hit.b2 = rh.hit.v;
  return hit;
}

}  // namespace

float Coverage(const scenes::Scene& scene, const scenes::Material& m, scenes::Vec2f uv) {
  if (!m.IsCutout()) return 1.0f;
  const auto channel = [&](const scenes::TextureRef& ref, int c) {
    return ref.Valid() ? scene.textures[ref.texture].Sample(ref.Transform(uv))[c] : 1.0f;
  };
  float coverage = 1.0f;
  if (m.alpha_mode != scenes::AlphaMode::kOpaque) {
    const float alpha = m.alpha * channel(m.base_color_texture, 3);
    coverage = m.alpha_mode == scenes::AlphaMode::kMask ? (alpha >= m.alpha_cutoff ? 1.0f : 0.0f)
                                                        : std::clamp(alpha, 0.0f, 1.0f);
  }
  if (m.transmission > 0.0f)
    coverage *= 1.0f - std::clamp(m.transmission * channel(m.transmission_texture, 0), 0.0f, 1.0f);
  return coverage;
}

bool SurfacePresent(const scenes::Scene& scene, const scenes::Material& m, scenes::Vec2f uv,
                    float u_blend) {
  return u_blend < Coverage(scene, m, uv);
}

RayCaster::RayCaster(const scenes::Scene& scene) : impl_(std::make_unique<Impl>()) {
  impl_->source = &scene;
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device) throw Error("embree: could not create a device");
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  for (uint32_t i = 0; i < scene.triangles.size(); ++i)
    impl_->triangles[scene.materials[scene.triangles[i].material].IsCutout() ? 1 : 0].push_back(i);
  if (impl_->triangles[1].empty()) {
    impl_->triangles[0].clear();  // One geometry in scene order: no index map.
    AddGeometry(impl_.get(), nullptr, 0);
  } else {
    if (!impl_->triangles[0].empty()) AddGeometry(impl_.get(), &impl_->triangles[0], 0);
    AddGeometry(impl_.get(), &impl_->triangles[1], 1);
  }
  rtcCommitScene(impl_->scene);
  ThrowIfError(impl_->device, "scene build");
}

RayCaster::~RayCaster() = default;

RayHit RayCaster::Intersect(scenes::Vec3f o, scenes::Vec3f d, float t_min, float t_max,
                            bool solid_cutouts) const {
  QueryContext query;
  rtcInitIntersectContext(&query.context);
  query.solid_cutouts = solid_cutouts;
  RTCRayHit rh = MakeRayHit(o, d, t_min, t_max);
  rtcIntersect1(impl_->scene, &query.context, &rh);
  return ToHit(*impl_, rh);
}

void RayCaster::IntersectCoherent(scenes::Vec3f o, const scenes::Vec3f* dirs, int n,
                                  RayHit* hits) const {
  constexpr int kBatch = 64;
  RTCRayHit batch[kBatch];
  QueryContext query;
  rtcInitIntersectContext(&query.context);
  query.context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  for (int start = 0; start < n; start += kBatch) {
    const int count = std::min(kBatch, n - start);
    for (int i = 0; i < count; ++i)
      batch[i] = MakeRayHit(o, dirs[start + i], 0.0f, std::numeric_limits<float>::infinity());
    rtcIntersect1M(impl_->scene, &query.context, batch, static_cast<unsigned>(count),
                   sizeof(RTCRayHit));
    for (int i = 0; i < count; ++i)
      hits[start + i] = ToHit(*impl_, batch[i]);
  }
}

bool RayCaster::Occluded(scenes::Vec3f o, scenes::Vec3f d, float t_min, float t_max) const {
  QueryContext query;
  rtcInitIntersectContext(&query.context);
  RTCRay ray = MakeRay(o, d, t_min, t_max);
  rtcOccluded1(impl_->scene, &query.context, &ray);
  return ray.tfar < 0.0f;
}

}  // namespace codedvo::renderer
