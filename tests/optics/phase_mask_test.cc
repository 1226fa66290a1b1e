// Pupil maps and optics options: the PhaseCam3D aperture, text parsing errors, depth samples,
// the defocus phase and strict JSON.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "core/error.h"
#include "optics/optics_options.h"
#include "optics/phase_mask.h"
#include "tests/core/test_dir.h"
#include "tests/optics/optics_test_util.h"
#include "tests/test_util.h"

namespace codedvo::optics {
namespace {

using testing::ErrorOf;

using testing::ReferencePath;

void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path) << text;
}

std::string Matrix(int n, const std::string& value) {
  std::string text;
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c)
      text += value + (c + 1 < n ? " " : "\n");
  }
  return text;
}

TEST(Aperture, DefaultEqualsPhaseCam3DApertureIdx) {
  const OpticsOptions options;
  const PupilMap circular = CircularAperture(options.pupil_samples, options.pupil_extent);
  const TextMatrix reference = ReadTextMatrix(ReferencePath("phasecam3d/aperture_idx.txt"));
  ASSERT_EQ(reference.rows, 23);
  ASSERT_EQ(reference.columns, 23);
  ASSERT_EQ(circular.values.size(), reference.values.size());
  int ones = 0;
  for (size_t i = 0; i < reference.values.size(); ++i) {
    EXPECT_EQ(circular.values[i], reference.values[i]) << "pixel " << i;
    ones += circular.values[i] == 1.0;
  }
  EXPECT_EQ(ones, 317);
}

TEST(Aperture, ReadFromFileMatchesCircular) {
  const PupilMap read = ReadAperture(ReferencePath("phasecam3d/aperture_idx.txt"), 23);
  EXPECT_EQ(read.values, CircularAperture(23, 1.1).values);
}

TEST(Aperture, BadFilesAreErrors) {
  testing::TempDir dir;
  WriteText(dir / "two.txt", Matrix(3, "2"));
  EXPECT_NE(ErrorOf([&] { ReadAperture(dir / "two.txt", 3); }).find("[0, 1]"), std::string::npos);
  WriteText(dir / "zero.txt", Matrix(3, "0"));
  EXPECT_NE(ErrorOf([&] { ReadAperture(dir / "zero.txt", 3); }).find("zero everywhere"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { ReadAperture(dir / "zero.txt", 4); }).find("expected 4 x 4"),
            std::string::npos);
}

TEST(PupilCoordinates, MatchesLinspace) {
  const std::vector<double> x = PupilCoordinates(23, 1.1);
  EXPECT_DOUBLE_EQ(x.front(), -1.1);
  EXPECT_DOUBLE_EQ(x[11], 0.0);
  EXPECT_DOUBLE_EQ(x.back(), 1.1);
  EXPECT_NEAR(x[1] - x[0], 0.1, 1e-15);
}

TEST(HeightMap, ReadsFisherMask) {
  const PupilMap map = ReadHeightMap(ReferencePath("phasecam3d/FisherMask_HeightMap.txt"), 23);
  ASSERT_EQ(map.size, 23);
  double lo = 1, hi = -1;
  for (double h : map.values) {
    lo = std::min(lo, h);
    hi = std::max(hi, h);
  }
  EXPECT_EQ(lo, 0.0);
  EXPECT_NEAR(hi, 1.43e-6, 0.01e-6);
  EXPECT_EQ(map.provenance["source"], "height_map");
}

TEST(HeightMap, ErrorsNameFileAndLine) {
  testing::TempDir dir;
  const auto ragged = dir / "ragged.txt";
  WriteText(ragged, "1 2 3\n4 5 6\n7 8\n");
  std::string error = ErrorOf([&] { ReadHeightMap(ragged, 3); });
  EXPECT_NE(error.find(ragged.string()), std::string::npos) << error;
  EXPECT_NE(error.find("line 3"), std::string::npos) << error;

  const auto word = dir / "word.txt";
  WriteText(word, "1 2 3\n4 x5 6\n7 8 9\n");
  error = ErrorOf([&] { ReadHeightMap(word, 3); });
  EXPECT_NE(error.find(word.string()), std::string::npos) << error;
  EXPECT_NE(error.find("line 2: 'x5' is not a number"), std::string::npos) << error;

  const auto nan = dir / "nan.txt";
  WriteText(nan, "1 2 3\n4 5 6\n7 nan 9\n");
  error = ErrorOf([&] { ReadHeightMap(nan, 3); });
  EXPECT_NE(error.find("line 3"), std::string::npos) << error;
  EXPECT_NE(error.find("not finite"), std::string::npos) << error;

  const auto small = dir / "small.txt";
  WriteText(small, Matrix(3, "0"));
  error = ErrorOf([&] { ReadHeightMap(small, 23); });
  EXPECT_NE(error.find("3 x 3, expected 23 x 23"), std::string::npos) << error;

  const auto empty = dir / "empty.txt";
  WriteText(empty, "\n# nothing\n");
  EXPECT_NE(ErrorOf([&] { ReadHeightMap(empty, 3); }).find("no numbers"), std::string::npos);

  error = ErrorOf([&] { ReadHeightMap(dir / "missing.txt", 3); });
  EXPECT_NE(error.find("missing.txt: file not found"), std::string::npos) << error;
}

TEST(OpticsOptions, DefaultDepthsAreLinspace) {
  const std::vector<double> depths = OpticsOptions().DepthsM();
  ASSERT_EQ(depths.size(), 27u);
  EXPECT_EQ(depths.front(), 0.5);
  EXPECT_EQ(depths.back(), 6.0);
  for (int i = 0; i < 27; ++i)
    EXPECT_NEAR(depths[i], 0.5 + i * 5.5 / 26, 1e-15);
}

TEST(OpticsOptions, DefocusPhase) {
  const OpticsOptions options;
  EXPECT_DOUBLE_EQ(options.ApertureRadiusM(), 0.05 / 34);
  EXPECT_EQ(options.DefocusPhaseRad(0.85), 0.0);
  // pi R^2 / 530 nm (1/0.5 - 1/0.85) = 10.557 rad; nearer than focus is positive.
  const double r = 0.05 / 34;
  EXPECT_NEAR(options.DefocusPhaseRad(0.5), M_PI * r * r / 530e-9 * (2.0 - 1 / 0.85), 1e-12);
  EXPECT_NEAR(options.DefocusPhaseRad(0.5), 10.557, 1e-3);
  EXPECT_LT(options.DefocusPhaseRad(6.0), 0.0);
}

TEST(OpticsOptions, JsonRoundTripAndUnknownKey) {
  OpticsOptions options;
  options.f_number = 8;
  options.depths_m = {1, 2, 3};
  const OpticsOptions back = OpticsOptions::FromJson(options.ToJson(), "test.json");
  EXPECT_EQ(back.ToJson(), options.ToJson());
  EXPECT_EQ(back.DepthsM(), (std::vector<double>{1, 2, 3}));

  const std::string error = ErrorOf([] {
    OpticsOptions::FromJson({{"focal_length_mm", 50}}, "cfg.json");
  });
  EXPECT_NE(error.find("cfg.json"), std::string::npos) << error;
  EXPECT_NE(error.find("unknown key 'focal_length_mm'"), std::string::npos) << error;
  EXPECT_NE(ErrorOf([] {
              OpticsOptions::FromJson({{"f_number", "x"}}, "cfg.json");
            }).find("wrong type"),
            std::string::npos);
}

TEST(OpticsOptions, CheckNamesTheField) {
  auto error_of = [](auto change) {
    OpticsOptions options;
    change(options);
    return ErrorOf([&] { options.Check(); });
  };
  EXPECT_EQ(error_of([](OpticsOptions&) {}), "");
  EXPECT_NE(error_of([](OpticsOptions& o) { o.depth_min_m = -1; }).find("depth_min_m"),
            std::string::npos);
  EXPECT_NE(error_of([](OpticsOptions& o) {
              o.depths_m = {1, std::nan("")};
            }).find("depths_m[1]"),
            std::string::npos);
  EXPECT_NE(error_of([](OpticsOptions& o) {
              o.depths_m = {2, 1};
            }).find("strictly increasing"),
            std::string::npos);
  EXPECT_NE(error_of([](OpticsOptions& o) { o.kernel_size = 22; }).find("kernel_size"),
            std::string::npos);
  EXPECT_NE(error_of([](OpticsOptions& o) { o.grid_sizes[2] = 21; }).find("grid_sizes[B]"),
            std::string::npos);
  EXPECT_NE(error_of([](OpticsOptions& o) { o.focus_distance_m = 0; }).find("focus_distance_m"),
            std::string::npos);
  EXPECT_NE(error_of([](OpticsOptions& o) { o.wavelengths_m[0] = -1; }).find("wavelengths_m[R]"),
            std::string::npos);
}

}  // namespace
}  // namespace codedvo::optics
