// Small analytic scenes for renderer tests.
#pragma once

#include <Eigen/Geometry>

#include "renderer/camera.h"
#include "scenes/scene.h"

namespace codedvo::renderer::testing {

using scenes::Vec3f;

// Appends quad p0, p0 + u, p0 + u + v, p0 + v (front face u x v) with material m.
inline void AddQuad(scenes::Scene* s, Vec3f p0, Vec3f u, Vec3f v, int m) {
  const uint32_t base = static_cast<uint32_t>(s->positions.size());
  const Vec3f n = scenes::Normalize(scenes::Cross(u, v));
  for (Vec3f p : {p0, p0 + u, p0 + u + v, p0 + v}) {
    s->positions.push_back(p);
    s->normals.push_back(n);
    s->uvs.push_back({});
  }
  s->triangles.push_back({{base, base + 1, base + 2}, m});
  s->triangles.push_back({{base, base + 2, base + 3}, m});
}

inline scenes::Material Diffuse(float albedo, float emission = 0.0f, bool double_sided = true) {
  scenes::Material m;
  m.base_color = {albedo, albedo, albedo};
  m.metallic = 0.0f;
  m.roughness = 1.0f;
  m.emission = {emission, emission, emission};
  m.double_sided = double_sided;
  return m;
}

// The inside of the cube [-h, h]^3 (faces point inward), material 0.
inline void AddInwardCube(scenes::Scene* s, float h, int m) {
  const float w = 2 * h;
  AddQuad(s, {-h, -h, h}, {w, 0, 0}, {0, 0, -w}, m);  // Floor, normal +Y.
  AddQuad(s, {-h, h, -h}, {w, 0, 0}, {0, 0, w}, m);   // Ceiling, normal -Y.
  AddQuad(s, {-h, -h, -h}, {w, 0, 0}, {0, w, 0}, m);  // z = -h, normal +Z.
  AddQuad(s, {h, -h, h}, {-w, 0, 0}, {0, w, 0}, m);   // z = +h, normal -Z.
  AddQuad(s, {-h, -h, h}, {0, 0, -w}, {0, w, 0}, m);  // x = -h, normal +X.
  AddQuad(s, {h, -h, -h}, {0, 0, w}, {0, w, 0}, m);   // x = +h, normal -X.
}

// A Lambert floor y = 0 of albedo rho (faces +y), 4 m square, in a black box 1 m high whose
// roof has a 1 m square skylight centred above the origin: the sky's only way in.
inline scenes::Scene SkylightRoom(float rho) {
  scenes::Scene s;
  s.name = "skylight";
  s.materials.push_back(Diffuse(rho));
  s.materials.push_back(Diffuse(0.0f));
  AddQuad(&s, {2, 0, -2}, {-4, 0, 0}, {0, 0, 4}, 0);
  AddQuad(&s, {-2, 1, 0.5f}, {4, 0, 0}, {0, 0, 1.5f}, 1);
  AddQuad(&s, {-2, 1, -2}, {4, 0, 0}, {0, 0, 1.5f}, 1);
  AddQuad(&s, {0.5f, 1, -0.5f}, {1.5f, 0, 0}, {0, 0, 1}, 1);
  AddQuad(&s, {-2, 1, -0.5f}, {1.5f, 0, 0}, {0, 0, 1}, 1);
  AddQuad(&s, {-2, 0, -2}, {4, 0, 0}, {0, 1, 0}, 1);  // The four walls.
  AddQuad(&s, {-2, 0, 2}, {4, 0, 0}, {0, 1, 0}, 1);
  AddQuad(&s, {-2, 0, -2}, {0, 0, 4}, {0, 1, 0}, 1);
  AddQuad(&s, {2, 0, -2}, {0, 0, 4}, {0, 1, 0}, 1);
  return s;
}

// A w x h pinhole camera with focal length f (pixels) and the principal point at the centre.
inline PinholeCamera SmallCamera(int w, int h, double f) {
  PinholeCamera c;
  c.width = w;
  c.height = h;
  c.fx = c.fy = f;
  c.cx = (w - 1) / 2.0;
  c.cy = (h - 1) / 2.0;
  return c;
}

// ICL-NUIM's 640x480 camera at a quarter of its size (160x120): cheap depth-only sequences.
inline PinholeCamera QuarterVga() {
  PinholeCamera cam;
  cam.width = 160;
  cam.height = 120;
  cam.fx = 481.2 / 4;
  cam.fy = 480.0 / 4;
  cam.cx = (160 - 1) / 2.0;
  cam.cy = (120 - 1) / 2.0;
  return cam;
}

// Converts a camera-frame point to world for pose world_from_cam.
inline Vec3f ToWorld(const Eigen::Isometry3d& pose, double x, double y, double z) {
  const Eigen::Vector3d p = pose * Eigen::Vector3d(x, y, z);
  return {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
}

}  // namespace codedvo::renderer::testing
