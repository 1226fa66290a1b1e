// core/enum_names.h: one {value, name} table per enum gives parsing, naming and the list of
// allowed names; core/error.h's NumberText gives the "got <value>" text of messages.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/enum_names.h"
#include "core/error.h"
#include "tests/test_util.h"

namespace codedvo {
namespace {

using testing::ErrorOf;

enum class Fruit { kApple, kBloodOrange, kCherry, kUnnamed };

constexpr EnumEntry<Fruit> kFruitNames[] = {
    {Fruit::kApple, "apple"}, {Fruit::kBloodOrange, "blood-orange"}, {Fruit::kCherry, "cherry"}};

TEST(EnumNames, RoundTripEveryEntry) {
  for (const auto& [value, name] : kFruitNames) {
    EXPECT_EQ(ParseEnum(kFruitNames, name, "fruit"), value);
    EXPECT_EQ(EnumName(kFruitNames, value), name);
  }
  EXPECT_EQ(ParseEnum(kFruitNames, "blood-orange", "fruit"), Fruit::kBloodOrange);
  EXPECT_EQ(EnumName(kFruitNames, Fruit::kCherry), "cherry");
}

TEST(EnumNames, NamesInTableOrder) {
  EXPECT_EQ(EnumNames(kFruitNames), (std::vector<std::string>{"apple", "blood-orange", "cherry"}));
}

TEST(EnumNames, UnknownNameListsTheNames) {
  EXPECT_EQ(ErrorOf([] { ParseEnum(kFruitNames, "pear", "fruit"); }),
            "fruit 'pear' is not one of apple, blood-orange, cherry");
  // Exact match only: no case folding, no prefixes, no empty name.
  EXPECT_EQ(ErrorOf([] { ParseEnum(kFruitNames, "Apple", "fruit"); }),
            "fruit 'Apple' is not one of apple, blood-orange, cherry");
  EXPECT_NE(ErrorOf([] { ParseEnum(kFruitNames, "app", "fruit"); }), "");
  EXPECT_NE(ErrorOf([] { ParseEnum(kFruitNames, "", "fruit"); }), "");
}

TEST(EnumNames, ValueMissingFromTheTableThrows) {
  EXPECT_EQ(ErrorOf([] { EnumName(kFruitNames, Fruit::kUnnamed); }),
            "enum value '3' is not one of apple, blood-orange, cherry");
}

TEST(NumberText, ShortestRoundTrip) {
  EXPECT_EQ(NumberText(-1), "-1");
  EXPECT_EQ(NumberText(0.02), "0.02");
  EXPECT_EQ(NumberText(1e-7), "1e-07");
  EXPECT_EQ(NumberText(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(NumberText(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(NumberText(std::nan("")), "nan");
}

}  // namespace
}  // namespace codedvo
