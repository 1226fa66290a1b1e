// Handheld trajectory generation; see handheld_trajectory.h.
#include "renderer/handheld_trajectory.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/error.h"
#include "renderer/depth_statistics.h"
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
  // Height of the floor below p: the lowest upward-facing surface straight below (so a table
  // top is not taken for the floor), or NaN if none.
  double FloorBelow(const Vector3d& p) const {
    double floor = std::numeric_limits<double>::quiet_NaN();
    float t = 0.0f;
    for (int i = 0; i < 32; ++i) {
      const RayHit h = caster_.Intersect(F(p), {0, -1, 0}, t, 1e4f, true);
      if (!h.hit) break;
      if (FrontFace(h, Vector3d(0, -1, 0))) floor = p.y() - h.t;
      t = h.t + 1e-4f;
    }
    return floor;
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

// The spline through the waypoints, parametrised by arc length (a dense table).
class Path {
 public:
  explicit Path(std::vector<Vector3d> w) {
    // Pad the ends so that the spline passes through every waypoint.
    w.insert(w.begin(), 2 * w[0] - w[1]);
    w.push_back(2 * w.back() - w[w.size() - 2]);
    for (size_t s = 1; s + 2 < w.size(); ++s)
      for (int i = 0; i < 100; ++i)
        dense_.push_back(CatmullRom(w[s - 1], w[s], w[s + 1], w[s + 2], i / 100.0));
    dense_.push_back(w[w.size() - 2]);
    arc_.assign(dense_.size(), 0.0);
    for (size_t i = 1; i < dense_.size(); ++i)
      arc_[i] = arc_[i - 1] + (dense_[i] - dense_[i - 1]).norm();
  }
  // The point at arc length s, clamped to the spline's length.
  Vector3d At(double s) const {
    s = std::clamp(s, 0.0, arc_.back());
    const size_t hi = std::lower_bound(arc_.begin(), arc_.end(), s) - arc_.begin();
    if (hi == 0) return dense_[0];
    const size_t lo = hi - 1;
    const double f = (s - arc_[lo]) / std::max(arc_[hi] - arc_[lo], 1e-9);
    return dense_[lo] + f * (dense_[hi] - dense_[lo]);
  }

 private:
  std::vector<Vector3d> dense_;
  std::vector<double> arc_;
};

// A look direction as yaw about +Y (0 = +Z, toward +X positive) and pitch (positive up), rad.
struct YawPitch {
  double yaw = 0, pitch = 0;
};

YawPitch ToYawPitch(const Vector3d& d) {
  return {std::atan2(d.x(), d.z()), std::atan2(d.y(), std::hypot(d.x(), d.z()))};
}

Vector3d ToDirection(const YawPitch& a) {
  return {std::sin(a.yaw) * std::cos(a.pitch), std::sin(a.pitch),
          std::cos(a.yaw) * std::cos(a.pitch)};
}

double WrapPi(double a) {
  return std::remainder(a, 2 * kPiD);
}

// Upright camera rotation (columns x right, y down, z forward) looking along a with roll (rad).
Eigen::Matrix3d UprightRotation(const YawPitch& a, double roll) {
  const Vector3d z = ToDirection(a);
  Vector3d y = Vector3d(0, -1, 0) - z * z.dot(Vector3d(0, -1, 0));
  y.normalize();
  const Vector3d x = y.cross(z);
  Eigen::Matrix3d r;
  r << x, y, z;
  return r * Eigen::AngleAxisd(roll, Vector3d::UnitZ()).toRotationMatrix();
}

// The look-at targets over time: key k turns from target k-1 to target k during
// [start_s, start_s + turn_s] (smoothstep in yaw and pitch), then holds target k.
struct GazeKey {
  double start_s = 0;
  double turn_s = 0;
  Vector3d target;
  double yaw_turn = 0;  // The yaw turn at start_s, rad: its side stays as the camera moves.
};

class Gaze {
 public:
  explicit Gaze(const HandheldOptions& o) : o_(o) {}
  // The look direction at time t from camera position p, pitch within the limits.
  YawPitch At(const std::vector<GazeKey>& keys, double t, const Vector3d& p) const {
    size_t k = 0;
    while (k + 1 < keys.size() && keys[k + 1].start_s <= t)
      ++k;
    YawPitch a = Toward(keys[k].target, p);
    const double u = keys[k].turn_s > 0 ? (t - keys[k].start_s) / keys[k].turn_s : 1.0;
    if (k > 0 && u < 1.0) {
      const YawPitch from = Toward(keys[k - 1].target, p);
      const double w = u <= 0 ? 0.0 : u * u * (3 - 2 * u);
      const double turn = keys[k].yaw_turn + WrapPi(a.yaw - from.yaw - keys[k].yaw_turn);
      a.yaw = from.yaw + w * turn;
      a.pitch = from.pitch + w * (a.pitch - from.pitch);
    }
    return a;
  }
  YawPitch Toward(const Vector3d& target, const Vector3d& p) const {
    YawPitch a = ToYawPitch(target - p);
    const double deg = kPiD / 180.0;
    a.pitch = std::clamp(a.pitch, o_.pitch_min_deg * deg, o_.pitch_max_deg * deg);
    return a;
  }

 private:
  const HandheldOptions& o_;
};

// Scores views by the depths of a coarse ray grid over the field of view (see the header).
class ViewScorer {
 public:
  ViewScorer(const RayCaster& caster, const HandheldOptions& o) : caster_(caster) {
    const double tx = std::tan(0.5 * o.view_fov_deg * kPiD / 180.0), ty = 0.75 * tx;
    for (int j = 0; j < kRows; ++j)
      for (int i = 0; i < kCols; ++i)
        grid_.push_back(
            Vector3d(tx * ((i + 0.5) / kCols * 2 - 1), ty * ((j + 0.5) / kRows * 2 - 1), 1.0)
                .normalized());
  }
  double Score(const Vector3d& p, const YawPitch& a) const {
    const Eigen::Matrix3d r = UprightRotation(a, 0.0);
    std::vector<double> depth, inverse(grid_.size(), 0.0);
    for (size_t i = 0; i < grid_.size(); ++i) {
      const RayHit h = caster_.Intersect(F(p), F(r * grid_[i]), 0.0f, 1e4f);
      if (!h.hit) continue;
      depth.push_back(h.t * grid_[i].z());
      inverse[i] = 1.0 / depth.back();
    }
    const double miss = 1.0 - static_cast<double>(depth.size()) / grid_.size();
    if (depth.size() < grid_.size() / 2) return -10.0;
    const double p10 = PercentileInPlace(&depth, 10), p90 = PercentileInPlace(&depth, 90);
    const double median = PercentileInPlace(&depth, 50);
    return std::min(p90 - p10, 2.5) / 2.5 + std::min((1 / p10 - 1 / p90) / 0.6, 1.0) +
           std::min(Structure(inverse) / 0.2, 1.0) - 2.0 * std::max(0.0, 1.4 - median) -
           0.5 * std::max(0.0, median - 3.5) - 4.0 * miss;
  }

 private:
  // The fraction of grid points where the inverse depth w bends: second differences along
  // rows and columns above 0.03 / m (misses, w = 0, left out). Inverse planar depth is affine in
  // the image on a plane, so bare walls and floors score 0 and furniture in front of them high.
  static double Structure(const std::vector<double>& w) {
    int bent = 0, n = 0;
    const auto bends = [&](int a, int b, int c) {
      if (w[a] == 0 || w[b] == 0 || w[c] == 0) return;
      ++n;
      bent += std::fabs(w[a] - 2 * w[b] + w[c]) > 0.03;
    };
    for (int j = 0; j < kRows; ++j)
      for (int i = 0; i < kCols; ++i) {
        const int at = j * kCols + i;
        if (i > 0 && i + 1 < kCols) bends(at - 1, at, at + 1);
        if (j > 0 && j + 1 < kRows) bends(at - kCols, at, at + kCols);
      }
    return n ? static_cast<double>(bent) / n : 0.0;
  }

  static constexpr int kCols = 12, kRows = 9;
  const RayCaster& caster_;
  std::vector<Vector3d> grid_;
};

// Plans the look-at targets for times [0, duration] along the walk (position at time t:
// path.At(speed t)). Each key's target is the best scoring of random visible candidates.
class GazePlanner {
 public:
  GazePlanner(const RayCaster& caster, const Path& path, const HandheldOptions& o)
      : caster_(caster), path_(path), o_(o), gaze_(o), scorer_(caster, o) {}

  std::vector<GazeKey> Plan(Random& rng, double duration) const {
    std::vector<GazeKey> keys;
    double start = 0;
    do {
      double next = 0;
      keys.push_back(Choose(rng, &keys, start, duration, &next));
      start = next;
    } while (start < duration);
    return keys;
  }

 private:
  Vector3d Pos(double t) const { return path_.At(o_.speed_mps * t); }

  // Chooses key keys->size() starting at start_s; *next_s is when the following one starts.
  GazeKey Choose(Random& rng, std::vector<GazeKey>* keys, double start_s, double duration,
                 double* next_s) const {
    const Vector3d p = Pos(start_s);
    const double deg = kPiD / 180.0;
    GazeKey best;
    double best_score = -std::numeric_limits<double>::infinity(), best_hold = 0;
    for (int c = 0; c < kCandidates; ++c) {
      const YawPitch a{rng.Range(-kPiD, kPiD), rng.Range(o_.pitch_min_deg, o_.pitch_max_deg) * deg};
      const double hold = rng.Range(o_.hold_min_s, o_.hold_max_s), variety = rng.Uniform();
      const Vector3d d = ToDirection(a);
      const RayHit h = caster_.Intersect(F(p), F(d), 0.0f, 1e4f, true);
      if (!h.hit || h.t < o_.target_min_m) continue;
      GazeKey key{start_s, 0.0, p + d * h.t};
      double turn = 0;
      if (!keys->empty()) {
        const YawPitch from = gaze_.At(*keys, start_s, p), to = gaze_.Toward(key.target, p);
        key.yaw_turn = WrapPi(to.yaw - from.yaw);
        turn = std::hypot(key.yaw_turn, to.pitch - from.pitch);
        key.turn_s = std::max(0.8, turn / (o_.turn_rate_dps * deg));
      }
      keys->push_back(key);
      // Somewhere new (up to a 50 degree turn) and a little randomness for variety.
      const double score = WindowScore(*keys, start_s, start_s + key.turn_s + hold, duration) +
                           0.3 * std::min(turn / (50 * deg), 1.0) + 0.15 * variety;
      keys->pop_back();
      if (score > best_score) {
        best_score = score;
        best = key;
        best_hold = hold;
      }
    }
    if (!std::isfinite(best_score)) {  // No visible target: look along the walk.
      best = GazeKey{start_s, keys->empty() ? 0.0 : 1.0, p + 2.0 * (Pos(start_s + 1.0) - p)};
      if (!keys->empty())
        best.yaw_turn = WrapPi(gaze_.Toward(best.target, p).yaw - gaze_.At(*keys, start_s, p).yaw);
      best_hold = o_.hold_max_s;
    }
    *next_s = start_s + best.turn_s + best_hold;
    return best;
  }

  // Mean and worst view score, averaged, over [t0, t1] (every 0.5 s and the end) with keys.
  double WindowScore(const std::vector<GazeKey>& keys, double t0, double t1,
                     double duration) const {
    t1 = std::min(t1, duration);
    const int n = std::max(1, static_cast<int>(std::ceil((t1 - t0) / 0.5)));
    double sum = 0, worst = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= n; ++i) {
      const double t = t0 + (t1 - t0) * i / n;
      const Vector3d p = Pos(t);
      const double s = scorer_.Score(p, gaze_.At(keys, t, p));
      sum += s;
      worst = std::min(worst, s);
    }
    return 0.5 * (sum / (n + 1) + worst);
  }

  static constexpr int kCandidates = 48;
  const RayCaster& caster_;
  const Path& path_;
  const HandheldOptions& o_;
  Gaze gaze_;
  ViewScorer scorer_;
};

// The rotation noise of a handheld camera: slow gaze and roll wander plus fast small jitter.
struct HandNoise {
  SmoothNoise gaze_yaw, gaze_pitch, roll, jx, jy, jz;
  explicit HandNoise(Random& rng)
      : gaze_yaw(rng, 0.05),
        gaze_pitch(rng, 0.07),
        roll(rng, 0.08),
        jx(rng, 0.6),
        jy(rng, 0.6),
        jz(rng, 0.6) {}
};

// The poses along path with the planned gaze; false if a position is not free.
bool Poses(const FreeSpace& loose, const Path& path, const std::vector<GazeKey>& keys,
           const HandNoise& noise, const HandheldOptions& o, Trajectory* traj) {
  const Gaze gaze(o);
  const double deg = kPiD / 180.0;
  for (int i = 0; i < o.frames; ++i) {
    const double t = i / o.fps;
    const Vector3d p = path.At(o.speed_mps * t);
    if (!loose.Free(p)) return false;
    YawPitch a = gaze.At(keys, t, p);
    a.yaw += o.gaze_deg * deg * noise.gaze_yaw(t);
    a.pitch = std::clamp(a.pitch + 0.5 * o.gaze_deg * deg * noise.gaze_pitch(t),
                         o.pitch_min_deg * deg, o.pitch_max_deg * deg);
    const Eigen::Matrix3d jitter =
        (Eigen::AngleAxisd(o.jitter_deg * deg * noise.jx(t), Vector3d::UnitX()) *
         Eigen::AngleAxisd(o.jitter_deg * deg * noise.jy(t), Vector3d::UnitY()) *
         Eigen::AngleAxisd(o.jitter_deg * deg * noise.jz(t), Vector3d::UnitZ()))
            .toRotationMatrix();
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = UprightRotation(a, o.roll_deg * deg * noise.roll(t)) * jitter;
    pose.translation() = p;
    traj->poses.push_back(MakeStampedPose(o.start_s + t, pose));
  }
  return true;
}

}  // namespace

void HandheldOptions::Check() const {
  Ensure(frames >= 1, "trajectory: frames must be at least 1");
  Ensure(fps > 0 && std::isfinite(fps), "trajectory: fps must be positive");
  Ensure(speed_mps > 0 && speed_mps < 10, "trajectory: speed_mps must be in (0, 10) m/s");
  Ensure(clearance_m > 0, "trajectory: clearance_m must be positive");
  Ensure(height_min_m > 0 && height_max_m >= height_min_m,
         "trajectory: need 0 < height_min_m <= height_max_m");
  Ensure(target_min_m >= 0, "trajectory: target_min_m must not be negative");
  Ensure(hold_min_s > 0 && hold_max_s >= hold_min_s,
         "trajectory: need 0 < hold_min_s <= hold_max_s");
  Ensure(turn_rate_dps > 0, "trajectory: turn_rate_dps must be positive");
  Ensure(pitch_min_deg >= -60 && pitch_max_deg <= 60 && pitch_min_deg <= pitch_max_deg,
         "trajectory: need -60 <= pitch_min_deg <= pitch_max_deg <= 60");
  Ensure(view_fov_deg > 0 && view_fov_deg < 170, "trajectory: view_fov_deg must be in (0, 170)");
  Ensure(gaze_deg >= 0 && roll_deg >= 0 && jitter_deg >= 0,
         "trajectory: gaze_deg, roll_deg and jitter_deg must not be negative");
  Ensure(attempts >= 1, "trajectory: attempts must be at least 1");
}

OptionTable<HandheldOptions> HandheldOptions::Table() {
  using O = HandheldOptions;
  OptionTable<O> t;
  t.Add("frames", &O::frames, "builtin:handheld poses to generate");
  t.Add("fps", &O::fps, "builtin:handheld frame rate, frames per second");
  t.Add("start_s", &O::start_s, "builtin:handheld timestamp of the first pose, seconds");
  t.Add("seed", &O::seed, "builtin:handheld seed of waypoints, targets, wander and jitter",
        {"trajectory-seed"});
  t.Add("speed_mps", &O::speed_mps, "builtin:handheld walking speed, metres per second");
  t.Add("clearance_m", &O::clearance_m, "builtin:handheld distance kept from geometry, metres");
  t.Add("height_min_m", &O::height_min_m,
        "builtin:handheld lowest camera height above the floor, metres");
  t.Add("height_max_m", &O::height_max_m,
        "builtin:handheld highest camera height above the floor, metres");
  t.Add("target_min_m", &O::target_min_m,
        "builtin:handheld nearest look-at target distance, metres");
  t.Add("hold_min_s", &O::hold_min_s, "builtin:handheld shortest look at a target, seconds");
  t.Add("hold_max_s", &O::hold_max_s, "builtin:handheld longest look at a target, seconds");
  t.Add("turn_rate_dps", &O::turn_rate_dps,
        "builtin:handheld mean turn speed to the next target, degrees per second");
  t.Add("pitch_min_deg", &O::pitch_min_deg,
        "builtin:handheld lowest camera pitch, degrees (negative looks down)");
  t.Add("pitch_max_deg", &O::pitch_max_deg, "builtin:handheld highest camera pitch, degrees");
  t.Add("view_fov_deg", &O::view_fov_deg,
        "builtin:handheld horizontal field of view views are scored with, degrees");
  t.Add("gaze_deg", &O::gaze_deg, "builtin:handheld amplitude of the gaze wander, degrees");
  t.Add("roll_deg", &O::roll_deg, "builtin:handheld amplitude of the roll wander, degrees");
  t.Add("jitter_deg", &O::jitter_deg, "builtin:handheld amplitude of the rotation jitter, degrees");
  t.Add("attempts", &O::attempts, "builtin:handheld whole-path retries before giving up",
        {"trajectory-attempts"});
  return t;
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
    const Path path(std::move(w));
    const HandNoise noise(rng);
    const std::vector<GazeKey> keys = GazePlanner(caster, path, o).Plan(rng, duration);
    Trajectory traj;
    if (Poses(loose, path, keys, noise, o, &traj)) {
      traj.source = "builtin:handheld(seed=" + std::to_string(o.seed) + ")";
      return traj;
    }
  }
  throw Error("trajectory builtin:handheld: no collision-free path found in scene '" + scene.name +
              "' after " + std::to_string(o.attempts) + " attempts (is the scene enclosed?)");
}

}  // namespace codedvo::renderer
