// bench_code: seconds per 640x480 coded frame for the linear and layered models with the
// published 27-layer CodedVO bank (23x23x3), 2 threads, on a deterministic synthetic textured
// RGB-D frame whose depth covers the whole bank range (near card, board, far wall and a floor
// that slants from 0.55 m to beyond 6 m). Prints the median of several runs after a warm-up,
// peak memory (getrusage ru_maxrss), the targets of issue 2, CodedVO's Python generator times
// (quoted, not measured here) and an in-run direct (spatial, non-FFT) implementation of the same
// models as a measured peer.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "core/synthetic_rgbd.h"
#include "optics/coded_image.h"
#include "optics/coded_image_direct.h"
#include "optics/layer_scene.h"
#include "optics/optics_options.h"
#include "optics/psf_bank_io.h"

namespace {

using namespace codedvo;
using namespace codedvo::optics;
using Clock = std::chrono::steady_clock;

constexpr int kWidth = 640, kHeight = 480, kThreads = 2, kRuns = 7;
constexpr double kLayeredTarget = 0.4, kLinearTarget = 0.08, kMemoryTargetMb = 1024;
constexpr double kPythonLinear = 0.90, kPythonLayered = 38.7;  // Quoted from issue 2.

double Seconds(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double PeakMemoryMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;  // Linux: kilobytes.
}

// Process CPU seconds (user + system, all threads) so far.
double CpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec +
         1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Median wall seconds per Simulate over kRuns after one warm-up run; *cpu_seconds gets the mean
// CPU seconds (all threads) per run, which a loaded machine inflates less than wall time.
double TimeModel(const CodedImageSimulator& sim, const LayerScene& scene, double* cpu_seconds,
                 double* fastest) {
  Image out;  // Reused across frames, as a batch loop would.
  sim.SimulateInto(scene, kThreads, &out);
  std::vector<double> times;
  const double cpu_start = CpuSeconds();
  for (int i = 0; i < kRuns; ++i) {
    const auto start = Clock::now();
    sim.SimulateInto(scene, kThreads, &out);
    times.push_back(Seconds(start));
  }
  *cpu_seconds = (CpuSeconds() - cpu_start) / kRuns;
  *fastest = *std::min_element(times.begin(), times.end());
  return Median(times);
}

int Run(const std::string& bank_path, int fft_size) {
  const OpticsOptions optics;
  const PsfBank bank = ReadPsfBank(bank_path, optics.DepthsM());
  SyntheticRgbdOptions frame_options;
  frame_options.width = kWidth;
  frame_options.height = kHeight;
  frame_options.near_depth_m = 0.55;
  frame_options.mid_depth_m = 1.6;
  frame_options.far_depth_m = 5.0;
  frame_options.slanted_floor = true;
  const RgbdFrame frame = MakeSyntheticRgbd(frame_options);
  const std::vector<uint16_t> labels =
      AssignLayers(frame.depth_m, bank.depths_m, InvalidDepthPolicy::kError, "synthetic depth");
  std::vector<int> used(bank.DepthCount(), 0);
  for (uint16_t l : labels)
    used[l] = 1;
  const int layers_used = static_cast<int>(std::count(used.begin(), used.end(), 1));
  const LayerScene scene = LayerScene::FromLabels(frame.rgb_linear, labels, bank.DepthCount());

  std::printf(
      "bench_code: %dx%d, %d-layer bank %dx%dx3 (%s), %d threads, %d of %d layers "
      "occupied\n",
      kWidth, kHeight, bank.DepthCount(), bank.kernel_size, bank.kernel_size, bank_path.c_str(),
      kThreads, layers_used, bank.DepthCount());
  double seconds[2] = {0, 0};
  const CodingModel models[2] = {CodingModel::kLinear, CodingModel::kLayered};
  for (int m = 0; m < 2; ++m) {
    CodedImageOptions options;
    options.model = models[m];
    options.measure_plans = true;
    options.fft_size = fft_size;
    const auto start = Clock::now();
    const CodedImageSimulator sim(bank, kWidth, kHeight, options);
    const double setup = Seconds(start);
    double cpu = 0, fastest = 0;
    seconds[m] = TimeModel(sim, scene, &cpu, &fastest);
    std::printf(
        "  %-8s %.4f s/frame wall (median of %d after a warm-up; fastest %.4f), %.4f CPU "
        "s/frame; setup %.2f s, FFT %d\n",
        CodingModelName(models[m]).c_str(), seconds[m], kRuns, fastest, cpu, setup, sim.fft_size());
  }
  const double peak_mb = PeakMemoryMb();
  std::printf("  peak memory %.0f MB (ru_maxrss)\n", peak_mb);

  // In-run peer: the direct spatial evaluation of the same equations. Linear on the full frame;
  // layered on a 160x120 crop across the occlusion edges, scaled by the area ratio (16).
  CodedImageOptions direct_options;
  auto start = Clock::now();
  SimulateDirect(bank, scene, direct_options, {}, kThreads);
  const double direct_linear = Seconds(start);
  direct_options.model = CodingModel::kLayered;
  const PixelRegion crop{400, 300, 160, 120};
  start = Clock::now();
  SimulateDirect(bank, scene, direct_options, crop, kThreads);
  const double direct_layered =
      Seconds(start) * (static_cast<double>(kWidth) * kHeight) / (crop.width * crop.height);

  auto verdict = [](bool ok) { return ok ? "meets" : "MISSES"; };
  std::printf("\n  %-10s %12s %10s %22s %26s\n", "model", "ours s/frm", "target",
              "direct (measured here)", "CodedVO Python (quoted)");
  std::printf("  %-10s %12.4f %10.2f %22.3f %26.2f\n", "linear", seconds[0], kLinearTarget,
              direct_linear, kPythonLinear);
  std::printf("  %-10s %12.4f %10.2f %22.3f %26.2f\n", "layered", seconds[1], kLayeredTarget,
              direct_layered, kPythonLayered);
  std::printf(
      "  direct layered measured on a %dx%d crop and scaled x%.0f; CodedVO Python figures "
      "are quoted from issue 2 (2-core machine, PyTorch 1.13 CPU), not measured here\n",
      crop.width, crop.height,
      (static_cast<double>(kWidth) * kHeight) / (crop.width * crop.height));
  std::printf("  speed-up vs quoted Python: linear %.0fx, layered %.0fx\n",
              kPythonLinear / seconds[0], kPythonLayered / seconds[1]);
  std::printf(
      "  targets: linear <= %.2f s (%s), layered <= %.2f s (%s), peak memory <= %.0f MB "
      "(%s)\n",
      kLinearTarget, verdict(seconds[0] <= kLinearTarget), kLayeredTarget,
      verdict(seconds[1] <= kLayeredTarget), kMemoryTargetMb, verdict(peak_mb <= kMemoryTargetMb));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string bank =
      argc > 1 ? argv[1]
               : std::string(CODEDVO_SHARED_DIR) + "/reference/codedvo/phasecam-psfs-27.npy";
  try {
    return Run(bank, argc > 2 ? std::stoi(argv[2]) : 0);  // Optional: bank file, FFT size.
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_code: error: %s\n", e.what());
    return 1;
  }
}
