// Handheld trajectory generation; see handheld_trajectory.h.
#include "renderer/handheld_trajectory.h"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/error.h"
#include "renderer/sampler.h"

namespace codedvo::renderer {
namespace {

using Eigen::Vector3d;
constexpr double kPiD = 3.14159265358979323846;

class Random {
 public:
  explicit Random(uint64_t seed) : state_(Mix64(seed + 0x1234567ull)) {}
  double Uniform() {
    state_ = Mix64(state_ + 0x9E3779B97F4A7C15ull);
    return static_cast<double>(state_ >> 11) * (1.0 / 9007199254740992.0);
  }
  double Range(double lo, double hi) { return lo + (hi - lo) * Uniform(); }

 private:
  uint64_t state_;
};

scenes::Vec3f F(const Vector3d& v) {
  return {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
}

// 26 directions of the unit cube's faces, edges and corners.
std::vector<Vector3d> Directions() {
  std::vector<Vector3d> d;
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y)
      for (int z = -1; z <= 1; ++z)
        if (x || y || z) d.push_back(Vector3d(x, y, z).normalized());
  return d;
}

class FreeSpace {
 public:
  FreeSpace(const scenes::Scene& scene, const RayCaster& caster, double clearance)
      : scene_(scene), caster_(caster), clearance_(clearance) {}

  // True if no surface is closer than the clearance and the point is inside a room: the rays
  // straight up and down and at least 3/4 of all rays hit front faces (glTF winding), as they
  // do from inside a room whose surfaces face inward, and not from under a floor or behind a
  // wall.
  bool Free(const Vector3d& p) const {
    int front = 0;
    for (const Vector3d& d : dirs_) {
      const RayHit h = caster_.Intersect(F(p), F(d), 0.0f, 1e4f, true);
      if (!h.hit) continue;
      if (h.t < clearance_) return false;
      front += FrontFace(h, d);
    }
    return front >= static_cast<int>(dirs_.size() * 3 / 4) && FrontHit(p, Vector3d(0, -1, 0)) &&
           FrontHit(p, Vector3d(0, 1, 0));
  }
  // True if every point of the segment a-b (every 5 cm) is free.
  bool SegmentFree(const Vector3d& a, const Vector3d& b) const {
    const int steps = std::max(1, static_cast<int>((b - a).norm() / 0.05));
    for (int i = 0; i <= steps; ++i)
      if (!Free(a + (b - a) * (static_cast<double>(i) / steps))) return false;
    return true;
  }
  // Height of the floor below p, or NaN if none.
  double FloorBelow(const Vector3d& p) const {
    const RayHit h = caster_.Intersect(F(p), {0, -1, 0}, 0.0f, 1e4f, true);
    return h.hit ? p.y() - h.t : std::numeric_limits<double>::quiet_NaN();
  }

 private:
  bool FrontFace(const RayHit& h, const Vector3d& d) const {
    const auto& v = scene_.triangles[h.triangle].v;
    const scenes::Vec3f n = scenes::Cross(scene_.positions[v[1]] - scene_.positions[v[0]],
                                          scene_.positions[v[2]] - scene_.positions[v[0]]);
    return scenes::Dot(n, F(d)) < 0.0f;
  }
  bool FrontHit(const Vector3d& p, const Vector3d& d) const {
    const RayHit h = caster_.Intersect(F(p), F(d), 0.0f, 1e4f, true);
    return h.hit && FrontFace(h, d);
  }

  const scenes::Scene& scene_;
  const RayCaster& caster_;
  double clearance_;
  std::vector<Vector3d> dirs_ = Directions();
};

// Centripetal Catmull-Rom point between p1 and p2 at u in [0, 1] (Barry-Goldman pyramid).
Vector3d CatmullRom(const Vector3d& p0, const Vector3d& p1, const Vector3d& p2, const Vector3d& p3,
                    double u) {
  const auto knot = [](const Vector3d& a, const Vector3d& b) {
    return std::sqrt(std::max((b - a).norm(), 1e-6));
  };
  const double t0 = 0, t1 = t0 + knot(p0, p1), t2 = t1 + knot(p1, p2), t3 = t2 + knot(p2, p3);
  const double t = t1 + (t2 - t1) * u;
  const Vector3d a1 = (t1 - t) / (t1 - t0) * p0 + (t - t0) / (t1 - t0) * p1;
  const Vector3d a2 = (t2 - t) / (t2 - t1) * p1 + (t - t1) / (t2 - t1) * p2;
  const Vector3d a3 = (t3 - t) / (t3 - t2) * p2 + (t - t2) / (t3 - t2) * p3;
  const Vector3d b1 = (t2 - t) / (t2 - t0) * a1 + (t - t0) / (t2 - t0) * a2;
  const Vector3d b2 = (t3 - t) / (t3 - t1) * a2 + (t - t1) / (t3 - t1) * a3;
  return (t2 - t) / (t2 - t1) * b1 + (t - t1) / (t2 - t1) * b2;
}

// Smooth zero-mean noise in [-1, 1]: three sinusoids with random phases and frequencies.
struct SmoothNoise {
  double f[3], ph[3];
  explicit SmoothNoise(Random& r, double base_hz) {
    for (int i = 0; i < 3; ++i) {
      f[i] = base_hz * (1 << i) * r.Range(0.7, 1.3);
      ph[i] = r.Range(0, 2 * kPiD);
    }
  }
  double operator()(double t) const {
    return (std::sin(2 * kPiD * f[0] * t + ph[0]) + 0.5 * std::sin(2 * kPiD * f[1] * t + ph[1]) +
            0.25 * std::sin(2 * kPiD * f[2] * t + ph[2])) /
           1.75;
  }
};

// Waypoints: a random walk of collision-free points with free segments between them.
bool Waypoints(const FreeSpace& space, const scenes::Scene& scene, const HandheldOptions& o,
               Random& rng, double length_needed, std::vector<Vector3d>* out) {
  scenes::Vec3f lo, hi;
  scene.Bounds(&lo, &hi);
  const auto random_point = [&](Vector3d* p) {
    for (int i = 0; i < 2000; ++i) {
      Vector3d q(rng.Range(lo.x, hi.x), rng.Range(lo.y, hi.y), rng.Range(lo.z, hi.z));
      const double floor = space.FloorBelow(q);
      if (std::isnan(floor)) continue;
      q.y() = floor + rng.Range(o.height_min_m, o.height_max_m);
      if (space.Free(q)) {
        *p = q;
        return true;
      }
    }
    return false;
  };
  out->clear();
  Vector3d p;
  if (!random_point(&p)) return false;
  out->push_back(p);
  double length = 0;
  Vector3d heading(rng.Range(-1, 1), 0, rng.Range(-1, 1));
  heading.normalize();
  while (length < length_needed + 2.0) {
    bool found = false;
    for (int i = 0; i < 300 && !found; ++i) {
      const double yaw = rng.Range(-1.2, 1.2) * (i < 150 ? 1.0 : 2.6);
      const Vector3d dir = Eigen::AngleAxisd(yaw, Vector3d::UnitY()) * heading;
      const double step = rng.Range(0.6, 1.6);
      Vector3d q = out->back() + dir * step;
      const double floor = space.FloorBelow(q);
      if (std::isnan(floor)) continue;
      q.y() =
          std::clamp(q.y(), floor + o.height_min_m, floor + o.height_max_m) + rng.Range(-0.1, 0.1);
      if (space.Free(q) && space.SegmentFree(out->back(), q)) {
        length += (q - out->back()).norm();
        heading = (q - out->back());
        heading.y() = 0;
        heading.normalize();
        out->push_back(q);
        found = true;
      }
    }
    if (!found) return false;
  }
  return true;
}

}  // namespace

void HandheldOptions::Check() const {
  Ensure(frames >= 1, "trajectory: frames must be at least 1");
  Ensure(fps > 0 && std::isfinite(fps), "trajectory: fps must be positive");
  Ensure(speed_mps > 0 && speed_mps < 10, "trajectory: speed must be in (0, 10) m/s");
  Ensure(clearance_m > 0, "trajectory: clearance must be positive");
  Ensure(height_min_m > 0 && height_max_m >= height_min_m, "trajectory: bad height range");
  Ensure(attempts >= 1, "trajectory: attempts must be at least 1");
}

Trajectory MakeHandheldTrajectory(const scenes::Scene& scene, const RayCaster& caster,
                                  const HandheldOptions& o) {
  o.Check();
  const FreeSpace space(scene, caster, o.clearance_m);
  const FreeSpace loose(scene, caster, 0.7 * o.clearance_m);
  const double duration = (o.frames - 1) / o.fps;
  for (int attempt = 0; attempt < o.attempts; ++attempt) {
    Random rng(o.seed * 1000003ull + attempt);
    std::vector<Vector3d> w;
    if (!Waypoints(space, scene, o, rng, o.speed_mps * duration, &w)) continue;
    // Pad the ends so that the spline passes through every waypoint.
    w.insert(w.begin(), 2 * w[0] - w[1]);
    w.push_back(2 * w.back() - w[w.size() - 2]);
    // Dense arc-length table.
    std::vector<Vector3d> dense;
    for (size_t s = 1; s + 2 < w.size(); ++s)
      for (int i = 0; i < 100; ++i)
        dense.push_back(CatmullRom(w[s - 1], w[s], w[s + 1], w[s + 2], i / 100.0));
    dense.push_back(w[w.size() - 2]);
    std::vector<double> arc(dense.size(), 0.0);
    for (size_t i = 1; i < dense.size(); ++i)
      arc[i] = arc[i - 1] + (dense[i] - dense[i - 1]).norm();
    const SmoothNoise gaze(rng, 0.05), pitch(rng, 0.07), jx(rng, 0.6), jy(rng, 0.6), jz(rng, 0.6);
    Trajectory traj;
    bool ok = true;
    size_t seg = 0;
    const auto at = [&](double s) {
      while (seg + 1 < arc.size() && arc[seg + 1] < s)
        ++seg;
      if (seg + 1 >= arc.size()) return dense.back();
      const double f = (s - arc[seg]) / std::max(arc[seg + 1] - arc[seg], 1e-9);
      return Vector3d(dense[seg] + f * (dense[seg + 1] - dense[seg]));
    };
    for (int i = 0; i < o.frames && ok; ++i) {
      const double t = i / o.fps;
      const double s = std::min(o.speed_mps * t, arc.back());
      const size_t saved = seg;
      const Vector3d p = at(s);
      const Vector3d ahead = at(std::min(s + 0.3, arc.back()));
      seg = saved;
      if (!loose.Free(p)) ok = false;
      Vector3d fwd = ahead - p;
      fwd.y() = 0;
      if (fwd.norm() < 1e-6)
        fwd = traj.empty() ? Vector3d(0, 0, 1)
                           : Vector3d(traj.poses.back().WorldFromCam().linear().col(2));
      fwd.y() = 0;
      fwd.normalize();
      const double deg = kPiD / 180.0;
      fwd = Eigen::AngleAxisd(o.gaze_deg * deg * gaze(t), Vector3d::UnitY()) * fwd;
      Vector3d z = (fwd + Vector3d(0, -0.15 + 0.1 * pitch(t), 0)).normalized();
      Vector3d y = Vector3d(0, -1, 0) - z * z.dot(Vector3d(0, -1, 0));
      y.normalize();
      const Vector3d x = y.cross(z);
      Eigen::Matrix3d r;
      r << x, y, z;
      const Eigen::Matrix3d jitter =
          (Eigen::AngleAxisd(o.jitter_deg * deg * jx(t), Vector3d::UnitX()) *
           Eigen::AngleAxisd(o.jitter_deg * deg * jy(t), Vector3d::UnitY()) *
           Eigen::AngleAxisd(o.jitter_deg * deg * jz(t), Vector3d::UnitZ()))
              .toRotationMatrix();
      Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
      pose.linear() = r * jitter;
      pose.translation() = p;
      traj.poses.push_back(MakeStampedPose(o.start_s + t, pose));
    }
    if (ok) {
      traj.source = "builtin:handheld(seed=" + std::to_string(o.seed) + ")";
      return traj;
    }
  }
  throw Error("trajectory builtin:handheld: no collision-free path found in scene '" + scene.name +
              "' after " + std::to_string(o.attempts) + " attempts (is the scene enclosed?)");
}

}  // namespace codedvo::renderer
