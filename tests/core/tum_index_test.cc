// TUM index files: both association orders, comments, and file:line errors.
#include "core/tum_index.h"

#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "core/error.h"
#include "tests/core/test_dir.h"
#include "tests/test_util.h"

namespace codedvo {
namespace {

using testing::ErrorOf;
using testing::TempDir;

TEST(TumIndex, ReadsBothAssociationOrdersWithComments) {
  TempDir dir;
  WriteTextFileAtomically(dir / "tum.txt",
                          "# TUM order\n1.5 rgb/a.png 1.52 depth/a.png\n\n"
                          "2.5 rgb/b.png 2.49 depth/b.png # trailing comment\n");
  WriteTextFileAtomically(dir / "icl.txt",
                          "0 depth/0.png 0 rgb/0.png\n1 depth/1.png 1 rgb/1.png\n");
  const auto tum = ReadTumAssociations(dir / "tum.txt");
  ASSERT_EQ(tum.size(), 2u);
  EXPECT_EQ(tum[1].rgb, "rgb/b.png");
  EXPECT_EQ(tum[1].depth, "depth/b.png");
  EXPECT_DOUBLE_EQ(tum[1].rgb_timestamp_s, 2.5);
  EXPECT_DOUBLE_EQ(tum[1].depth_timestamp_s, 2.49);
  EXPECT_EQ(tum[1].line, 4);
  EXPECT_FALSE(tum[0].depth_first);
  const auto icl = ReadTumAssociations(dir / "icl.txt");
  ASSERT_EQ(icl.size(), 2u);
  EXPECT_TRUE(icl[0].depth_first);
  EXPECT_EQ(icl[1].rgb, "rgb/1.png");
  EXPECT_EQ(icl[1].depth, "depth/1.png");
  EXPECT_DOUBLE_EQ(icl[1].rgb_timestamp_s, 1.0);
}

TEST(TumIndex, DepthPathsAreRecognisedByFolder) {
  EXPECT_TRUE(IsTumDepthPath("depth/0001.png"));
  EXPECT_TRUE(IsTumDepthPath("seq/depth/0001.png"));
  EXPECT_FALSE(IsTumDepthPath("rgb/0001.png"));
  EXPECT_FALSE(IsTumDepthPath("rgb/0001_depthless.png"));
}

TEST(TumIndex, MalformedFilesNameFileAndLine) {
  TempDir dir;
  const auto path = (dir / "a.txt").string();
  WriteTextFileAtomically(dir / "a.txt", "1 rgb/a.png 1 depth/a.png\n2 rgb/b.png 2\n");
  EXPECT_NE(ErrorOf([&] { ReadTumAssociations(path); }).find(path + ":2: expected 4 fields"),
            std::string::npos);
  WriteTextFileAtomically(dir / "a.txt", "x rgb/a.png 1 depth/a.png\n");
  EXPECT_NE(ErrorOf([&] { ReadTumAssociations(path); }).find(":1: timestamp 'x' is not a number"),
            std::string::npos);
  WriteTextFileAtomically(dir / "a.txt", "1 rgb/a.png 1 rgb/b.png\n");
  EXPECT_NE(ErrorOf([&] { ReadTumAssociations(path); }).find("cannot tell the depth column"),
            std::string::npos);
  WriteTextFileAtomically(dir / "a.txt", "# nothing\n");
  EXPECT_NE(ErrorOf([&] { ReadTumAssociations(path); }).find("lists no frames"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { ReadTumIndex(dir / "missing.txt"); }).find("index file not found"),
            std::string::npos);
  WriteTextFileAtomically(dir / "a.txt", "1 rgb/a.png extra\n");
  EXPECT_NE(ErrorOf([&] { ReadTumIndex(path); }).find(":1: expected 2 fields"), std::string::npos);
}

TEST(TumIndex, ReadsAnIndexFile) {
  TempDir dir;
  WriteTextFileAtomically(dir / "rgb.txt", "# timestamp filename\n0.25 rgb/0.png\n0.5 rgb/1.png\n");
  const auto index = ReadTumIndex(dir / "rgb.txt");
  ASSERT_EQ(index.size(), 2u);
  EXPECT_DOUBLE_EQ(index[1].first, 0.5);
  EXPECT_EQ(index[1].second, "rgb/1.png");
}

}  // namespace
}  // namespace codedvo
