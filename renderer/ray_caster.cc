// Embree 3 scene over the triangles, with RAII ownership of RTCDevice and RTCScene.
#include "renderer/ray_caster.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <limits>
#include <string>

#include "core/error.h"

namespace codedvo::renderer {

struct RayCaster::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

namespace {

void ThrowIfError(RTCDevice device, const std::string& what) {
  const RTCError e = rtcGetDeviceError(device);
  if (e != RTC_ERROR_NONE)
    throw Error("embree: " + what + " failed (error " + std::to_string(e) + ")");
}

}  // namespace

RayCaster::RayCaster(const scenes::Scene& scene) : impl_(std::make_unique<Impl>()) {
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device) throw Error("embree: could not create a device");
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                               RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                               scene.positions.size()));
  auto* indices = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                              3 * sizeof(unsigned), scene.triangles.size()));
  if (!vertices || !indices) {
    rtcReleaseGeometry(geom);
    ThrowIfError(impl_->device, "buffer allocation");
    throw Error("embree: buffer allocation failed");
  }
  for (size_t i = 0; i < scene.positions.size(); ++i) {
    vertices[3 * i] = scene.positions[i].x;
    vertices[3 * i + 1] = scene.positions[i].y;
    vertices[3 * i + 2] = scene.positions[i].z;
  }
  for (size_t i = 0; i < scene.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k)
      indices[3 * i + k] = scene.triangles[i].v[k];
  rtcCommitGeometry(geom);
  rtcAttachGeometry(impl_->scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(impl_->scene);
  ThrowIfError(impl_->device, "scene build");
}

RayCaster::~RayCaster() = default;

RayHit RayCaster::Intersect(scenes::Vec3f o, scenes::Vec3f d, float t_min, float t_max) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  rh.ray.org_x = o.x;
  rh.ray.org_y = o.y;
  rh.ray.org_z = o.z;
  rh.ray.dir_x = d.x;
  rh.ray.dir_y = d.y;
  rh.ray.dir_z = d.z;
  rh.ray.tnear = t_min;
  rh.ray.tfar = t_max;
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &rh);
  RayHit hit;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return hit;
  hit.hit = true;
  hit.t = rh.ray.tfar;
  hit.triangle = rh.hit.primID;
  hit.b1 = rh.hit.u;
  hit.b2 = rh.hit.v;
  return hit;
}

void RayCaster::IntersectCoherent(scenes::Vec3f o, const scenes::Vec3f* dirs, int n,
                                  RayHit* hits) const {
  constexpr int kBatch = 64;
  RTCRayHit batch[kBatch];
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  for (int start = 0; start < n; start += kBatch) {
    const int count = std::min(kBatch, n - start);
    for (int i = 0; i < count; ++i) {
      RTCRayHit& rh = batch[i];
      const scenes::Vec3f d = dirs[start + i];
      rh.ray = {
          o.x,         o.y, o.z, 0.0f, d.x, d.y, d.z, 0.0f, std::numeric_limits<float>::infinity(),
          0xFFFFFFFFu, 0u,  0u};
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect1M(impl_->scene, &context, batch, static_cast<unsigned>(count), sizeof(RTCRayHit));
    for (int i = 0; i < count; ++i) {
      const RTCRayHit& rh = batch[i];
      RayHit& hit = hits[start + i];
      hit = RayHit{};
      if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
      hit.hit = true;
      hit.t = rh.ray.tfar;
      hit.triangle = rh.hit.primID;
      hit.b1 = rh.hit.u;
      hit.b2 = rh.hit.v;
    }
  }
}

bool RayCaster::Occluded(scenes::Vec3f o, scenes::Vec3f d, float t_min, float t_max) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray;
  ray.org_x = o.x;
  ray.org_y = o.y;
  ray.org_z = o.z;
  ray.dir_x = d.x;
  ray.dir_y = d.y;
  ray.dir_z = d.z;
  ray.tnear = t_min;
  ray.tfar = t_max;
  ray.time = 0.0f;
  ray.mask = 0xFFFFFFFFu;
  ray.id = 0;
  ray.flags = 0;
  rtcOccluded1(impl_->scene, &context, &ray);
  return ray.tfar < 0.0f;
}

}  // namespace codedvo::renderer
