#include "core/option_table.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/test_util.h"

namespace codedvo {
namespace {

enum class Mode { kFast, kExact };

struct Inner {
  double sigma = 0.5;
  uint64_t seed = 7;
};

struct Toy {
  double length_m = 0.05;
  int count = 3;
  std::array<double, 2> pair_m = {1e-9, 2e-9};
  std::vector<int> sizes;
  Mode mode = Mode::kFast;
  Inner inner;
};

Mode ParseMode(const std::string& name) {
  if (name == "fast") return Mode::kFast;
  if (name == "exact") return Mode::kExact;
  throw Error("mode '" + name + "' is not one of fast, exact");
}

std::string ModeName(Mode mode) {
  return mode == Mode::kExact ? "exact" : "fast";
}

OptionTable<Toy> Table() {
  OptionTable<Toy> t;
  t.Add("length_m", &Toy::length_m, "a length, millimetres", {"length-mm", 1e-3});
  t.Add("count", &Toy::count, "a count");
  t.Add("pair_m", &Toy::pair_m, "two lengths");
  t.Add("sizes", &Toy::sizes, "sizes");
  t.AddChoice<Mode>(
      "mode", [](Toy& o) -> Mode& { return o.mode; }, ParseMode, ModeName, {"fast", "exact"},
      "mode");
  t.AddAt<double>(
      "inner.sigma", [](Toy& o) -> double& { return o.inner.sigma; }, "sigma");
  t.AddAt<uint64_t>("inner.seed", [](Toy& o) -> uint64_t& { return o.inner.seed; }, "seed",
                    {"seed"});
  return t;
}

TEST(OptionTable, WritesAndReadsEveryFieldNested) {
  Toy toy;
  toy.count = 9;
  toy.sizes = {4, 5};
  toy.mode = Mode::kExact;
  toy.inner.seed = 42;
  const nlohmann::json json = Table().ToJson(toy);
  EXPECT_EQ(json["count"], 9);
  EXPECT_EQ(json["mode"], "exact");
  EXPECT_EQ(json["inner"]["seed"], 42);
  EXPECT_EQ(json["pair_m"].size(), 2u);
  Toy back;
  Table().ReadJson(json, "toy.json", &back);
  EXPECT_EQ(Table().ToJson(back), json);
  // Missing keys keep their values.
  Toy partial;
  Table().ReadJson({{"inner", {{"sigma", 2.0}}}}, "toy.json", &partial);
  EXPECT_EQ(partial.inner.sigma, 2.0);
  EXPECT_EQ(partial.inner.seed, 7u);
  EXPECT_EQ(partial.count, 3);
}

TEST(OptionTable, BadKeysAndValuesNameTheKey) {
  Toy toy;
  const auto read = [&](const nlohmann::json& json) {
    return testing::ErrorOf([&] { Table().ReadJson(json, "toy.json", &toy); });
  };
  EXPECT_EQ(read({{"cuont", 1}}), "toy.json: unknown key 'cuont'");
  EXPECT_EQ(read({{"inner", {{"sigam", 1}}}}), "toy.json: unknown key 'inner.sigam'");
  EXPECT_EQ(read({{"inner", 3}}), "toy.json: key 'inner' must be an object");
  EXPECT_NE(read({{"count", "many"}}).find("toy.json: key 'count' has the wrong type"),
            std::string::npos);
  EXPECT_EQ(read({{"mode", "slow"}}),
            "toy.json: key 'mode': mode 'slow' is not one of fast, exact");
  // make fuzz found this: nlohmann converts an out-of-range number to an integer with undefined
  // behaviour, and a negative one to uint64_t by wrapping.
  EXPECT_EQ(read({{"inner", {{"seed", 6.6e25}}}}),
            "toy.json: key 'inner.seed': 6.6e+25 is not an integer in [0, 18446744073709551615]");
  EXPECT_EQ(read({{"inner", {{"seed", -1}}}}),
            "toy.json: key 'inner.seed': -1 is not an integer in [0, 18446744073709551615]");
  EXPECT_EQ(read({{"count", 2.5}}),
            "toy.json: key 'count': 2.5 is not an integer in [-2147483648, 2147483647]");
  EXPECT_EQ(read({{"sizes", {1, 3e9}}}),
            "toy.json: key 'sizes': 3000000000.0 is not an integer in [-2147483648, 2147483647]");
  EXPECT_EQ(read({{"count", 4.0}, {"inner", {{"seed", 18446744073709551615ull}}}}), "");
  EXPECT_EQ(toy.count, 4);
  EXPECT_EQ(toy.inner.seed, 18446744073709551615ull);
}

TEST(OptionTable, FieldsCarryTheirFlagAndKind) {
  const OptionTable<Toy> t = Table();
  ASSERT_EQ(t.fields().size(), 7u);
  EXPECT_EQ(t.fields()[0].FlagName(), "length-mm");
  EXPECT_EQ(t.fields()[0].flag.scale, 1e-3);
  EXPECT_EQ(t.fields()[1].FlagName(), "count");
  EXPECT_EQ(t.fields()[1].kind, OptionKind::kInteger);
  EXPECT_EQ(t.fields()[2].kind, OptionKind::kNumberList);
  EXPECT_EQ(t.fields()[2].list_size, 2u);
  EXPECT_EQ(t.fields()[3].kind, OptionKind::kIntegerList);
  EXPECT_EQ(t.fields()[3].list_size, 0u);
  EXPECT_EQ(t.fields()[4].choices, (std::vector<std::string>{"fast", "exact"}));
  EXPECT_EQ(t.fields()[5].FlagName(), "sigma");
  EXPECT_EQ(t.fields()[6].FlagName(), "seed");
}

struct Outer {
  Toy toy;
  std::vector<std::string> names = {"a", "b"};
};

// Include binds a nested struct's table once for every struct that holds it; string lists are
// fields too.
TEST(OptionTable, IncludesANestedTableAndStringLists) {
  OptionTable<Outer> t;
  t.Include(
      Table(), [](Outer& o) -> Toy& { return o.toy; }, "toy.");
  t.Add("names", &Outer::names, "names");
  ASSERT_EQ(t.fields().size(), 8u);
  EXPECT_EQ(t.fields()[0].key, "toy.length_m");
  EXPECT_EQ(t.fields()[0].FlagName(), "length-mm");
  EXPECT_EQ(t.fields()[6].FlagName(), "seed");
  EXPECT_EQ(t.fields()[7].kind, OptionKind::kStringList);
  Outer outer;
  outer.toy.inner.seed = 5;
  outer.names = {"c"};
  const nlohmann::json json = t.ToJson(outer);
  EXPECT_EQ(json["toy"]["inner"]["seed"], 5);
  EXPECT_EQ(json["names"], nlohmann::json({"c"}));
  Outer back;
  t.ReadJson(json, "outer.json", &back);
  EXPECT_EQ(back.toy.inner.seed, 5u);
  EXPECT_EQ(back.names, (std::vector<std::string>{"c"}));
  EXPECT_EQ(testing::ErrorOf([&] {
              t.ReadJson({{"toy", {{"cuont", 1}}}}, "outer.json", &back);
            }),
            "outer.json: unknown key 'toy.cuont'");
}

// Flags document defaults in their unit: scaled numbers, lists space-separated, "none" if empty.
TEST(OptionTable, FlagDefaultsAreInTheFlagsUnit) {
  const OptionTable<Toy> t = Table();
  const Toy toy;
  EXPECT_EQ(t.fields()[0].FlagDefault(toy), "50");
  EXPECT_EQ(t.fields()[1].FlagDefault(toy), "3");
  EXPECT_EQ(t.fields()[2].FlagDefault(toy), "1e-09 2e-09");
  EXPECT_EQ(t.fields()[3].FlagDefault(toy), "none");
  EXPECT_EQ(t.fields()[4].FlagDefault(toy), "fast");
}

}  // namespace
}  // namespace codedvo
