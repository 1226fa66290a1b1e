// `codedvo psf` end to end: outputs and run record, --help, flag/config precedence, converting
// the published bank, and bad input (error names the file, non-zero exit, no output written).
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "core/json_fields.h"
#include "optics/optics_options.h"
#include "optics/psf_bank_io.h"
#include "tests/core/test_dir.h"
#include "tests/optics/optics_test_util.h"
#include "tests/test_util.h"

namespace codedvo {
namespace {

using testing::CliResult;
using testing::RunCli;

namespace fs = std::filesystem;
using testing::ReferencePath;

const std::string kFisher = ReferencePath("phasecam3d/FisherMask_HeightMap.txt");

TEST(PsfCli, WritesBankNpySheetAndRecord) {
  testing::TempDir dir;
  const CliResult run =
      RunCli("psf --height-map " + kFisher + " --out " + (dir / "b.exr").string() + " --npy " +
             (dir / "b.npy").string() + " --sheet " + (dir / "s.png").string());
  ASSERT_EQ(run.status, 0) << run.output;
  for (const char* name : {"b.exr", "b.npy", "s.png", "b.json"}) {
    EXPECT_TRUE(fs::exists(dir / name)) << name;
    EXPECT_NE(run.output.find("wrote " + (dir / name).string()), std::string::npos) << run.output;
  }
  EXPECT_EQ(testing::CountEntries(dir.path()), 4);
  const optics::PsfBank exr = optics::ReadPsfBank(dir / "b.exr", {});
  const optics::PsfBank npy = optics::ReadPsfBank(dir / "b.npy", exr.depths_m);
  EXPECT_EQ(exr.DepthCount(), 27);
  EXPECT_EQ(exr.values, npy.values);
  const nlohmann::json record = ReadJsonFile((dir / "b.json").string());
  EXPECT_EQ(record["info"]["inputs"]["height_map"], kFisher);
  EXPECT_EQ(record["info"]["options"]["optics"]["f_number"], 17.0);
  EXPECT_EQ(record["stats"]["layers"].size(), 27u);
  EXPECT_NEAR(record["stats"]["layers"][0]["sum_rgb"][2].get<double>(), exr.Sum(0, 2), 1e-9);
  EXPECT_GT(record["stats"]["peak"].get<double>(), 0.01);
}

TEST(PsfCli, HelpListsEveryOptionWithUnitAndDefault) {
  const CliResult run = RunCli("psf --help");
  ASSERT_EQ(run.status, 0);
  for (const char* text : {"--height-map",
                           "--zernike ",
                           "--zernike-basis",
                           "--zernike-basis-file",
                           "--aperture",
                           "--pixel-pitch-ratio FLOAT=1",
                           "--config",
                           "--bank",
                           "--out",
                           "--npy",
                           "--sheet",
                           "metres",
                           "--wavelengths-nm",
                           "[default: 610 530 470]",
                           "--reference-wavelength-nm",
                           "--refractive-index",
                           "[default: 1.5]",
                           "--focal-length-mm",
                           "[default: 50]",
                           "--f-number",
                           "[default: 17]",
                           "--focus-distance-m",
                           "[default: 0.85]",
                           "--depth-min-m",
                           "[default: 0.5]",
                           "--depth-max-m",
                           "[default: 6]",
                           "--depth-count",
                           "[default: 27]",
                           "--depths-m",
                           "--grid-sizes",
                           "[default: 31 27 23]",
                           "--pupil-samples",
                           "[default: 23]",
                           "--pupil-extent",
                           "[default: 1.1]",
                           "--kernel-size"}) {
    EXPECT_NE(run.output.find(text), std::string::npos) << text;
  }
  // The flags come from the options' one table: every field has its flag.
  const auto table = optics::OpticsOptions::Table();
  for (const auto& field : table.fields())
    EXPECT_NE(run.output.find("--" + field.FlagName() + " "), std::string::npos) << field.key;
}

TEST(PsfCli, FlagsOverrideConfigOverrideDefaults) {
  testing::TempDir dir;
  std::ofstream(dir / "optics.json") << R"({"f_number": 8, "depths_m": [0.7, 1.5, 3.0]})";
  const std::string base = "psf --height-map " + kFisher + " --config " +
                           (dir / "optics.json").string() + " --kernel-size 11 --out ";
  ASSERT_EQ(RunCli(base + (dir / "a.exr").string()).status, 0);
  const optics::PsfBank a = optics::ReadPsfBank(dir / "a.exr", {});
  EXPECT_EQ(a.depths_m, (std::vector<double>{0.7, 1.5, 3.0}));
  EXPECT_EQ(a.kernel_size, 11);
  EXPECT_EQ(a.parameters["optics"]["f_number"], 8.0);
  ASSERT_EQ(RunCli(base + (dir / "b.exr").string() + " --f-number 12 --depth-count 2").status, 0);
  const optics::PsfBank b = optics::ReadPsfBank(dir / "b.exr", {});
  EXPECT_EQ(b.parameters["optics"]["f_number"], 12.0);
  EXPECT_EQ(b.depths_m, (std::vector<double>{0.5, 6.0}));  // Range flags replace depths_m.
  EXPECT_NE(a.values, std::vector<float>(a.values.size(), 0.0f));
}

TEST(PsfCli, ConvertsThePublishedBank) {
  testing::TempDir dir;
  const std::string published = ReferencePath("codedvo/phasecam-psfs-27.npy");
  const CliResult run = RunCli("psf --bank " + published + " --out " + (dir / "p.exr").string());
  ASSERT_EQ(run.status, 0) << run.output;
  const optics::PsfBank exr = optics::ReadPsfBank(dir / "p.exr", {});
  const optics::PsfBank npy = optics::ReadPsfBank(published, exr.depths_m);
  EXPECT_EQ(exr.values, npy.values);
  EXPECT_EQ(exr.depths_m.back(), 6.0);
  // The published bank has 27 layers: other depth counts are refused.
  const CliResult mismatch =
      RunCli("psf --bank " + published + " --depth-count 5 --out " + (dir / "q.exr").string());
  EXPECT_NE(mismatch.status, 0);
  EXPECT_NE(mismatch.output.find("27 depth layers but the optics options give 5"),
            std::string::npos)
      << mismatch.output;
  EXPECT_FALSE(fs::exists(dir / "q.exr"));
  // On pixels twice the bank's (optics/psf_resample.h): 13 x 13 kernels, each sum kept, and the
  // ratio in the bank's parameters and the run record's inputs.
  const CliResult coarse = RunCli("psf --bank " + published + " --pixel-pitch-ratio 2 --out " +
                                  (dir / "c.exr").string());
  ASSERT_EQ(coarse.status, 0) << coarse.output;
  const optics::PsfBank c = optics::ReadPsfBank(dir / "c.exr", {});
  EXPECT_EQ(c.kernel_size, 13);
  EXPECT_NEAR(c.Sum(26, 0), npy.Sum(26, 0), 1e-5);
  EXPECT_EQ(c.parameters["pixel_pitch_ratio"], 2.0);
  EXPECT_EQ(ReadJsonFile((dir / "c.json").string())["info"]["inputs"]["pixel_pitch_ratio"], 2.0);
}

// Runs args, expects failure with an error line containing each of texts, and no output file.
void ExpectFailure(const testing::TempDir& dir, const std::string& args,
                   const std::vector<std::string>& texts) {
  const int before = testing::CountEntries(dir.path());
  const CliResult run = RunCli(args);
  EXPECT_NE(run.status, 0) << args;
  EXPECT_NE(run.output.find("error"), std::string::npos) << run.output;
  for (const std::string& text : texts)
    EXPECT_NE(run.output.find(text), std::string::npos) << run.output << " lacks " << text;
  EXPECT_EQ(testing::CountEntries(dir.path()), before) << "output written by: " << args;
}

TEST(PsfCli, BadInputNamesTheFileAndWritesNothing) {
  testing::TempDir dir;
  const std::string out = " --out " + (dir / "o.exr").string() + " --npy " +
                          (dir / "o.npy").string() + " --sheet " + (dir / "o.png").string();
  ExpectFailure(dir, "psf --height-map " + (dir / "absent.txt").string() + out,
                {(dir / "absent.txt").string(), "file not found"});

  std::ofstream(dir / "bad.json") << R"({"f_number": 17, "focal_length_mm": 50})";
  ExpectFailure(dir,
                "psf --height-map " + kFisher + " --config " + (dir / "bad.json").string() + out,
                {(dir / "bad.json").string(), "unknown key 'focal_length_mm'"});

  std::ofstream(dir / "corrupt.txt") << "0 0 0\n0 oops 0\n0 0 0\n";
  ExpectFailure(dir, "psf --height-map " + (dir / "corrupt.txt").string() + out,
                {(dir / "corrupt.txt").string(), "line 2", "'oops' is not a number"});

  std::ofstream(dir / "small.txt") << "0 0 0\n0 0 0\n0 0 0\n";
  ExpectFailure(dir, "psf --height-map " + (dir / "small.txt").string() + out,
                {(dir / "small.txt").string(), "expected 23 x 23"});

  ExpectFailure(dir, "psf --height-map " + kFisher + " --out " + (dir / "o.png").string(),
                {"--out must end in .exr"});
  ExpectFailure(dir, "psf" + out, {"no PSF bank"});
  ExpectFailure(dir,
                "psf --height-map " + kFisher + " --bank " +
                    ReferencePath("codedvo/phasecam-psfs-27.npy") + out,
                {"not both"});
  ExpectFailure(dir, "psf --height-map " + kFisher + " --pixel-pitch-ratio 0.5" + out,
                {"pixel_pitch_ratio must be a number >= 1", "--pixel-pitch-ratio"});
  ExpectFailure(dir, "psf --height-map " + kFisher + " --pixel-pitch-ratio 40" + out,
                {"pixel pitch ratio", "must be in [1, 23]"});
  std::ofstream(dir / "z.txt") << "0\n0\n1e-7\n";
  ExpectFailure(dir,
                "psf --zernike " + (dir / "z.txt").string() + " --zernike-basis phasecam3d" + out,
                {"--zernike-basis-file"});
  // An output that cannot be written (its folder is a file) writes none of them: no bank
  // without its record. The error names the output, not a temporary.
  std::ofstream(dir / "afile") << "x";
  ExpectFailure(dir,
                "psf --height-map " + kFisher + " --out " + (dir / "o.exr").string() + " --npy " +
                    (dir / "afile" / "o.npy").string(),
                {(dir / "afile").string(), "cannot create folder"});
  EXPECT_FALSE(fs::exists(dir / "o.json"));  // ExpectFailure checked that nothing appeared.
}

TEST(PsfCli, ZernikeInputs) {
  testing::TempDir dir;
  std::ofstream(dir / "z.txt") << "# Noll: piston, tip, tilt, defocus\n0\n0\n0\n2e-7\n";
  ASSERT_EQ(
      RunCli("psf --zernike " + (dir / "z.txt").string() + " --out " + (dir / "noll.exr").string())
          .status,
      0);
  EXPECT_EQ(optics::ReadPsfBank(dir / "noll.exr", {}).parameters["mask"]["source"], "zernike_noll");
  const CliResult run = RunCli("psf --zernike " + (dir / "z.txt").string() +
                               " --zernike-basis phasecam3d --zernike-basis-file " +
                               ReferencePath("phasecam3d/zernike_basis_u2.txt") + " --out " +
                               (dir / "pc.exr").string());
  ASSERT_EQ(run.status, 0) << run.output;
  EXPECT_EQ(optics::ReadPsfBank(dir / "pc.exr", {}).parameters["mask"]["source"],
            "zernike_phasecam3d");
}

}  // namespace
}  // namespace codedvo
