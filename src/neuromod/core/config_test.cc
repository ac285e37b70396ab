#include "neuromod/core/config.h"

#include <gtest/gtest.h>

#include "neuromod/core/config_io.h"

namespace neuromod {
namespace {
namespace config_test {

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

std::string ParseError(const Json& tree) {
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
  const std::string e = ParseError(ParseYaml("shape: {dpth: 2}"));
  EXPECT_NE(e.find("'shape.dpth'"), std::string::npos) << e;
  EXPECT_NE(e.find("depth"), std::string::npos) << e;
  const std::string top = ParseError(ParseYaml("bogus: 1"));
  EXPECT_NE(top.find("'bogus'"), std::string::npos) << top;
  EXPECT_NE(top.find("flag, inner, range, shape"), std::string::npos) << top;
  const std::string nested = ParseError(ParseYaml("inner: {rte: 1}"));
  EXPECT_NE(nested.find("'inner.rte'"), std::string::npos) << nested;
  EXPECT_NE(nested.find("mode, rate"), std::string::npos) << nested;
}

TEST(Config, AScalarForASectionIsAnErrorNotIgnored) {
  // `shape` only has sub-keys (shape.depth): a value given for it would be read by nothing.
  const std::string e = ParseError(ParseYaml("shape: 5\n"));
  EXPECT_NE(e.find("config key 'shape'"), std::string::npos) << e;
  EXPECT_NE(e.find("expected a mapping with keys: depth"), std::string::npos) << e;
  EXPECT_NE(ParseError(ParseYaml("inner: [1]\n")).find("'inner'"), std::string::npos);
  EXPECT_EQ(ParseError(ParseYaml("shape: ~\n")), "");  // empty section: the defaults
}

TEST(ConfigYaml, InvalidUtf8IsRefused) {
  EXPECT_THROW(ParseYaml("name: \"\xff\xfe\"\n"), ConfigError);
  EXPECT_THROW(ParseYaml("name: \xc0\xaf\n"), ConfigError);      // overlong
  EXPECT_THROW(ParseYaml("name: \xed\xa0\x80\n"), ConfigError);  // a surrogate
  EXPECT_EQ(ParseYaml("name: \"d3:\xc3\xa9\"\n")["name"], "d3:\xc3\xa9");
}

TEST(Config, BadValuesNameKeyValueAndAllowedRange) {
  const std::string e = ParseError(ParseYaml("shape: {depth: 0}"));
  EXPECT_NE(e.find("'shape.depth'"), std::string::npos) << e;
  EXPECT_NE(e.find("0"), std::string::npos) << e;
  EXPECT_NE(e.find(">= 1"), std::string::npos) << e;
  const std::string type = ParseError(ParseYaml("flag: 3"));
  EXPECT_NE(type.find("expected a boolean"), std::string::npos) << type;
  const std::string one_of = ParseError(ParseYaml("inner: {mode: medium}"));
  EXPECT_NE(one_of.find("one of: fast, slow"), std::string::npos) << one_of;
  EXPECT_NE(ParseError(ParseYaml("shape: {depth: 2.5}")).find("expected an integer"),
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

}  // namespace config_test
}  // namespace
}  // namespace neuromod

namespace neuromod {
namespace {
namespace config_test {

std::string YamlError(const std::string& yaml) {
  try {
    OuterSchema().Parse(ParseYaml(yaml));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ConfigNumbers, IntegersNeverWrapAndFloatsMustBeFinite) {
  // 2^32 + 1 does not fit an int: refused, not wrapped to 1.
  EXPECT_NE(YamlError("shape: {depth: 4294967297}").find("an integer in [-2147483648, 2147483647]"),
            std::string::npos);
  EXPECT_NE(YamlError("shape: {depth: 18446744073709551616}").find("shape.depth"),
            std::string::npos);
  EXPECT_NE(YamlError("shape: {depth: 1e400}").find("shape.depth"), std::string::npos);
  EXPECT_NE(YamlError("shape: {depth: 2.5}").find("an integer"), std::string::npos);
  EXPECT_EQ(OuterSchema().Parse(ParseYaml("shape: {depth: 1e3}")).depth, 1000);
  // Non-finite numbers are refused by name (.inf, 1e400 saturating to inf, .nan).
  EXPECT_NE(
      YamlError("inner: {rate: .inf}").find("value inf is a number; expected a finite number"),
      std::string::npos)
      << YamlError("inner: {rate: .inf}");
  EXPECT_NE(YamlError("inner: {rate: 1e400}").find("finite"), std::string::npos);
  EXPECT_NE(YamlError("inner: {rate: .nan}").find("inner.rate"), std::string::npos);
  EXPECT_NE(YamlError("range: [1, 1e30]").find("a list of an integer"), std::string::npos);
}

TEST(ConfigNumbers, UnsignedAndInt64Limits) {
  int64_t i = 0;
  uint64_t u = 0;
  EXPECT_TRUE(internal::Convert(Json(uint64_t{1} << 63), i).has_value());  // > INT64_MAX
  EXPECT_TRUE(internal::Convert(Json(int64_t{-1}), u).has_value());        // negative unsigned
  EXPECT_FALSE(internal::Convert(Json(uint64_t{18446744073709551615ULL}), u).has_value());
  EXPECT_EQ(u, 18446744073709551615ULL);
}

TEST(ConfigYaml, DuplicateKeysAreRefusedWithTheirLine) {
  try {
    ParseYaml("a: 1\nb:\n  c: 2\n  c: 3\n", "'x.yaml'");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("duplicate key 'c' in 'x.yaml' (line 4)"),
              std::string::npos)
        << e.what();
  }
}

TEST(ConfigYaml, ADirectoryIsNotAConfigFile) {
  EXPECT_THROW(LoadYamlFile(::testing::TempDir()), ConfigError);
}

}  // namespace config_test
}  // namespace
}  // namespace neuromod
