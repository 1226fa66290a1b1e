#include "optics/coded_image.h"

#include <algorithm>
#include <cstring>
#include <vector>

#include "core/error.h"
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
  Ensure(fft_size >= 0,
         "fft_size must be 0 (automatic) or positive, got " + std::to_string(fft_size));
  Ensure(fft_size % 2 == 0, "fft_size must be even, got " + std::to_string(fft_size));
}

int AutomaticFftSize(int kernel_size) {
  // Small tiles touch fewer layers (per-tile culling) but waste 2 (K - 1) / N of each side on the
  // overlap; measured with the 27-layer 23x23 bank, N = 64 beats 96 and 128 for both models.
  const double wanted = std::max(64.0, 2.5 * (kernel_size - 1));
  int n = 64;
  while (n < wanted)
    n *= 2;
  return n;
}

struct CodedImageSimulator::Impl {
  int width = 0;
  int height = 0;
  int layers = 0;
  int kernel = 0;
  int radius = 0;
  int n = 0;
  int valid = 0;  // Valid outputs per tile side, n - kernel + 1.
  int spectrum_size = 0;
  int tiles_x = 0;
  int tiles_y = 0;
  CodedImageOptions options;
  std::unique_ptr<FftwPlan2d> plan;
  FftwComplex spectra;        // layers * 3 spectra, each scaled by 1 / n^2.
  std::vector<float> floors;  // kEnergyFloor * PSF sum, per (layer, channel).

  const fftwf_complex* Spectrum(int k, int c) const {
    return spectra.data() + static_cast<size_t>(k * 3 + c) * spectrum_size;
  }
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
  TileRunner(const CodedImageSimulator::Impl& sim, const LayerScene& scene, const float* composite,
             Image* out)
      : s_(sim), scene_(scene), composite_(composite), out_(out) {}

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
    const int n = s_.n;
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
  int ValidIndex(int ox, int oy) const { return (oy + 2 * s_.radius) * s_.n + ox + 2 * s_.radius; }

  void RunLinear(const Tile& tile, Workspace* ws) const {
    const size_t count = ws->source.size();
    float* in = ws->in.data();
    for (int c = 0; c < 3; ++c) {
      for (size_t i = 0; i < count; ++i) {
        const long p = ws->source[i];
        in[i] = p >= 0 ? composite_[p * 3 + c] : 0.0f;
      }
      s_.plan->Forward(in, ws->spectrum_in.data());
      for (int k = 0; k < s_.layers; ++k) {
        if (!ws->present[k]) continue;
        Multiply(ws->spectrum_in.data(), s_.Spectrum(k, c), ws->product.data(), s_.spectrum_size);
        s_.plan->Inverse(ws->product.data(), ws->out_a.data());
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
    const int size = s_.spectrum_size;
    float* in = ws->in.data();
    std::fill(ws->acc.begin(), ws->acc.end(), 0.0f);
    std::memset(ws->spectrum_cum.data(), 0, sizeof(fftwf_complex) * size);
    for (int k = s_.layers - 1; k >= 0; --k) {  // Far to near.
      if (!ws->present[k]) continue;
      ScatterLayer(k, -1, *ws, in);  // The plan may overwrite its input: refilled each time.
      s_.plan->Forward(in, ws->spectrum_mask.data());
      Accumulate(ws->spectrum_mask.data(), ws->spectrum_cum.data(), size);
      for (int c = 0; c < 3; ++c) {
        ScatterLayer(k, c, *ws, in);
        s_.plan->Forward(in, ws->spectrum_in.data());
        const fftwf_complex* h = s_.Spectrum(k, c);
        Multiply(ws->spectrum_in.data(), h, ws->product.data(), size);
        s_.plan->Inverse(ws->product.data(), ws->out_a.data());
        Multiply(ws->spectrum_mask.data(), h, ws->product.data(), size);
        s_.plan->Inverse(ws->product.data(), ws->out_b.data());
        Multiply(ws->spectrum_cum.data(), h, ws->product.data(), size);
        s_.plan->Inverse(ws->product.data(), ws->out_e.data());
        Composite(tile, s_.floors[k * 3 + c], c, ws);
      }
    }
    for (int oy = 0; oy < tile.h; ++oy) {
      for (int ox = 0; ox < tile.w; ++ox) {
        const size_t p = static_cast<size_t>(tile.y0 + oy) * s_.width + tile.x0 + ox;
        for (int c = 0; c < 3; ++c)
          out_->pixels[p * 3 + c] = ws->acc[(static_cast<size_t>(oy) * s_.valid + ox) * 3 + c];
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
        float& acc = ws->acc[(static_cast<size_t>(oy) * s_.valid + ox) * 3 + c];
        acc = ra + (1.0f - rb) * acc;
      }
    }
  }

  const CodedImageSimulator::Impl& s_;
  const LayerScene& scene_;
  const float* composite_;
  Image* out_;
};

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
  s.n = options.fft_size > 0 ? options.fft_size : AutomaticFftSize(s.kernel);
  Ensure(s.n >= 2 * s.kernel - 1, "fft_size " + std::to_string(s.n) +
                                      " is too small for kernel size " + std::to_string(s.kernel) +
                                      " (need >= 2K - 1)");
  s.valid = s.n - s.kernel + 1;
  s.spectrum_size = s.n * (s.n / 2 + 1);
  s.tiles_x = (width + s.valid - 1) / s.valid;
  s.tiles_y = (height + s.valid - 1) / s.valid;
  s.plan = std::make_unique<FftwPlan2d>(s.n, options.measure_plans);
  s.spectra = FftwComplex(static_cast<size_t>(s.layers) * 3 * s.spectrum_size);
  s.floors.resize(static_cast<size_t>(s.layers) * 3);
  FftwReal kernel(static_cast<size_t>(s.n) * s.n);
  const float scale = 1.0f / (static_cast<float>(s.n) * s.n);
  for (int k = 0; k < s.layers; ++k) {
    for (int c = 0; c < 3; ++c) {
      std::fill(kernel.data(), kernel.data() + kernel.size(), 0.0f);
      for (int row = 0; row < s.kernel; ++row) {
        for (int col = 0; col < s.kernel; ++col)
          kernel.data()[row * s.n + col] = bank.At(k, row, col, c);
      }
      fftwf_complex* spectrum = s.spectra.data() + static_cast<size_t>(k * 3 + c) * s.spectrum_size;
      s.plan->Forward(kernel.data(), spectrum);
      for (int i = 0; i < s.spectrum_size; ++i) {
        spectrum[i][0] *= scale;
        spectrum[i][1] *= scale;
      }
      s.floors[k * 3 + c] = static_cast<float>(kEnergyFloor * std::abs(bank.Sum(k, c)));
    }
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
  return impl_->n;
}
const CodedImageOptions& CodedImageSimulator::options() const {
  return impl_->options;
}

Image CodedImageSimulator::Simulate(const LayerScene& scene, int num_threads) const {
  Image out;
  SimulateInto(scene, num_threads, &out);
  return out;
}

void CodedImageSimulator::SimulateInto(const LayerScene& scene, int num_threads,
                                       Image* out_image) const {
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
  const int tile_count = s.tiles_x * s.tiles_y;
  const int threads = std::min(ResolveThreadCount(num_threads), tile_count);
  std::vector<std::unique_ptr<Workspace>> workspaces;
  for (int t = 0; t < threads; ++t)
    workspaces.push_back(std::make_unique<Workspace>(s.n, s.spectrum_size, s.valid, s.layers));
  TileRunner runner(s, scene, composite_pixels, &out);
  ParallelFor(tile_count, threads, [&](int index, int thread) {
    const int tx = index % s.tiles_x;
    const int ty = index / s.tiles_x;
    Tile tile{tx * s.valid, ty * s.valid, 0, 0};
    tile.w = std::min(s.valid, s.width - tile.x0);
    tile.h = std::min(s.valid, s.height - tile.y0);
    runner.Run(tile, workspaces[thread].get());
  });
}

}  // namespace codedvo::optics
