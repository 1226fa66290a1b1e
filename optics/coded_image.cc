#include "optics/coded_image.h"

#include <algorithm>
#include <cstring>
#include <vector>

#include "core/error.h"
#include "core/limits.h"
#include "core/parallel.h"
#include "optics/fftw_wrappers.h"

namespace codedvo::optics {
namespace {

// out = a * h (complex, elementwise).
void Multiply(const fftwf_complex* a, const fftwf_complex* h, fftwf_complex* out, int count) {
  for (int i = 0; i < count; ++i) {
    const float ar = a[i][0], ai = a[i][1], hr = h[i][0], hi = h[i][1];
    out[i][0] = ar * hr - ai * hi;
    out[i][1] = ar * hi + ai * hr;
  }
}

void Accumulate(const fftwf_complex* a, fftwf_complex* sum, int count) {
  for (int i = 0; i < count; ++i) {
    sum[i][0] += a[i][0];
    sum[i][1] += a[i][1];
  }
}

}  // namespace

void CodedImageOptions::Check() const {
  Ensure(fft_size >= 0 && fft_size <= kMaxFftSize, "fft_size must be 0 (automatic) or in [2, " +
                                                       std::to_string(kMaxFftSize) + "], got " +
                                                       std::to_string(fft_size));
  Ensure(fft_size % 2 == 0, "fft_size must be even, got " + std::to_string(fft_size));
}

int AutomaticFftSize(int kernel_size) {
  // Small tiles touch fewer layers (per-tile culling) but waste 2 (K - 1) / N of each side on the
  // overlap; measured with the 27-layer 23x23 bank on rendered rooms, N = 64 beats 96 and 128
  // for both models (ChooseGrid takes 2 N where every tile holds many layers).
  const double wanted = std::max(64.0, 2.5 * (kernel_size - 1));
  int n = 64;
  while (n < wanted)
    n *= 2;
  return n;
}

// One tiling of the image: overlap-save tiles of n x n inputs and valid x valid outputs, with
// the tile size's FFT plan and the bank's spectra at that size.
struct TileGrid {
  int n = 0;
  int valid = 0;  // Valid outputs per tile side, n - kernel + 1.
  int spectrum_size = 0;
  int tiles_x = 0;
  int tiles_y = 0;
  std::unique_ptr<FftwPlan2d> plan;
  FftwComplex spectra;  // layers * 3 spectra, each scaled by 1 / n^2.

  const fftwf_complex* Spectrum(int k, int c) const {
    return spectra.data() + static_cast<size_t>(k * 3 + c) * spectrum_size;
  }
  int TileCount() const { return tiles_x * tiles_y; }
};

struct CodedImageSimulator::Impl {
  int width = 0;
  int height = 0;
  int layers = 0;
  int kernel = 0;
  int radius = 0;
  CodedImageOptions options;
  // grids[0]: options.fft_size, or the automatic size; automatic sizing adds twice that size,
  // and each frame takes the one with the smaller estimated cost (ChooseGrid).
  std::vector<TileGrid> grids;
  std::vector<float> floors;  // kEnergyFloor * PSF sum, per (layer, channel).
};

namespace {

// Per-thread buffers, allocated per Simulate call so that concurrent calls share nothing
// mutable.
struct Workspace {
  FftwReal in, out_a, out_b, out_e;
  FftwComplex spectrum_in, spectrum_mask, spectrum_cum, product;
  std::vector<float> acc;     // Layered: S per output pixel of the tile, 3 channels.
  std::vector<long> source;   // Image pixel index per input-region sample, or -1.
  std::vector<char> present;  // Per layer: non-zero mask in the scanned region.
  // Layered: the input region's layer samples bucketed by layer. Layer k's entries are
  // [bucket[k], bucket[k + 1]): input-region index and source (labelled: pixel; sampled: sample).
  std::vector<uint32_t> bucket, next, entry_index, entry_source;

  Workspace(int n, int spectrum_size, int valid, int layers)
      : in(static_cast<size_t>(n) * n),
        out_a(static_cast<size_t>(n) * n),
        out_b(static_cast<size_t>(n) * n),
        out_e(static_cast<size_t>(n) * n),
        spectrum_in(spectrum_size),
        spectrum_mask(spectrum_size),
        spectrum_cum(spectrum_size),
        product(spectrum_size),
        acc(static_cast<size_t>(valid) * valid * 3),
        source(static_cast<size_t>(n) * n),
        present(layers),
        bucket(layers + 1),
        next(layers) {}
};

struct Tile {
  int x0, y0, w, h;  // Output region.
};

class TileRunner {
 public:
  TileRunner(const CodedImageSimulator::Impl& sim, const TileGrid& grid, const LayerScene& scene,
             const float* composite, Image* out)
      : s_(sim), g_(grid), scene_(scene), composite_(composite), out_(out) {}

  void Run(const Tile& tile, Workspace* ws) const {
    MapSources(tile, ws);
    if (s_.options.model == CodingModel::kLinear) {
      FindPresentInOutput(tile, ws);
      RunLinear(tile, ws);
    } else {
      GatherInput(ws);
      RunLayered(tile, ws);
    }
  }

 private:
  void MapSources(const Tile& tile, Workspace* ws) const {
    const int n = g_.n;
    std::vector<int> xs(n), ys(n);
    for (int u = 0; u < n; ++u) {
      xs[u] = BorderSource(tile.x0 - s_.radius + u, s_.width, s_.options.border);
      ys[u] = BorderSource(tile.y0 - s_.radius + u, s_.height, s_.options.border);
    }
    for (int v = 0; v < n; ++v) {
      for (int u = 0; u < n; ++u) {
        ws->source[v * n + u] =
            xs[u] < 0 || ys[v] < 0 ? -1 : static_cast<long>(ys[v]) * s_.width + xs[u];
      }
    }
  }

  // Calls f(i, k, source) for every layer sample of the input region: labelled scenes give the
  // pixel's label and the pixel, sampled scenes each of the pixel's samples.
  template <typename F>
  void ForEachInputSample(const Workspace& ws, const F& f) const {
    const uint32_t count = static_cast<uint32_t>(ws.source.size());
    for (uint32_t i = 0; i < count; ++i) {
      const long p = ws.source[i];
      if (p < 0) continue;
      if (scene_.HasLabels()) {
        f(i, static_cast<uint32_t>(scene_.Label(p)), static_cast<uint32_t>(p));
        continue;
      }
      for (uint32_t s = scene_.SampleBegin(p); s < scene_.SampleEnd(p); ++s)
        f(i, scene_.SampleLayer(s), s);
    }
  }

  // Buckets the input region's samples by layer (a counting sort) and marks the present layers.
  void GatherInput(Workspace* ws) const {
    std::vector<uint32_t>& bucket = ws->bucket;
    std::fill(bucket.begin(), bucket.end(), 0);
    ForEachInputSample(*ws, [&](uint32_t, uint32_t k, uint32_t) { ++bucket[k + 1]; });
    for (int k = 0; k < s_.layers; ++k) {
      ws->present[k] = bucket[k + 1] > 0;
      bucket[k + 1] += bucket[k];
    }
    ws->entry_index.resize(bucket.back());
    ws->entry_source.resize(bucket.back());
    std::copy(bucket.begin(), bucket.end() - 1, ws->next.begin());
    ForEachInputSample(*ws, [&](uint32_t i, uint32_t k, uint32_t source) {
      const uint32_t e = ws->next[k]++;
      ws->entry_index[e] = i;
      ws->entry_source[e] = source;
    });
  }

  // in = 0 outside layer k's samples and M_k (channel c < 0) or M_k L_k channel c on them.
  void ScatterLayer(int k, int c, const Workspace& ws, float* in) const {
    std::fill(in, in + ws.source.size(), 0.0f);
    const uint32_t begin = ws.bucket[k], end = ws.bucket[k + 1];
    const float* shared = scene_.SharedRadiance();
    for (uint32_t e = begin; e < end; ++e) {
      const uint32_t source = ws.entry_source[e];
      float v;
      if (shared) {
        v = c < 0 ? 1.0f : shared[static_cast<size_t>(source) * 3 + c];
      } else {
        v = c < 0 ? scene_.SampleCoverage(source) : scene_.SampleContribution(source, c);
      }
      in[ws.entry_index[e]] = v;
    }
  }

  void FindPresentInOutput(const Tile& tile, Workspace* ws) const {
    std::fill(ws->present.begin(), ws->present.end(), 0);
    for (int y = tile.y0; y < tile.y0 + tile.h; ++y) {
      for (int x = tile.x0; x < tile.x0 + tile.w; ++x) {
        const size_t p = static_cast<size_t>(y) * s_.width + x;
        if (scene_.HasLabels()) {
          ws->present[scene_.Label(p)] = 1;
          continue;
        }
        for (uint32_t s = scene_.SampleBegin(p); s < scene_.SampleEnd(p); ++s)
          ws->present[scene_.SampleLayer(s)] = 1;
      }
    }
  }

  // Index into an n x n result of output pixel (ox, oy) of the tile.
  int ValidIndex(int ox, int oy) const { return (oy + 2 * s_.radius) * g_.n + ox + 2 * s_.radius; }

  void RunLinear(const Tile& tile, Workspace* ws) const {
    const size_t count = ws->source.size();
    float* in = ws->in.data();
    for (int c = 0; c < 3; ++c) {
      for (size_t i = 0; i < count; ++i) {
        const long p = ws->source[i];
        in[i] = p >= 0 ? composite_[p * 3 + c] : 0.0f;
      }
      g_.plan->Forward(in, ws->spectrum_in.data());
      for (int k = 0; k < s_.layers; ++k) {
        if (!ws->present[k]) continue;
        Multiply(ws->spectrum_in.data(), g_.Spectrum(k, c), ws->product.data(), g_.spectrum_size);
        g_.plan->Inverse(ws->product.data(), ws->out_a.data());
        const float* blurred = ws->out_a.data();
        for (int oy = 0; oy < tile.h; ++oy) {
          for (int ox = 0; ox < tile.w; ++ox) {
            const size_t p = static_cast<size_t>(tile.y0 + oy) * s_.width + tile.x0 + ox;
            const float m = scene_.Mask(k, p);
            if (m != 0) out_->pixels[p * 3 + c] += m * blurred[ValidIndex(ox, oy)];
          }
        }
      }
    }
  }

  void RunLayered(const Tile& tile, Workspace* ws) const {
    const int size = g_.spectrum_size;
    float* in = ws->in.data();
    std::fill(ws->acc.begin(), ws->acc.end(), 0.0f);
    std::memset(ws->spectrum_cum.data(), 0, sizeof(fftwf_complex) * size);
    for (int k = s_.layers - 1; k >= 0; --k) {  // Far to near.
      if (!ws->present[k]) continue;
      ScatterLayer(k, -1, *ws, in);  // The plan may overwrite its input: refilled each time.
      g_.plan->Forward(in, ws->spectrum_mask.data());
      Accumulate(ws->spectrum_mask.data(), ws->spectrum_cum.data(), size);
      for (int c = 0; c < 3; ++c) {
        ScatterLayer(k, c, *ws, in);
        g_.plan->Forward(in, ws->spectrum_in.data());
        const fftwf_complex* h = g_.Spectrum(k, c);
        Multiply(ws->spectrum_in.data(), h, ws->product.data(), size);
        g_.plan->Inverse(ws->product.data(), ws->out_a.data());
        Multiply(ws->spectrum_mask.data(), h, ws->product.data(), size);
        g_.plan->Inverse(ws->product.data(), ws->out_b.data());
        Multiply(ws->spectrum_cum.data(), h, ws->product.data(), size);
        g_.plan->Inverse(ws->product.data(), ws->out_e.data());
        Composite(tile, s_.floors[k * 3 + c], c, ws);
      }
    }
    for (int oy = 0; oy < tile.h; ++oy) {
      for (int ox = 0; ox < tile.w; ++ox) {
        const size_t p = static_cast<size_t>(tile.y0 + oy) * s_.width + tile.x0 + ox;
        for (int c = 0; c < 3; ++c)
          out_->pixels[p * 3 + c] = ws->acc[(static_cast<size_t>(oy) * g_.valid + ox) * 3 + c];
      }
    }
  }

  // S <- A / E + (1 - B / E) S for one layer and channel, skipping pixels where E <= floor.
  void Composite(const Tile& tile, float floor, int c, Workspace* ws) const {
    const float* a = ws->out_a.data();
    const float* b = ws->out_b.data();
    const float* e = ws->out_e.data();
    for (int oy = 0; oy < tile.h; ++oy) {
      for (int ox = 0; ox < tile.w; ++ox) {
        const int i = ValidIndex(ox, oy);
        const float energy = e[i];
        if (!(energy > floor)) continue;
        const float ra = std::max(a[i], 0.0f) / energy;
        const float rb = std::clamp(b[i] / energy, 0.0f, 1.0f);
        float& acc = ws->acc[(static_cast<size_t>(oy) * g_.valid + ox) * 3 + c];
        acc = ra + (1.0f - rb) * acc;
      }
    }
  }

  const CodedImageSimulator::Impl& s_;
  const TileGrid& g_;
  const LayerScene& scene_;
  const float* composite_;
  Image* out_;
};

}  // namespace

namespace {

// The plan and bank spectra of tiles of n x n.
TileGrid MakeTileGrid(const PsfBank& bank, int n, int width, int height, bool measure_plans) {
  TileGrid g;
  g.n = n;
  g.valid = n - bank.kernel_size + 1;
  g.spectrum_size = n * (n / 2 + 1);
  g.tiles_x = (width + g.valid - 1) / g.valid;
  g.tiles_y = (height + g.valid - 1) / g.valid;
  g.plan = std::make_unique<FftwPlan2d>(n, measure_plans);
  const int layers = bank.DepthCount();
  g.spectra = FftwComplex(static_cast<size_t>(layers) * 3 * g.spectrum_size);
  FftwReal kernel(static_cast<size_t>(n) * n);
  const float scale = 1.0f / (static_cast<float>(n) * n);
  for (int k = 0; k < layers; ++k) {
    for (int c = 0; c < 3; ++c) {
      std::fill(kernel.data(), kernel.data() + kernel.size(), 0.0f);
      for (int row = 0; row < bank.kernel_size; ++row) {
        for (int col = 0; col < bank.kernel_size; ++col)
          kernel.data()[row * n + col] = bank.At(k, row, col, c);
      }
      fftwf_complex* spectrum = g.spectra.data() + static_cast<size_t>(k * 3 + c) * g.spectrum_size;
      g.plan->Forward(kernel.data(), spectrum);
      for (int i = 0; i < g.spectrum_size; ++i) {
        spectrum[i][0] *= scale;
        spectrum[i][1] *= scale;
      }
    }
  }
  return g;
}

// Per pixel, the set of layers it holds as bits (layer count <= 64).
std::vector<uint64_t> PixelLayerBits(const LayerScene& scene) {
  std::vector<uint64_t> bits(static_cast<size_t>(scene.width()) * scene.height(), 0);
  for (size_t p = 0; p < bits.size(); ++p) {
    if (scene.HasLabels()) {
      bits[p] = uint64_t{1} << scene.Label(p);
      continue;
    }
    for (uint32_t s = scene.SampleBegin(p); s < scene.SampleEnd(p); ++s)
      bits[p] |= uint64_t{1} << scene.SampleLayer(s);
  }
  return bits;
}

// The number of layers present in rows [y0, y1) x columns [x0, x1) of the image (clipped).
int LayersIn(const std::vector<uint64_t>& bits, int width, int height, int x0, int y0, int x1,
             int y1) {
  uint64_t set = 0;
  for (int y = std::max(0, y0); y < std::min(height, y1); ++y) {
    const uint64_t* row = bits.data() + static_cast<size_t>(y) * width;
    for (int x = std::max(0, x0); x < std::min(width, x1); ++x)
      set |= row[x];
  }
  return __builtin_popcountll(set);
}

// Estimated cost of a frame on grid g, in transforms of the grid's size: per tile, the layered
// model transforms 4 inputs and 9 products for each layer present in the tile's input region,
// the linear model 3 inputs plus 3 products for each layer present in its output region. (With
// reflected borders the input region can see mirrored layers; the estimate ignores them.)
double GridTransforms(const CodedImageSimulator::Impl& s, const TileGrid& g,
                      const std::vector<uint64_t>& bits) {
  const bool layered = s.options.model == CodingModel::kLayered;
  const int reach = layered ? s.radius : 0;
  double transforms = 0;
  for (int ty = 0; ty < g.tiles_y; ++ty) {
    for (int tx = 0; tx < g.tiles_x; ++tx) {
      const int x0 = tx * g.valid, y0 = ty * g.valid;
      const int present = LayersIn(bits, s.width, s.height, x0 - reach, y0 - reach,
                                   x0 + g.valid + reach, y0 + g.valid + reach);
      transforms += layered ? 13.0 * present : 3.0 + 3.0 * present;
    }
  }
  return transforms;
}

// The grid to code scene on: the one of smallest estimated cost (GridTransforms x the grid's
// cost per transform, kLargerTileCost for the doubled size). Deterministic: it depends on the
// scene only, so the same frame always gets the same tiling and the same bytes.
const TileGrid& ChooseGrid(const CodedImageSimulator::Impl& s, const LayerScene& scene) {
  if (s.grids.size() == 1 || s.layers > 64) return s.grids[0];
  const std::vector<uint64_t> bits = PixelLayerBits(scene);
  const double small = GridTransforms(s, s.grids[0], bits);
  const double large = kLargerTileCost * GridTransforms(s, s.grids[1], bits);
  return large < small ? s.grids[1] : s.grids[0];
}

}  // namespace

CodedImageSimulator::CodedImageSimulator(const PsfBank& bank, int width, int height,
                                         const CodedImageOptions& options)
    : impl_(std::make_unique<Impl>()) {
  bank.Check("PSF bank");
  options.Check();
  Ensure(width > 0 && height > 0, "coded image: image size must be positive, got " +
                                      std::to_string(width) + "x" + std::to_string(height));
  Impl& s = *impl_;
  s.width = width;
  s.height = height;
  s.layers = bank.DepthCount();
  s.kernel = bank.kernel_size;
  s.radius = bank.kernel_size / 2;
  s.options = options;
  const int n = options.fft_size > 0 ? options.fft_size : AutomaticFftSize(s.kernel);
  Ensure(n >= 2 * s.kernel - 1, "fft_size " + std::to_string(n) + " is too small for kernel size " +
                                    std::to_string(s.kernel) + " (need >= 2K - 1)");
  s.grids.push_back(MakeTileGrid(bank, n, width, height, options.measure_plans));
  // A doubled tile only pays where the image holds more than one tile of it.
  if (options.fft_size == 0 && std::max(width, height) > 2 * n - s.kernel + 1)
    s.grids.push_back(MakeTileGrid(bank, 2 * n, width, height, options.measure_plans));
  s.floors.resize(static_cast<size_t>(s.layers) * 3);
  for (int k = 0; k < s.layers; ++k) {
    for (int c = 0; c < 3; ++c)
      s.floors[k * 3 + c] = static_cast<float>(kEnergyFloor * std::abs(bank.Sum(k, c)));
  }
}

CodedImageSimulator::~CodedImageSimulator() = default;
CodedImageSimulator::CodedImageSimulator(CodedImageSimulator&&) noexcept = default;
CodedImageSimulator& CodedImageSimulator::operator=(CodedImageSimulator&&) noexcept = default;

int CodedImageSimulator::width() const {
  return impl_->width;
}
int CodedImageSimulator::height() const {
  return impl_->height;
}
int CodedImageSimulator::fft_size() const {
  return impl_->grids[0].n;
}
std::vector<int> CodedImageSimulator::fft_sizes() const {
  std::vector<int> sizes;
  for (const TileGrid& g : impl_->grids)
    sizes.push_back(g.n);
  return sizes;
}
const CodedImageOptions& CodedImageSimulator::options() const {
  return impl_->options;
}

Image CodedImageSimulator::Simulate(const LayerScene& scene, int num_threads, int* fft_size) const {
  Image out;
  SimulateInto(scene, num_threads, &out, fft_size);
  return out;
}

void CodedImageSimulator::SimulateInto(const LayerScene& scene, int num_threads, Image* out_image,
                                       int* fft_size) const {
  const Impl& s = *impl_;
  Ensure(scene.width() == s.width && scene.height() == s.height,
         "coded image: scene is " + std::to_string(scene.width()) + "x" +
             std::to_string(scene.height()) + " but the simulator was built for " +
             std::to_string(s.width) + "x" + std::to_string(s.height));
  Ensure(scene.layer_count() == s.layers,
         "coded image: scene has " + std::to_string(scene.layer_count()) +
             " layers but the PSF bank has " + std::to_string(s.layers));
  // The linear model blurs the all-in-focus image I = sum_k M_k L_k (a labelled scene holds it;
  // reading it in place avoids a fresh frame-sized allocation, whose page faults cost as much as
  // the FFTs on some VMs).
  Image composite;
  const float* composite_pixels = scene.SharedRadiance();
  if (s.options.model == CodingModel::kLinear && !composite_pixels) {
    composite = scene.Composite();
    composite_pixels = composite.pixels.data();
  }
  Image& out = *out_image;
  if (out.width != s.width || out.height != s.height || out.channels != 3) {
    out = Image(s.width, s.height, 3, 0.0f);
  } else if (s.options.model == CodingModel::kLinear) {
    std::fill(out.pixels.begin(), out.pixels.end(), 0.0f);  // The linear model accumulates.
  }
  const TileGrid& g = ChooseGrid(s, scene);
  if (fft_size) *fft_size = g.n;
  const int tile_count = g.TileCount();
  const int threads = std::min(ResolveThreadCount(num_threads), tile_count);
  std::vector<std::unique_ptr<Workspace>> workspaces;
  for (int t = 0; t < threads; ++t)
    workspaces.push_back(std::make_unique<Workspace>(g.n, g.spectrum_size, g.valid, s.layers));
  TileRunner runner(s, g, scene, composite_pixels, &out);
  ParallelFor(tile_count, threads, [&](int index, int thread) {
    const int tx = index % g.tiles_x;
    const int ty = index / g.tiles_x;
    Tile tile{tx * g.valid, ty * g.valid, 0, 0};
    tile.w = std::min(g.valid, s.width - tile.x0);
    tile.h = std::min(g.valid, s.height - tile.y0);
    runner.Run(tile, workspaces[thread].get());
  });
}

}  // namespace codedvo::optics
