#include "core/json_fields.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/atomic_file.h"
#include "tests/core/test_dir.h"
#include "tests/test_util.h"

namespace codedvo {
namespace {

TEST(JsonFields, ReadsKnownKeysAndKeepsDefaults) {
  const nlohmann::json object = {{"a", 2.5}, {"b", "x"}};
  JsonFields fields(object, "cfg.json");
  double a = 0, c = 7;
  std::string b;
  fields.Get("a", &a);
  fields.Get("b", &b);
  fields.Get("c", &c);
  EXPECT_NO_THROW(fields.Finish());
  EXPECT_EQ(a, 2.5);
  EXPECT_EQ(b, "x");
  EXPECT_EQ(c, 7);
}

TEST(JsonFields, UnknownKeyIsAnErrorNamingKeyAndFile) {
  const nlohmann::json object = {{"a", 1}, {"focal_lenght_m", 0.05}};
  JsonFields fields(object, "cfg.json");
  int a = 0;
  fields.Get("a", &a);
  try {
    fields.Finish();
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "cfg.json: unknown key 'focal_lenght_m'");
  }
}

// A key with a newline (found by fuzz_options_json) made a two-line message; control characters
// are escaped so that the error stays one line.
TEST(JsonFields, UnknownKeyWithControlCharactersStaysOneLine) {
  const nlohmann::json object = ParseJsonText("{\"a\\nb\\t\\u0001\": 1}", "cfg.json");
  JsonFields fields(object, "cfg.json");
  EXPECT_EQ(testing::ErrorOf([&] { fields.Finish(); }), "cfg.json: unknown key 'a\\nb\\t\\x01'");
}

TEST(JsonFields, WrongTypeNamesTheKey) {
  const nlohmann::json object = {{"a", "not a number"}};
  JsonFields fields(object, "cfg.json");
  double a = 0;
  try {
    fields.Get("a", &a);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'a'"), std::string::npos);
  }
}

// depth brackets of open, then depth of close (no values inside).
std::string Nested(int depth, char open, char close) {
  return std::string(depth, open) + std::string(depth, close);
}

// A 100,000-deep object or array used to overflow the stack (recursive copy in nlohmann); every
// JSON reader now stops at kMaxJsonDepth with one line naming the source.
TEST(JsonFields, IntegersMustBeWholeAndInRange) {
  EXPECT_EQ(JsonAs<int>(nlohmann::json(3.0)), 3);
  EXPECT_EQ(JsonAs<int64_t>(nlohmann::json(-9007199254740992.0)), -9007199254740992);
  EXPECT_EQ(JsonAs<uint8_t>(nlohmann::json(255)), 255);
  EXPECT_THROW(JsonAs<uint8_t>(nlohmann::json(256)), Error);
  EXPECT_THROW(JsonAs<int>(nlohmann::json(1e30)), Error);
  EXPECT_THROW(JsonAs<int64_t>(nlohmann::json(9.3e18)), Error);
  EXPECT_THROW(JsonAs<uint64_t>(nlohmann::json(1.8446744073709552e19)), Error);  // 2^64
  EXPECT_THROW(JsonAs<int>(nlohmann::json(std::nan(""))), Error);
  EXPECT_THROW((JsonAs<std::array<int, 2>>(nlohmann::json::array({1, -1e12}))), Error);
  EXPECT_EQ(JsonAs<double>(nlohmann::json(1e300)), 1e300);  // Only integers are range-checked.
  EXPECT_THROW(JsonAs<int>(nlohmann::json("3")), nlohmann::json::exception);
  testing::TempDir dir;
  nlohmann::json config = {{"frames", 1e10}};
  JsonFields fields(config, "c.json");
  int frames = 0;
  EXPECT_EQ(testing::ErrorOf([&] { fields.Get("frames", &frames); }),
            "c.json: key 'frames': 10000000000.0 is not an integer in [-2147483648, 2147483647]");
}

TEST(JsonDepth, DeepObjectAndArrayAreOneLineErrors) {
  std::string object;
  for (int i = 0; i < 100000; ++i)
    object += "{\"a\":";
  object += "1" + std::string(100000, '}');
  const std::string expected = "deep.json: JSON nested deeper than 64 levels";
  EXPECT_EQ(testing::ErrorOf([&] { ParseJsonText(object, "deep.json"); }), expected);
  EXPECT_EQ(testing::ErrorOf([&] { ParseJsonText(Nested(100000, '[', ']'), "deep.json"); }),
            expected);
  testing::TempDir dir;
  WriteTextFileAtomically(dir / "deep.json", Nested(100000, '[', ']'));
  EXPECT_EQ(testing::ErrorOf([&] { ReadJsonFile((dir / "deep.json").string()); }),
            (dir / "deep.json").string() + ": JSON nested deeper than 64 levels");
}

TEST(JsonDepth, SixtyFourLevelsAreAcceptedAndBracketsInStringsDoNotCount) {
  const nlohmann::json at_limit = ParseJsonText(Nested(kMaxJsonDepth, '[', ']'), "ok.json");
  const nlohmann::json* inner = &at_limit;
  int depth = 1;
  for (; !inner->empty(); ++depth)
    inner = &(*inner)[0];
  EXPECT_EQ(depth, 64);
  EXPECT_EQ(testing::ErrorOf([] { ParseJsonText(Nested(65, '[', ']'), "x.json"); }),
            "x.json: JSON nested deeper than 64 levels");
  const std::string text = "{\"s\": \"" + std::string(100, '[') + "\\\"{\"}";
  EXPECT_EQ(ParseJsonText(text, "s.json")["s"], std::string(100, '[') + "\"{");
  EXPECT_EQ(testing::ErrorOf([] {
              ParseJsonText("{\"a\": }", "bad.json");
            }).rfind("bad.json: invalid JSON: ", 0),
            0u);
}

}  // namespace
}  // namespace codedvo
