// Path tracing integrator; see path_tracer.h for the equations and their sources.
#include "renderer/integrator.h"

#include <algorithm>
#include <cmath>
#include <limits>

#if defined(__SSE__)
#include <xmmintrin.h>
#endif

#include "core/depth_layers.h"
#include "core/parallel.h"
#include "renderer/bsdf.h"
#include "renderer/compact_texture.h"
#include "renderer/lights.h"
#include "renderer/ray_caster.h"
#include "renderer/sampler.h"
#include "renderer/shading_normal.h"
#include "renderer/sky_guide.h"

namespace codedvo::renderer {

using scenes::Cross;
using scenes::Dot;
using scenes::Length;
using scenes::Normalize;
using scenes::Vec2f;

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// Dimension pairs of the sampler: 0 = pixel jitter, then kPairsPerBounce per bounce (light,
// BSDF, light choice + lobe, roulette, environment).
constexpr uint32_t kPairsPerBounce = 5;

Vec3f ToVec(const Eigen::Vector3d& v) {
  return {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
}

// Sets flush-to-zero and denormals-are-zero for the current thread and restores the previous
// mode on destruction. Embree asks every rendering thread to set both (its traversal slows down
// badly on denormal inputs); paths whose throughput would be denormal contribute nothing anyway.
class FlushDenormals {
 public:
#if defined(__SSE__)
  FlushDenormals() : saved_(_mm_getcsr()) {
    _mm_setcsr(saved_ | kFlushToZero | kDenormalsAreZero);
  }
  ~FlushDenormals() {
    _mm_setcsr(saved_);
  }

 private:
  static constexpr unsigned kFlushToZero = 0x8000, kDenormalsAreZero = 0x0040;
  unsigned saved_;
#endif
};

float PowerHeuristic(float a, float b) {
  const float a2 = a * a, b2 = b * b;
  return a2 + b2 > 0.0f ? a2 / (a2 + b2) : 0.0f;
}

Vec3f TexRgb(const std::vector<CompactTexture>& textures, const scenes::TextureRef& ref, Vec2f uv) {
  return textures[ref.texture].SampleRgb(ref.Transform(uv));
}

// The deep samples of one tile's pixels, in the order the tile visits them (row by row).
// The denoiser's features of a camera ray's first hit (renderer/denoiser.h).
struct FirstHit {
  Vec3f albedo = {1, 1, 1};  // Base colour; 1 for a miss or an emitter (nothing to demodulate).
  Vec3f normal;              // Shading normal; for a miss, towards the camera.
};

struct TileSamples {
  std::vector<uint32_t> layer;
  std::vector<float> alpha;
  std::vector<float> rgb;
};

// Traces the paths of one frame; holds the per-frame camera state.
class Integrator {
 public:
  Integrator(const scenes::Scene& scene, const LightTable& lights,
             const GgxAlbedoTable* albedo_table, const SkyGuide* sky_guide, const RayCaster& caster,
             const RenderOptions& options, const PinholeCamera& camera,
             const Eigen::Isometry3d& pose, int frame)
      : scene_(scene),
        lights_(lights),
        albedo_table_(albedo_table),
        sky_guide_(sky_guide),
        caster_(caster),
        opt_(options),
        camera_(camera),
        frame_(frame),
        origin_(ToVec(pose.translation())) {
    const Eigen::Matrix3d r = pose.linear();
    for (int i = 0; i < 3; ++i)
      axis_[i] = ToVec(r.col(i));
  }

  // Unit world direction and camera-frame z of the ray through image point (px, py).
  Vec3f Direction(double px, double py, float* cam_z) const {
    const Vec3f d =
        Normalize(Vec3f{static_cast<float>((px - camera_.RenderCx()) / camera_.fx),
                        static_cast<float>((py - camera_.RenderCy()) / camera_.fy), 1.0f});
    *cam_z = d.z;
    return axis_[0] * d.x + axis_[1] * d.y + axis_[2] * d.z;
  }

  // Planar depth of the first hit along the pixel centre's ray; 0 on a miss.
  float CenterDepth(int x, int y, uint64_t* rays) const {
    float cam_z;
    const Vec3f d = Direction(x, y, &cam_z);
    ++*rays;
    const RayHit hit = caster_.Intersect(origin_, d, 0.0f, kInf);
    return hit.hit ? hit.t * cam_z : 0.0f;
  }

  // Radiance along one camera ray o + t d, whose first hit camera_hit is already traced; *first
  // gets the hit's denoiser features.
  Vec3f Trace(Vec3f o, Vec3f d, const RayHit& camera_hit, const PixelSampler& sampler,
              uint32_t index, FirstHit* first, uint64_t* rays) const {
    first->normal = -d;
    Vec3f radiance, beta = {1, 1, 1};
    float prev_pdf = 0.0f, prev_env_pdf = 0.0f;  // BSDF and environment pdfs of direction d.
    const Vec3f env = {opt_.environment[0], opt_.environment[1], opt_.environment[2]};
    const bool sample_env = scenes::MaxComponent(env) > 0.0f;
    for (int bounce = 0;; ++bounce) {
      RayHit hit = camera_hit;
      if (bounce > 0) {
        ++*rays;
        hit = caster_.Intersect(o, d, 0.0f, kInf);
      }
      if (!hit.hit) {
        // MIS against the environment's next-event estimate at the previous vertex.
        const float w = bounce > 0 && prev_env_pdf > 0.0f && prev_pdf > 0.0f
                            ? PowerHeuristic(prev_pdf, prev_env_pdf)
                            : 1.0f;
        radiance += beta * env * w;
        break;
      }
      const scenes::Triangle& tri = scene_.triangles[hit.triangle];
      const scenes::Material& m = scene_.materials[tri.material];
      const float b0 = 1.0f - hit.b1 - hit.b2;
      const Vec3f p = o + d * hit.t;
      const float area2 = lights_.area2[hit.triangle];
      const Vec3f ng_front = lights_.front_normal[hit.triangle];
      const Vec2f uv = scene_.Uv(tri, hit.b1, hit.b2);
      // Emission (one-sided unless the material is double-sided).
      const float cos_l = -Dot(d, ng_front);
      if (scenes::MaxComponent(m.emission) > 0.0f && (m.double_sided || cos_l > 0.0f)) {
        Vec3f le = m.emission;
        if (m.emission_texture.Valid()) le *= TexRgb(lights_.textures, m.emission_texture, uv);
        float w = 1.0f;
        if (bounce > 0 && prev_pdf > 0.0f) {
          const float light_pdf =
              lights_.pmf[hit.triangle] * hit.t * hit.t / (0.5f * area2 * std::fabs(cos_l));
          w = PowerHeuristic(prev_pdf, light_pdf);
        }
        radiance += beta * le * w;
      }
      if (bounce >= opt_.max_bounces) break;

      // Shading frame on the side the ray came from.
      Vec3f ng = cos_l > 0.0f ? ng_front : -ng_front;
      Vec3f ns = Normalize(scene_.normals[tri.v[0]] * b0 + scene_.normals[tri.v[1]] * hit.b1 +
                           scene_.normals[tri.v[2]] * hit.b2);
      if (Dot(ns, ns) < 0.5f) ns = ng;
      const Vec3f smooth = Dot(ns, ng) < 0.0f ? -ns : ns;  // Interpolated, before map and bend.
      if (m.normal_texture.Valid() && !scene_.tangents.empty())
        ns = NormalMapped(tri, b0, hit.b1, hit.b2, ns, m, uv);
      if (Dot(ns, ng) < 0.0f) ns = -ns;
      const Vec3f wo_world = -d;
      ns = EnsureValidReflection(ng, wo_world, ns);  // Bent as Cycles does, not dropped.
      Vec3f tx, ty;
      Basis(ns, &tx, &ty);
      const auto to_local = [&](Vec3f v) { return Vec3f{Dot(v, tx), Dot(v, ty), Dot(v, ns)}; };
      SurfacePoint sp;
      sp.base_color = m.base_color;
      if (m.base_color_texture.Valid())
        sp.base_color *= TexRgb(lights_.textures, m.base_color_texture, uv);
      float metallic = m.metallic, roughness = m.roughness;
      if (m.metallic_roughness_texture.Valid()) {
        const Vec3f mr = TexRgb(lights_.textures, m.metallic_roughness_texture, uv);
        roughness *= mr.y;
        metallic *= mr.z;
      }
      sp.metallic = std::clamp(metallic, 0.0f, 1.0f);
      const float r = std::clamp(roughness, 0.03f, 1.0f);
      sp.alpha = r * r;
      sp.roughness = r;
      sp.model = opt_.material_model;
      sp.albedo_table = albedo_table_;
      sp.diffuse_only = opt_.diffuse_only;
      // Cycles' bump shadowing of diffuse lobes where the normal was mapped or bent (bsdf.h).
      if (opt_.material_model == MaterialModel::kBlender && Dot(smooth, ns) < 0.99999f) {
        sp.shadowing_normal = to_local(smooth);
        sp.bump_shadowing = true;
      }
      if (bounce == 0) {
        first->normal = ns;
        if (!(scenes::MaxComponent(m.emission) > 0.0f)) first->albedo = sp.base_color;
      }
      const Bsdf bsdf(sp, to_local(wo_world));
      const float eps =
          1e-4f *
          MaxF(scenes::MaxComponent({std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)}), 1.0f);
      const Vec3f x = p + ng * eps;
      const uint32_t pair = 1 + bounce * kPairsPerBounce;
      // Only the dimensions this bounce uses are drawn (a sample's value depends on its pair
      // alone, so skipping unused ones changes nothing): without lights there is no next-event
      // estimate, and the roulette dimension is drawn only where roulette is played.
      float u_bsdf, v_bsdf, u_lobe;
      sampler.Get2D(index, pair + 1, &u_bsdf, &v_bsdf);
      const int sky = sample_env && sky_guide_ ? sky_guide_->Find(x, ng) : SkyGuide::kCosine;
      if (lights_.any) {
        float u_light, v_light, u_select;
        sampler.Get2D(index, pair, &u_light, &v_light);
        sampler.Get2D(index, pair + 2, &u_select, &u_lobe);
        radiance += beta * SampleLight(bsdf, x, ng, to_local, u_select, u_light, v_light, rays);
      } else {
        u_lobe = sampler.GetV(index, pair + 2);
      }
      const bool nee_env = sample_env && sky != SkyGuide::kNoSky;
      if (nee_env) {
        float u_env, v_env;
        sampler.Get2D(index, pair + 4, &u_env, &v_env);
        radiance += beta * SampleEnvironment(bsdf, x, ng, sky, to_local, env, u_env, v_env, rays);
      }

      Vec3f wi_local, f;
      float pdf;
      if (!bsdf.Sample(u_bsdf, v_bsdf, u_lobe, &wi_local, &f, &pdf)) break;
      const Vec3f wi = tx * wi_local.x + ty * wi_local.y + ns * wi_local.z;
      if (Dot(wi, ng) <= 0.0f) break;
      beta *= f * (wi_local.z / pdf);
      prev_pdf = pdf;
      prev_env_pdf = !nee_env     ? 0.0f  // SampleEnvironment's density.
                     : sky_guide_ ? sky_guide_->Pdf(sky, ng, wi)
                                  : SkyGuide::CosinePdf(ng, wi);
      if (bounce + 1 >= opt_.roulette_bounce) {
        // Survival probability sqrt(max beta), as Cycles does: paths of low throughput live
        // longer than with q = max beta, which costs a few more rays but lowers the variance of
        // scenes lit by interreflection (the Godot room: RMSE -13% for +10% time at 64 spp).
        const float q = MinF(std::sqrt(scenes::MaxComponent(beta)), 0.95f);
        if (!(sampler.GetU(index, pair + 3) < q)) break;
        beta *= 1.0f / q;
      }
      o = x;
      d = wi;
    }
    return radiance;
  }

 private:
  // Shading normal n perturbed by m's normal texture at uv (glTF 2.0 spec 3.9.3):
  // n' = normalize(T x + B y + n z) with (x, y, z) = (2 rgb - 1) * (scale, scale, 1), T the
  // interpolated tangent made orthogonal to n and B = w (n x T).
  Vec3f NormalMapped(const scenes::Triangle& tri, float b0, float b1, float b2, Vec3f n,
                     const scenes::Material& m, Vec2f uv) const {
    const auto& tangents = scene_.tangents;
    Vec3f t = tangents[tri.v[0]] * b0 + tangents[tri.v[1]] * b1 + tangents[tri.v[2]] * b2;
    t = t - n * Dot(n, t);
    if (Dot(t, t) < 1e-12f) return n;  // No usable tangent (degenerate texture coordinates).
    t = Normalize(t);
    const Vec3f b = Cross(n, t) * scene_.tangent_signs[tri.v[0]];
    const Vec3f c = TexRgb(lights_.textures, m.normal_texture, uv);
    const Vec3f mapped = Normalize(t * ((2 * c.x - 1) * m.normal_scale) +
                                   b * ((2 * c.y - 1) * m.normal_scale) + n * (2 * c.z - 1));
    return Dot(mapped, mapped) > 0.5f ? mapped : n;
  }

  // One next-event estimate: a light chosen by power, MIS-weighted against BSDF sampling.
  template <typename ToLocal>
  Vec3f SampleLight(const Bsdf& bsdf, Vec3f x, Vec3f ng, const ToLocal& to_local, float u_select,
                    float u, float v, uint64_t* rays) const {
    Vec3f wi, li;
    float dist, light_pdf = 0.0f;  // light_pdf = 0 marks a delta light (no MIS).
    if (u_select < lights_.punctual_probability) {
      const size_t n = scene_.lights.size();
      const size_t i =
          std::min(n - 1, static_cast<size_t>(u_select / lights_.punctual_probability * n));
      const scenes::Light& l = scene_.lights[i];
      const float select = lights_.punctual_probability / n;
      if (l.type == scenes::Light::Type::kDirectional) {
        wi = -l.direction;
        dist = kInf;
        li = l.intensity / select;
      } else {
        const Vec3f to = l.position - x;
        dist = Length(to);
        if (dist <= 0.0f) return {};
        wi = to / dist;
        float falloff = 1.0f;
        if (l.type == scenes::Light::Type::kSpot) {
          const float cd = Dot(-wi, l.direction);
          const float co = std::cos(l.outer_cone_rad), ci = std::cos(l.inner_cone_rad);
          falloff = std::clamp((cd - co) / std::fmax(ci - co, 1e-4f), 0.0f, 1.0f);
          falloff *= falloff;
        }
        li = l.intensity * (falloff / (dist * dist * select));
      }
    } else if (!lights_.triangles.empty()) {
      const float us =
          (u_select - lights_.punctual_probability) / (1.0f - lights_.punctual_probability);
      const size_t j = std::min(
          lights_.triangles.size() - 1,
          static_cast<size_t>(std::lower_bound(lights_.cdf.begin(), lights_.cdf.end(), us) -
                              lights_.cdf.begin()));
      const uint32_t t = lights_.triangles[j];
      const scenes::Triangle& tri = scene_.triangles[t];
      const scenes::Material& m = scene_.materials[tri.material];
      const float su = std::sqrt(u);
      const float b1 = 1.0f - su, b2 = v * su, b0 = 1.0f - b1 - b2;
      const Vec3f p0 = scene_.positions[tri.v[0]], p1 = scene_.positions[tri.v[1]],
                  p2 = scene_.positions[tri.v[2]];
      const Vec3f q = p0 * b0 + p1 * b1 + p2 * b2;
      const Vec3f to = q - x;
      dist = Length(to);
      if (dist <= 0.0f) return {};
      wi = to / dist;
      const Vec3f nl = lights_.front_normal[t];  // Normalize(Cross(p1 - p0, p2 - p0)).
      const float cos_l = -Dot(wi, nl);
      if (!m.double_sided && cos_l <= 0.0f) return {};
      if (std::fabs(cos_l) < 1e-6f) return {};
      Vec3f le = m.emission;
      if (m.emission_texture.Valid() || m.IsCutout()) {
        const Vec2f uv = scene_.Uv(tri, b1, b2);
        if (m.emission_texture.Valid()) le *= TexRgb(lights_.textures, m.emission_texture, uv);
        // A cutout emitter emits where it is present: the expected coverage, as BSDF-sampled
        // rays see it (holes of masks emit nothing).
        le *= Coverage(scene_, m, uv);
      }
      light_pdf = lights_.pmf[t] * dist * dist / (lights_.area[j] * std::fabs(cos_l));
      li = le / light_pdf;
      dist *= 0.9999f;
    } else {
      return {};
    }
    if (Dot(wi, ng) <= 0.0f) return {};
    float bsdf_pdf;
    const Vec3f wi_local = to_local(wi);
    const Vec3f f = bsdf.Eval(wi_local, &bsdf_pdf);
    if (scenes::MaxComponent(f) <= 0.0f) return {};
    ++*rays;
    if (caster_.Occluded(x, wi, 0.0f, dist)) return {};
    const float w = light_pdf > 0.0f ? PowerHeuristic(light_pdf, bsdf_pdf) : 1.0f;
    return f * li * (wi_local.z * w);
  }

  // One next-event estimate of the environment: a direction drawn from the sky guide's mixture
  // for histogram sky (renderer/sky_guide.h), or cosine-weighted about the geometric normal ng
  // without a guide (both nonzero wherever the BSDF reflects), traced to the sky and
  // MIS-weighted against BSDF sampling, whose misses are weighted the other way (Veach 1997,
  // eq. 9.13). A room lit through its windows gets direct sky light at every vertex, not only
  // where a BSDF sample happens to escape.
  template <typename ToLocal>
  Vec3f SampleEnvironment(const Bsdf& bsdf, Vec3f x, Vec3f ng, int sky, const ToLocal& to_local,
                          Vec3f env, float u, float v, uint64_t* rays) const {
    Vec3f wi;
    const float env_pdf =
        sky_guide_ ? sky_guide_->Sample(sky, ng, u, v, &wi) : SkyGuide::SampleCosine(ng, u, v, &wi);
    if (!(env_pdf > 0.0f) || Dot(wi, ng) <= 0.0f) return {};
    float bsdf_pdf;
    const Vec3f wi_local = to_local(wi);
    const Vec3f f = bsdf.Eval(wi_local, &bsdf_pdf);
    if (scenes::MaxComponent(f) <= 0.0f) return {};
    ++*rays;
    if (caster_.Occluded(x, wi, 0.0f, kInf)) return {};
    return f * env * (wi_local.z * PowerHeuristic(env_pdf, bsdf_pdf) / env_pdf);
  }

  const scenes::Scene& scene_;
  const LightTable& lights_;
  const GgxAlbedoTable* albedo_table_;
  const SkyGuide* sky_guide_;
  const RayCaster& caster_;
  const RenderOptions& opt_;
  const PinholeCamera& camera_;
  const int frame_;
  Vec3f origin_;
  Vec3f axis_[3];

 public:
  // Renders one pixel into the frame buffers; appends its deep samples to *samples and stores
  // their count in out->layers.sample_offsets[pixel + 1].
  void Pixel(int x, int y, RenderedFrame* out, std::vector<float>* layer_acc, TileSamples* samples,
             uint64_t* rays_out) const {
    // Counted on this stack frame: the threads' totals share a cache line, and incrementing them
    // per ray made each increment a cache miss (a third of the shading time).
    uint64_t pixel_rays = 0;
    uint64_t* rays = &pixel_rays;
    const int width = camera_.RenderWidth();
    const size_t pixel = static_cast<size_t>(y) * width + x;
    const PixelSampler sampler(opt_.seed, static_cast<uint64_t>(frame_), pixel);
    out->depth_m.pixels[pixel] = CenterDepth(x, y, rays);
    const int layers = static_cast<int>(opt_.layer_depths_m.size());
    std::fill(layer_acc->begin(), layer_acc->end(), 0.0f);
    Vec3f sum, albedo_sum, normal_sum;
    double lum_sum = 0.0, lum_sq_sum = 0.0;  // Double: the variance is a small difference.
    // The camera rays of a pixel are nearly parallel: traced together as coherent packets.
    constexpr int kChunk = 64;
    Vec3f dirs[kChunk];
    float cam_z[kChunk];
    RayHit hits[kChunk];
    for (int s0 = 0; s0 < opt_.spp; s0 += kChunk) {
      const int n = std::min(kChunk, opt_.spp - s0);
      for (int i = 0; i < n; ++i) {
        float jx, jy;
        sampler.Get2D(static_cast<uint32_t>(s0 + i), 0, &jx, &jy);
        dirs[i] = Direction(x + jx - 0.5, y + jy - 0.5, &cam_z[i]);
      }
      caster_.IntersectCoherent(origin_, dirs, n, hits);
      *rays += n;
      for (int i = 0; i < n; ++i) {
        FirstHit first;
        Vec3f l =
            Trace(origin_, dirs[i], hits[i], sampler, static_cast<uint32_t>(s0 + i), &first, rays);
        if (!std::isfinite(l.x) || !std::isfinite(l.y) || !std::isfinite(l.z)) l = {};
        sum += l;
        albedo_sum += first.albedo;
        normal_sum += first.normal;
        const float lum = 0.2126f * l.x + 0.7152f * l.y + 0.0722f * l.z;
        lum_sum += lum;
        lum_sq_sum += lum * lum;
        if (layers) {
          const int k = hits[i].hit
                            ? NearestLayerInInverseDepth(hits[i].t * cam_z[i], opt_.layer_depths_m)
                            : layers - 1;
          float* acc = &(*layer_acc)[k * 4];
          acc[0] += 1.0f;
          acc[1] += l.x;
          acc[2] += l.y;
          acc[3] += l.z;
        }
      }
    }
    const float inv = 1.0f / opt_.spp;
    for (int c = 0; c < 3; ++c) {
      out->linear.pixels[pixel * 3 + c] = sum[c] * inv;
      out->guides.albedo.pixels[pixel * 3 + c] = albedo_sum[c] * inv;
      out->guides.normal.pixels[pixel * 3 + c] = normal_sum[c] * inv;
    }
    // Variance of the pixel mean: the unbiased sample variance over spp (0 for one sample).
    const double mean = lum_sum / opt_.spp;
    out->guides.luminance_variance.pixels[pixel] =
        opt_.spp > 1 ? static_cast<float>(std::max(0.0, lum_sq_sum - opt_.spp * mean * mean) /
                                          (static_cast<double>(opt_.spp) * (opt_.spp - 1)))
                     : 0.0f;
    if (layers) out->layers.sample_offsets[pixel + 1] = EmitSamples(*layer_acc, samples);
    *rays_out += pixel_rays;
  }

 private:
  // One deep sample per occupied layer, near to far, from the per-layer (count, radiance sum)
  // accumulators: A = n_k / remaining, C = S_k / remaining (see path_tracer.h). Returns the count.
  uint32_t EmitSamples(const std::vector<float>& layer_acc, TileSamples* samples) const {
    uint32_t count = 0;
    float remaining = static_cast<float>(opt_.spp);  // Sub-pixel samples not in nearer layers.
    for (size_t k = 0; k < opt_.layer_depths_m.size(); ++k) {
      const float* acc = &layer_acc[k * 4];
      if (acc[0] == 0.0f) continue;
      samples->layer.push_back(static_cast<uint32_t>(k));
      samples->alpha.push_back(acc[0] / remaining);
      for (int c = 1; c < 4; ++c)
        samples->rgb.push_back(acc[c] / remaining);
      remaining -= acc[0];
      ++count;
    }
    return count;
  }
};

// The frame's square tiles (side tile, tiles_x per row); ForEachPixel visits one row by row.
struct TileGrid {
  int width, height, tile, tiles_x, tiles_y;
  template <typename F>
  void ForEachPixel(int index, const F& f) const {
    const int x0 = (index % tiles_x) * tile, y0 = (index / tiles_x) * tile;
    for (int y = y0; y < std::min(height, y0 + tile); ++y)
      for (int x = x0; x < std::min(width, x0 + tile); ++x)
        f(x, y);
  }
};

// Moves the tiles' samples into scanline order; layers->sample_offsets holds each pixel's count
// at [p + 1] on entry and the offsets on return. Z is the bank depth of the sample's layer.
void AssembleLayers(const TileGrid& grid, std::vector<TileSamples>* tiles, DeepLayers* layers) {
  std::vector<uint32_t>& offsets = layers->sample_offsets;
  for (size_t p = 1; p < offsets.size(); ++p)
    offsets[p] += offsets[p - 1];
  const size_t total = offsets.back();
  layers->layer.resize(total);
  layers->depth_m.resize(total);
  layers->alpha.resize(total);
  layers->rgb.resize(3 * total);
  for (size_t index = 0; index < tiles->size(); ++index) {
    TileSamples& t = (*tiles)[index];
    size_t i = 0;
    grid.ForEachPixel(static_cast<int>(index), [&](int x, int y) {
      const size_t p = static_cast<size_t>(y) * grid.width + x;
      for (uint32_t s = offsets[p]; s < offsets[p + 1]; ++s, ++i) {
        layers->layer[s] = t.layer[i];
        layers->depth_m[s] = static_cast<float>(layers->layer_depths_m[t.layer[i]]);
        layers->alpha[s] = t.alpha[i];
        std::copy_n(&t.rgb[3 * i], 3, &layers->rgb[3 * s]);
      }
    });
    t = TileSamples();  // Frees the tile's buffers as soon as they are copied.
  }
}

}  // namespace

RenderedFrame RenderFrame(const scenes::Scene& scene, const LightTable& lights,
                          const GgxAlbedoTable* albedo_table, const SkyGuide* sky_guide,
                          const RayCaster& caster, const RenderOptions& options,
                          const PinholeCamera& camera, const Eigen::Isometry3d& world_from_cam,
                          int frame_index) {
  const int w = camera.RenderWidth(), h = camera.RenderHeight();
  const int layers = static_cast<int>(options.layer_depths_m.size());
  RenderedFrame out;
  out.linear = Image(w, h, 3);
  out.depth_m = Image(w, h, 1);
  out.guides.albedo = Image(w, h, 3);
  out.guides.normal = Image(w, h, 3);
  out.guides.luminance_variance = Image(w, h, 1);
  if (layers) {
    out.layers.width = w;
    out.layers.height = h;
    out.layers.layer_depths_m = options.layer_depths_m;
    out.layers.guard_px = camera.guard_px;
    out.layers.sample_offsets.assign(out.linear.PixelCount() + 1, 0);
  }
  const Integrator integrator(scene, lights, albedo_table, sky_guide, caster, options, camera,
                              world_from_cam, frame_index);
  const int tile = options.tile_px;
  const TileGrid grid{w, h, tile, (w + tile - 1) / tile, (h + tile - 1) / tile};
  const int threads = ResolveThreadCount(options.threads);
  std::vector<uint64_t> rays(threads, 0);
  std::vector<std::vector<float>> acc(threads, std::vector<float>(4 * std::max(layers, 1)));
  std::vector<TileSamples> tiles(static_cast<size_t>(grid.tiles_x) * grid.tiles_y);
  ParallelFor(grid.tiles_x * grid.tiles_y, threads, [&](int index, int thread) {
    const FlushDenormals flush;
    grid.ForEachPixel(index, [&](int x, int y) {
      integrator.Pixel(x, y, &out, &acc[thread], &tiles[index], &rays[thread]);
    });
  });
  if (layers) AssembleLayers(grid, &tiles, &out.layers);
  for (uint64_t r : rays)
    out.rays += r;
  return out;
}

}  // namespace codedvo::renderer
