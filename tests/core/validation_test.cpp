#include "stwp/core/validation.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <string>

namespace stwp {
namespace {

TEST(ValidationTest, FailWritesFieldValueAndBound) {
  std::string error;
  EXPECT_FALSE(Fail(&error, "A::x", 0.25, "> 1"));
  EXPECT_EQ(error, "A::x = 0.25. Violated constraint: > 1");
  EXPECT_FALSE(Fail(&error, "A::n", 3, ">= 4"));  // an int prints as an int
  EXPECT_EQ(error, "A::n = 3. Violated constraint: >= 4");
  EXPECT_FALSE(Fail(&error, "A::name", "qr", "known"));
  EXPECT_EQ(error, "A::name = qr. Violated constraint: known");
  EXPECT_FALSE(Fail(nullptr, "A::x", 1.0, "> 1"));  // no sink: still false
}

TEST(ValidationTest, PrefixedFailPrependsThePrefix) {
  std::string error;
  const PrefixedFail fail(&error, "B::");
  EXPECT_FALSE(fail("y", std::numeric_limits<double>::quiet_NaN(), "finite"));
  EXPECT_EQ(error, "B::y = nan. Violated constraint: finite");
}

TEST(ValidationTest, ChecksAcceptGoodValuesAndLeaveTheErrorAlone) {
  const double inf = std::numeric_limits<double>::infinity();
  std::string error = "untouched";
  EXPECT_TRUE(Positive(0.5, "C::p", &error));
  EXPECT_TRUE(NonNegative(0.0, "C::q", &error));
  EXPECT_TRUE(AtLeast(2, 2, "C::n", &error));
  EXPECT_EQ(error, "untouched");
  EXPECT_FALSE(Positive(0.0, "C::p", &error));
  EXPECT_EQ(error, "C::p = 0. Violated constraint: finite and > 0");
  EXPECT_FALSE(Positive(inf, "C::p", &error));
  EXPECT_FALSE(NonNegative(-1e-9, "C::q", &error));
  EXPECT_EQ(error, "C::q = -1e-09. Violated constraint: finite and >= 0");
  EXPECT_FALSE(AtLeast(1, 2, "C::n", &error));
  EXPECT_EQ(error, "C::n = 1. Violated constraint: >= 2");
  EXPECT_FALSE(IsPositive(std::numeric_limits<double>::quiet_NaN()));
  EXPECT_FALSE(IsNonNegative(-inf));
  EXPECT_TRUE(IsNonNegative(0.0));
}

struct ToyOptions {
  double x = 1.0;
  bool IsValid(std::string* error) const { return Positive(x, "ToyOptions::x", error); }
};

TEST(ValidationTest, ValidateOrThrowNamesFileFieldAndReason) {
  ToyOptions good;
  EXPECT_EQ(&ValidateOrThrow(good, "<options>", "ToyOptions"), &good);
  ToyOptions bad;
  bad.x = -2.0;
  try {
    ValidateOrThrow(bad, "<options>", "ToyOptions", "invalid");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "<options>");
    EXPECT_EQ(e.field(), "ToyOptions");
    EXPECT_EQ(e.value(), "invalid");
    EXPECT_NE(std::string(e.what()).find("ToyOptions::x = -2. Violated constraint: finite and > 0"),
              std::string::npos)
        << e.what();
  }
}

struct OuterOptions {
  ToyOptions toy;
  bool IsValid(std::string* error) const { return NestedValid(toy, "OuterOptions", "toy", error); }
};

struct RootOptions {
  OuterOptions outer;
  bool IsValid(std::string* error) const {
    return NestedValid(outer, "RootOptions", "outer", error);
  }
};

TEST(ValidationTest, NestedErrorsNameTheWholeFieldPathAndTheValue) {
  RootOptions root;
  std::string error;
  EXPECT_TRUE(root.IsValid(&error)) << error;
  root.outer.toy.x = -3.0;
  EXPECT_FALSE(root.IsValid(&error));
  EXPECT_EQ(error, "RootOptions.outer.toy.x = -3. Violated constraint: finite and > 0");
  EXPECT_FALSE(root.IsValid(nullptr));
  // A field written with a path of its own keeps it; a nested "Outer::Struct::field" loses
  // only the struct names; a message without " = " is prefixed.
  EXPECT_EQ(NestedFieldPath("A", "b", "S::c.d = 1. Violated constraint: > 2"),
            "A.b.c.d = 1. Violated constraint: > 2");
  EXPECT_EQ(NestedFieldPath("A", "b", "Outer::S::c = 1. Violated constraint: > 2"),
            "A.b.c = 1. Violated constraint: > 2");
  EXPECT_EQ(NestedFieldPath("A", "b", "no field here"), "A.b: no field here");
}

enum class Toy { kOne, kTwoWords, kMissing };
constexpr EnumName<Toy> kToyNames[] = {{Toy::kOne, "one"}, {Toy::kTwoWords, "two_words"}};

TEST(EnumNamesTest, ToStringAndFromNameReadOneTable) {
  EXPECT_STREQ(NameOf(kToyNames, Toy::kTwoWords), "two_words");
  EXPECT_STREQ(NameOf(kToyNames, Toy::kMissing), "unknown");
  Toy t = Toy::kMissing;
  EXPECT_TRUE(FromName("one", kToyNames, &t));
  EXPECT_EQ(t, Toy::kOne);
  EXPECT_FALSE(FromName("ONE", kToyNames, &t));  // one casing: lower snake_case
  EXPECT_EQ(t, Toy::kOne);                        // untouched on failure
}

}  // namespace
}  // namespace stwp
