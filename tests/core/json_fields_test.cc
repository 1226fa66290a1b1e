#include "core/json_fields.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace codedvo
