// The ORB extractor (odometry/orb_features.h) on procedural value-noise textures: the share of
// features per level, spreading over the image, the low-threshold fallback, shift and rotation
// invariance of positions, angles and descriptors, thread-count independence, and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <functional>
#include <set>

#include <opencv2/core/utility.hpp>

#include "core/error.h"
#include "odometry/orb_features.h"
#include "tests/option_table_test_util.h"
#include "tests/test_util.h"

namespace codedvo::odometry {
namespace {

using codedvo::testing::ErrorOf;

// A value in [0, 1) per lattice point (x, y) and seed.
double Lattice(int64_t x, int64_t y, uint64_t seed) {
  uint64_t h = seed * 0x9E3779B97F4A7C15ull ^ static_cast<uint64_t>(x) * 0xBF58476D1CE4E5B9ull ^
               static_cast<uint64_t>(y) * 0x94D049BB133111EBull;
  h ^= h >> 31;
  h *= 0xD6E8FEB86659FD93ull;
  h ^= h >> 32;
  return static_cast<double>(h >> 11) / 9007199254740992.0;
}

// Value noise of the given period: lattice values, bilinear in between. Defined for every
// integer pixel, so a shifted or rotated image is the same texture seen elsewhere.
double ValueNoise(int x, int y, int period, uint64_t seed) {
  const int64_t ix = x >= 0 ? x / period : -((-x + period - 1) / period);
  const int64_t iy = y >= 0 ? y / period : -((-y + period - 1) / period);
  const double fx = (x - ix * period) / static_cast<double>(period);
  const double fy = (y - iy * period) / static_cast<double>(period);
  const double top = Lattice(ix, iy, seed) * (1 - fx) + Lattice(ix + 1, iy, seed) * fx;
  const double bottom = Lattice(ix, iy + 1, seed) * (1 - fx) + Lattice(ix + 1, iy + 1, seed) * fx;
  return top * (1 - fy) + bottom * fy;
}

// Texture at every scale the pyramid sees (periods min_period to 32 px), about zero-mean, in
// [-1, 1].
double Texture(int x, int y, int min_period = 2, uint64_t seed = 1) {
  double sum = 0;
  for (int period = min_period, o = 0; period <= 32; period *= 2, ++o)
    sum += ValueNoise(x, y, period, seed + o) - 0.5;
  return std::clamp(sum / 1.2, -1.0, 1.0);
}

// width x height image of grey(x, y) rounded and clamped to 0..255.
GreyImage MakeImage(int width, int height, const std::function<double(int, int)>& grey) {
  GreyImage image;
  image.width = width;
  image.height = height;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      image.pixels.push_back(static_cast<uint8_t>(std::clamp(std::lround(grey(x, y)), 0L, 255L)));
  return image;
}

GreyImage RichImage(int width, int height, int dx = 0, int dy = 0) {
  return MakeImage(width, height,
                   [=](int x, int y) { return 128 + 127 * Texture(x - dx, y - dy); });
}

int CountAtLevel(const OrbFeatures& f, int level) {
  return static_cast<int>(std::count_if(f.keypoints.begin(), f.keypoints.end(),
                                        [&](const OrbKeypoint& k) { return k.level == level; }));
}

// Index of the keypoint of f at level nearest to (x, y) within tolerance px, or -1.
int Nearest(const OrbFeatures& f, int level, float x, float y, float tolerance) {
  int best = -1;
  float best_d = tolerance;
  for (size_t i = 0; i < f.keypoints.size(); ++i) {
    const OrbKeypoint& k = f.keypoints[i];
    const float d = std::max(std::abs(k.x - x), std::abs(k.y - y));
    if (k.level == level && d <= best_d) best = static_cast<int>(i), best_d = d;
  }
  return best;
}

// |a - b| in degrees, wrapped to [0, 180].
double AngleGap(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 360.0);
  return std::min(d, 360.0 - d);
}

int Median(std::vector<int> values) {
  std::sort(values.begin(), values.end());
  return values.empty() ? -1 : values[values.size() / 2];
}

// Prints the wall and CPU time of ExtractOrb on image with OpenCV on one thread.
void PrintTimePerFrame(const char* what, const GreyImage& image) {
  const int saved = cv::getNumThreads();
  cv::setNumThreads(1);
  const int runs = 20;
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  for (int i = 0; i < runs; ++i)
    ExtractOrb(image, OrbOptions());
  const double cpu_ms = 1000.0 * (std::clock() - cpu_start) / CLOCKS_PER_SEC / runs;
  const std::chrono::duration<double, std::milli> wall = std::chrono::steady_clock::now() - start;
  cv::setNumThreads(saved);
  std::printf("ExtractOrb 640x480, 1000 features, one thread, %s: %.2f ms wall, %.2f ms CPU\n",
              what, wall.count() / runs, cpu_ms);
}

TEST(OrbFeatures, FillsEveryLevelWithItsShare) {
  const GreyImage image = RichImage(640, 480);
  const OrbFeatures f = ExtractOrb(image, OrbOptions());
  // 1000 (1 - 1/1.2) / (1 - 1.2^-8) 1.2^-l rounded, the last level the rest of 1000.
  const int expected[8] = {217, 181, 151, 126, 105, 87, 73, 60};
  ASSERT_EQ(f.level_scales.size(), 8u);
  for (int l = 0; l < 8; ++l) {
    EXPECT_NEAR(f.level_scales[l], std::pow(1.2, l), 1e-12);
    EXPECT_EQ(CountAtLevel(f, l), expected[l]) << "level " << l;
  }
  ASSERT_EQ(f.keypoints.size(), 1000u);
  ASSERT_EQ(f.descriptors.size(), 1000u);
  std::set<OrbDescriptor> distinct(f.descriptors.begin(), f.descriptors.end());
  EXPECT_GT(distinct.size(), 990u);
  for (const OrbKeypoint& k : f.keypoints) {
    // Corners keep 19 level pixels from the border (at level 0 exactly 19).
    const float margin = 19 * static_cast<float>(f.level_scales[k.level]) - 2.0f;
    EXPECT_GE(k.x, margin);
    EXPECT_GE(k.y, margin);
    EXPECT_LE(k.x, 639 - margin);
    EXPECT_LE(k.y, 479 - margin);
    EXPECT_GE(k.angle_deg, 0.0f);
    EXPECT_LT(k.angle_deg, 360.0f);
    EXPECT_GE(k.response, 20.0f);  // Rich texture: no cell needs the fallback threshold.
  }
  // Time per frame on one thread (printed, not asserted): on this texture, which has a corner
  // every 16 pixels or so at level 0, and on a milder one, nearer to camera images.
  const GreyImage mild =
      MakeImage(640, 480, [](int x, int y) { return 128 + 60 * Texture(x, y, 4); });
  EXPECT_EQ(ExtractOrb(mild, OrbOptions()).keypoints.size(), 1000u);
  PrintTimePerFrame("rich texture", image);
  PrintTimePerFrame("mild texture", mild);
}

TEST(OrbFeatures, SmallImageUsesTheLevelsThatFit) {
  // 160 x 120: level 7 would be 45 x 33 pixels, too small for a 19 px border on both sides.
  const OrbFeatures f = ExtractOrb(RichImage(160, 120), OrbOptions());
  for (int l = 0; l < 7; ++l)
    EXPECT_GT(CountAtLevel(f, l), 0) << "level " << l;
  EXPECT_EQ(CountAtLevel(f, 7), 0);
  EXPECT_EQ(f.level_scales.size(), 8u);
  EXPECT_EQ(f.keypoints.size(), f.descriptors.size());
  for (const OrbKeypoint& k : f.keypoints) {
    EXPECT_GE(std::min(k.x, k.y), 18.0f);
    EXPECT_LE(k.x, 141.0f);
    EXPECT_LE(k.y, 101.0f);
  }
}

TEST(OrbFeatures, SpreadsOverTheImage) {
  // The top-left quadrant has full contrast, the rest a quarter of it: keeping the strongest
  // corners would crowd that quadrant; the quadtree spreads them.
  const GreyImage image = MakeImage(
      640, 480, [](int x, int y) { return 128 + (x < 320 && y < 240 ? 127 : 32) * Texture(x, y); });
  const OrbFeatures f = ExtractOrb(image, OrbOptions());
  int cells[4][4] = {};
  int top_left = 0;
  for (const OrbKeypoint& k : f.keypoints) {
    ++cells[static_cast<int>(k.y / 120)][static_cast<int>(k.x / 160)];
    top_left += k.x < 320 && k.y < 240;
  }
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      EXPECT_GE(cells[r][c], 25) << "cell row " << r << " column " << c;
  EXPECT_EQ(f.keypoints.size(), 1000u);
  // The quadtree splits where corners are dense, so the quadrant gets more than a quarter, but
  // far from all: its corners are the 1000 strongest by a wide margin.
  EXPECT_LT(top_left, 500);
}

TEST(OrbFeatures, LowContrastCellsFallBackToTheMinThreshold) {
  // Left half: grey levels within 18 of each other, so FAST at 20 finds nothing there.
  const GreyImage image = MakeImage(640, 480, [](int x, int y) {
    return x < 320 ? 109.5 + 9.5 * std::clamp(3 * Texture(x, y), -1.0, 1.0)
                   : 128 + 127 * Texture(x, y);
  });
  auto left = [](const OrbFeatures& f) {
    return std::count_if(f.keypoints.begin(), f.keypoints.end(),
                         [](const OrbKeypoint& k) { return k.x < 256; });
  };
  OrbOptions options;
  const OrbFeatures fallback = ExtractOrb(image, options);
  EXPECT_GT(left(fallback), 150);  // About its share of the area, 40 %, at fewer corners.
  options.min_fast_threshold = 20;
  options.lowest_fast_threshold = 20;
  const OrbFeatures strict = ExtractOrb(image, options);
  EXPECT_EQ(left(strict), 0);
  EXPECT_GT(strict.keypoints.size(), 900u);  // The right half takes the whole share.
}

// Blurred images (coded frames) keep detail only a few grey levels deep: while a level is short
// of its share after FAST at 7, its empty cells are searched again at lowest_fast_threshold. A
// textured image, whose levels fill at 20 and 7, is left as it was.
TEST(OrbFeatures, FaintImagesFallBackToTheLowestThreshold) {
  // Grey levels within 6 of each other everywhere: below FAST at 7.
  const GreyImage faint = MakeImage(
      640, 480, [](int x, int y) { return 110.5 + 3 * std::clamp(3 * Texture(x, y), -1.0, 1.0); });
  OrbOptions options;
  EXPECT_GT(ExtractOrb(faint, options).keypoints.size(), 300u);
  OrbOptions no_third = options;
  no_third.lowest_fast_threshold = options.min_fast_threshold;
  EXPECT_EQ(ExtractOrb(faint, no_third).keypoints.size(), 0u);
  // Faint left half, textured right half: the right half fills every level's share at 20, so
  // the faint cells are not searched (noise corners on plain walls cost ATE).
  const GreyImage half = MakeImage(640, 480, [](int x, int y) {
    return x < 320 ? 110.5 + 3 * std::clamp(3 * Texture(x, y), -1.0, 1.0)
                   : 128 + 127 * Texture(x, y);
  });
  const OrbFeatures h = ExtractOrb(half, options);
  EXPECT_EQ(std::count_if(h.keypoints.begin(), h.keypoints.end(),
                          [](const OrbKeypoint& k) { return k.x < 300; }),
            0);
  const GreyImage rich = RichImage(640, 480);
  const OrbFeatures a = ExtractOrb(rich, options), b = ExtractOrb(rich, no_third);
  ASSERT_EQ(a.keypoints.size(), b.keypoints.size());
  for (size_t i = 0; i < a.keypoints.size(); ++i) {
    EXPECT_EQ(a.keypoints[i].x, b.keypoints[i].x);
    EXPECT_EQ(a.descriptors[i], b.descriptors[i]);
  }
}

TEST(OrbFeatures, ShiftedImageGivesShiftedKeypointsAndEqualDescriptors) {
  const int dx = 7, dy = 5;
  const OrbFeatures a = ExtractOrb(RichImage(640, 480), OrbOptions());
  const OrbFeatures b = ExtractOrb(RichImage(640, 480, dx, dy), OrbOptions());
  int level0_matches = 0;
  std::vector<int> distances;
  for (size_t i = 0; i < a.keypoints.size(); ++i) {
    const OrbKeypoint& k = a.keypoints[i];
    const float scale = static_cast<float>(a.level_scales[k.level]);
    const int j = Nearest(b, k.level, k.x + dx, k.y + dy, k.level == 0 ? 0.01f : scale);
    if (j < 0) continue;
    distances.push_back(HammingDistance(a.descriptors[i], b.descriptors[j]));
    if (k.level != 0) continue;
    ++level0_matches;
    // Far from both borders the level-0 patch is the same pixels: the same angle and bits.
    const OrbKeypoint& m = b.keypoints[j];
    if (std::min({k.x, k.y, m.x, m.y}) >= 25 && std::max(k.x, m.x) <= 614 &&
        std::max(k.y, m.y) <= 454) {
      EXPECT_EQ(k.angle_deg, m.angle_deg);
      EXPECT_EQ(k.response, m.response);
      EXPECT_EQ(HammingDistance(a.descriptors[i], b.descriptors[j]), 0);
    }
  }
  EXPECT_GT(level0_matches, 100);  // Of 217: the grid moves with the image only in part.
  EXPECT_GT(distances.size(), 400u);
  EXPECT_LT(Median(distances), 20);
}

TEST(OrbFeatures, RotatedImageGivesRotatedAnglesAndMatchingDescriptors) {
  const int w = 640, h = 480;
  const GreyImage image = RichImage(w, h);
  // Turned by 90 degrees: pixel (x, y) of image lands at (y, w - 1 - x).
  const GreyImage turned = MakeImage(h, w, [&](int u, int v) { return image.At(w - 1 - v, u); });
  const OrbFeatures a = ExtractOrb(image, OrbOptions());
  const OrbFeatures b = ExtractOrb(turned, OrbOptions());
  std::vector<int> level0_distances, distances;
  int within_one_degree = 0;
  for (size_t i = 0; i < a.keypoints.size(); ++i) {
    const OrbKeypoint& k = a.keypoints[i];
    const float scale = static_cast<float>(a.level_scales[k.level]);
    const int j = Nearest(b, k.level, k.y, w - 1 - k.x, k.level == 0 ? 0.01f : scale + 0.5f);
    if (j < 0) continue;
    // The centroid turns with the image: the angle drops by 90 degrees.
    const double gap = AngleGap(b.keypoints[j].angle_deg, k.angle_deg - 90);
    within_one_degree += gap < 1;
    const int distance = HammingDistance(a.descriptors[i], b.descriptors[j]);
    distances.push_back(distance);
    if (k.level == 0) level0_distances.push_back(distance);
  }
  EXPECT_GT(level0_distances.size(), 60u);
  EXPECT_GT(distances.size(), 300u);
  EXPECT_GT(within_one_degree, 0.9 * distances.size());
  EXPECT_LE(Median(level0_distances), 4);
  EXPECT_LT(Median(distances), 20);
  // Unrelated keypoints differ in about half the bits.
  std::vector<int> unrelated;
  for (size_t i = 0; i + 1 < a.descriptors.size(); i += 7)
    unrelated.push_back(HammingDistance(a.descriptors[i], b.descriptors[(i * 31 + 5) % 1000]));
  EXPECT_GT(Median(unrelated), 90);
}

void ExpectSame(const OrbFeatures& a, const OrbFeatures& b) {
  ASSERT_EQ(a.keypoints.size(), b.keypoints.size());
  ASSERT_EQ(a.descriptors.size(), b.descriptors.size());
  for (size_t i = 0; i < a.keypoints.size(); ++i) {
    EXPECT_EQ(a.keypoints[i].x, b.keypoints[i].x);
    EXPECT_EQ(a.keypoints[i].y, b.keypoints[i].y);
    EXPECT_EQ(a.keypoints[i].level, b.keypoints[i].level);
    EXPECT_EQ(a.keypoints[i].angle_deg, b.keypoints[i].angle_deg);
    EXPECT_EQ(a.keypoints[i].response, b.keypoints[i].response);
    EXPECT_EQ(a.descriptors[i], b.descriptors[i]);
  }
  EXPECT_EQ(a.level_scales, b.level_scales);
}

TEST(OrbFeatures, SameResultTwiceAndForAnyThreadCount) {
  const GreyImage image = RichImage(640, 480);
  const int saved = cv::getNumThreads();
  cv::setNumThreads(1);
  const OrbFeatures one = ExtractOrb(image, OrbOptions());
  cv::setNumThreads(2);
  const OrbFeatures two = ExtractOrb(image, OrbOptions());
  const OrbFeatures again = ExtractOrb(image, OrbOptions());
  cv::setNumThreads(saved);
  const OrbFeatures all = ExtractOrb(image, OrbOptions());
  ASSERT_EQ(one.keypoints.size(), 1000u);
  ExpectSame(one, two);
  ExpectSame(two, again);
  ExpectSame(one, all);
}

TEST(OrbFeatures, HammingDistanceCountsDifferingBits) {
  const OrbDescriptor zero{};
  const uint64_t ones = ~0ull;
  const OrbDescriptor all{ones, ones, ones, ones};
  OrbDescriptor one_bit{};
  one_bit[2] = 1ull << 37;
  EXPECT_EQ(HammingDistance(zero, zero), 0);
  EXPECT_EQ(HammingDistance(all, all), 0);
  EXPECT_EQ(HammingDistance(zero, all), 256);
  EXPECT_EQ(HammingDistance(zero, one_bit), 1);
  EXPECT_EQ(HammingDistance(all, one_bit), 255);
  EXPECT_EQ(HammingDistance(OrbDescriptor{0xFF, 0, 0, 1ull << 63}, OrbDescriptor{0x0F, 0, 0, 0}),
            5);
}

TEST(OrbFeatures, CheckNamesTheField) {
  auto error = [](const std::function<void(OrbOptions&)>& change) {
    OrbOptions o;
    change(o);
    return ErrorOf([&] { o.Check(); });
  };
  EXPECT_EQ(error([](OrbOptions&) {}), "");
  EXPECT_EQ(error([](OrbOptions& o) { o.features = 49; }), "orb: features must be in [50, 100000]");
  EXPECT_EQ(error([](OrbOptions& o) { o.features = 100001; }),
            "orb: features must be in [50, 100000]");
  EXPECT_EQ(error([](OrbOptions& o) { o.levels = 0; }), "orb: levels must be in [1, 16]");
  EXPECT_EQ(error([](OrbOptions& o) { o.levels = 17; }), "orb: levels must be in [1, 16]");
  EXPECT_EQ(error([](OrbOptions& o) { o.scale_factor = 1; }),
            "orb: scale_factor must be in (1, 4]");
  EXPECT_EQ(error([](OrbOptions& o) { o.scale_factor = NAN; }),
            "orb: scale_factor must be in (1, 4]");
  EXPECT_EQ(error([](OrbOptions& o) { o.scale_factor = 4; }), "");
  EXPECT_EQ(error([](OrbOptions& o) { o.fast_threshold = 0; }),
            "orb: fast_threshold must be in [1, 255]");
  EXPECT_EQ(error([](OrbOptions& o) { o.fast_threshold = 256; }),
            "orb: fast_threshold must be in [1, 255]");
  EXPECT_EQ(error([](OrbOptions& o) { o.min_fast_threshold = 21; }),
            "orb: min_fast_threshold must be in [1, fast_threshold]");
  EXPECT_EQ(error([](OrbOptions& o) { o.min_fast_threshold = 0; }),
            "orb: min_fast_threshold must be in [1, fast_threshold]");
  // ExtractOrb checks its options.
  OrbOptions bad;
  bad.levels = 0;
  EXPECT_EQ(ErrorOf([&] { ExtractOrb(RichImage(64, 64), bad); }), "orb: levels must be in [1, 16]");
}

TEST(OrbFeatures, TableBindsEveryField) {
  const OptionTable<OrbOptions> table = OrbOptions::Table();
  std::vector<std::string> keys, flags;
  for (const auto& field : table.fields()) {
    keys.push_back(field.key);
    flags.push_back(field.FlagName());
  }
  EXPECT_EQ(keys, (std::vector<std::string>{"features", "levels", "scale_factor", "fast_threshold",
                                            "min_fast_threshold", "lowest_fast_threshold"}));
  EXPECT_EQ(flags, (std::vector<std::string>{"orb-features", "orb-levels", "orb-scale-factor",
                                             "orb-fast-threshold", "orb-min-fast-threshold",
                                             "orb-lowest-fast-threshold"}));
  OrbOptions changed;
  changed.features = 500;
  changed.scale_factor = 1.5;
  codedvo::testing::ExpectJsonRoundTrip(table, changed);
  OrbOptions read;
  table.ReadJson({{"levels", 4}, {"min_fast_threshold", 5}}, "orb.json", &read);
  EXPECT_EQ(read.levels, 4);
  EXPECT_EQ(read.min_fast_threshold, 5);
  EXPECT_EQ(read.features, 1000);
}

TEST(OrbFeatures, RejectsSmallOrInconsistentImages) {
  EXPECT_EQ(ErrorOf([] { ExtractOrb(RichImage(20, 20), OrbOptions()); }),
            "orb: image is 20 x 20 pixels; needs at least 39 x 39");
  EXPECT_EQ(ErrorOf([] { ExtractOrb(RichImage(38, 100), OrbOptions()); }),
            "orb: image is 38 x 100 pixels; needs at least 39 x 39");
  GreyImage short_rows = RichImage(64, 48);
  short_rows.pixels.pop_back();
  EXPECT_EQ(ErrorOf([&] { ExtractOrb(short_rows, OrbOptions()); }),
            "orb: image has 3071 pixels, expected 64 x 48 = 3072");
  // The smallest image has one pixel to detect in, (19, 19): the corner of a bright square
  // there is found, its centroid straight down the diagonal.
  const GreyImage smallest =
      MakeImage(39, 39, [](int x, int y) { return x >= 19 && y >= 19 ? 200 : 100; });
  const OrbFeatures f = ExtractOrb(smallest, OrbOptions());
  ASSERT_EQ(f.keypoints.size(), 1u);
  EXPECT_EQ(f.descriptors.size(), 1u);
  EXPECT_EQ(f.keypoints[0].x, 19.0f);
  EXPECT_EQ(f.keypoints[0].y, 19.0f);
  EXPECT_EQ(f.keypoints[0].level, 0);
  EXPECT_FLOAT_EQ(f.keypoints[0].angle_deg, 45.0f);
}

}  // namespace
}  // namespace codedvo::odometry
