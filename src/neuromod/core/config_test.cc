#include "neuromod/core/config.h"

#include <gtest/gtest.h>

#include "neuromod/core/config_io.h"

namespace neuromod {
namespace {

struct Inner {
  double rate = 0.5;
  std::string mode = "fast";
};
struct Outer {
  int depth = 3;
  bool flag = false;
  std::vector<int> range = {2, 2};
  Inner inner;
};

const Schema<Inner>& InnerSchema() {
  static const auto* s = &(new Schema<Inner>)
                              ->Add("rate", &Inner::rate, "a rate", InRange(0.0, 1.0))
                              .Add("mode", &Inner::mode, "a mode", OneOf({"fast", "slow"}));
  return *s;
}
const Schema<Outer>& OuterSchema() {
  static const auto* s = &(new Schema<Outer>)
                              ->Add("shape.depth", &Outer::depth, "depth", AtLeast(1))
                              .Add("flag", &Outer::flag, "a flag")
                              .Add("range", &Outer::range, "a range")
                              .AddSection("inner", &Outer::inner, InnerSchema(), "inner");
  return *s;
}

std::string ErrorOf(const Json& tree) {
  try {
    OuterSchema().Parse(tree);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, DefaultsWhenKeysAreAbsent) {
  const Outer o = OuterSchema().Parse(Json::object());
  EXPECT_EQ(o.depth, 3);
  EXPECT_EQ(o.inner.mode, "fast");
}

TEST(Config, ReadsNestedKeysAndSections) {
  const Outer o =
      OuterSchema().Parse(ParseYaml("shape: {depth: 5}\nflag: true\nrange: [3, 9]\n"
                                    "inner: {rate: 0.25, mode: slow}\n"));
  EXPECT_EQ(o.depth, 5);
  EXPECT_TRUE(o.flag);
  EXPECT_EQ(o.range, (std::vector<int>{3, 9}));
  EXPECT_DOUBLE_EQ(o.inner.rate, 0.25);
  EXPECT_EQ(o.inner.mode, "slow");
}

TEST(Config, UnknownKeyNamesTheKeyAndListsValidOnes) {
  const std::string e = ErrorOf(ParseYaml("shape: {dpth: 2}"));
  EXPECT_NE(e.find("'shape.dpth'"), std::string::npos) << e;
  EXPECT_NE(e.find("depth"), std::string::npos) << e;
  const std::string top = ErrorOf(ParseYaml("bogus: 1"));
  EXPECT_NE(top.find("'bogus'"), std::string::npos) << top;
  EXPECT_NE(top.find("flag, inner, range, shape"), std::string::npos) << top;
  const std::string nested = ErrorOf(ParseYaml("inner: {rte: 1}"));
  EXPECT_NE(nested.find("'inner.rte'"), std::string::npos) << nested;
  EXPECT_NE(nested.find("mode, rate"), std::string::npos) << nested;
}

TEST(Config, BadValuesNameKeyValueAndAllowedRange) {
  const std::string e = ErrorOf(ParseYaml("shape: {depth: 0}"));
  EXPECT_NE(e.find("'shape.depth'"), std::string::npos) << e;
  EXPECT_NE(e.find("0"), std::string::npos) << e;
  EXPECT_NE(e.find(">= 1"), std::string::npos) << e;
  const std::string type = ErrorOf(ParseYaml("flag: 3"));
  EXPECT_NE(type.find("expected a boolean"), std::string::npos) << type;
  const std::string one_of = ErrorOf(ParseYaml("inner: {mode: medium}"));
  EXPECT_NE(one_of.find("one of: fast, slow"), std::string::npos) << one_of;
  EXPECT_NE(ErrorOf(ParseYaml("shape: {depth: 2.5}")).find("expected an integer"),
            std::string::npos);
}

TEST(Config, OverridesParseYamlScalars) {
  Json tree = Json::object();
  ApplyOverrides(tree, {"shape.depth=4", "inner.rate=0.125", "range=[1,2]", "inner.mode=slow"});
  const Outer o = OuterSchema().Parse(tree);
  EXPECT_EQ(o.depth, 4);
  EXPECT_DOUBLE_EQ(o.inner.rate, 0.125);
  EXPECT_EQ(o.range, (std::vector<int>{1, 2}));
  EXPECT_EQ(o.inner.mode, "slow");
  EXPECT_THROW(ApplyOverride(tree, "no-equals-sign"), ConfigError);
}

TEST(Config, ResolvedConfigRoundTripsThroughYaml) {
  Outer o;
  o.depth = 7;
  o.inner.rate = 0.1;
  const Json written = OuterSchema().ToJson(o);
  const Outer back = OuterSchema().Parse(ParseYaml(ToYaml(written)));
  EXPECT_EQ(back.depth, 7);
  EXPECT_DOUBLE_EQ(back.inner.rate, 0.1);
  EXPECT_EQ(OuterSchema().ToJson(back), written);
  EXPECT_EQ(written["shape"]["depth"], 7);
}

TEST(Config, KeysListsEveryLeaf) {
  const auto keys = OuterSchema().Keys();
  EXPECT_EQ(keys,
            (std::vector<std::string>{"shape.depth", "flag", "range", "inner.rate", "inner.mode"}));
}

}  // namespace
}  // namespace neuromod
