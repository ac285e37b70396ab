// Hostile input for the YAML reader (config_io.h): cyclic and exponential aliases, deep nesting,
// oversized and endless files, and every built-in config truncated and mutated. Whatever the
// input, ParseYaml / LoadYamlFile / ApplyOverride either return a tree or throw ConfigError naming
// the source — never crash, hang or throw anything else.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>

#include "neuromod/core/config_io.h"
#include "neuromod/core/error.h"

namespace neuromod {
namespace {
namespace config_io_fuzz_test {
namespace fs = std::filesystem;

constexpr size_t kTextLimitForTest = (size_t{16} << 20) + 1;  // one byte over config_io's limit

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// The ConfigError's text, or "" if the text parsed; any other exception fails the test.
std::string ParseProblem(const std::string& text, const std::string& source = "<fuzz>") {
  try {
    ParseYaml(text, source);
  } catch (const ConfigError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a ConfigError: " << e.what() << "\n for: " << text.substr(0, 200);
    return e.what();
  }
  return "";
}

TEST(YamlFuzz, CyclicAliasesAreRefusedNotRecursedInto) {
  for (const std::string text :
       {"&a [*a]", "&a {x: *a}", "a: &x [1, *x]", "&a [[[*a]]]", "- &a [*a, *a]"}) {
    const std::string problem = ParseProblem(text, "'cycle.yaml'");
    EXPECT_NE(problem.find("'cycle.yaml'"), std::string::npos) << text << ": " << problem;
    EXPECT_NE(problem.find("nested deeper"), std::string::npos) << text << ": " << problem;
  }
}

TEST(YamlFuzz, AliasBombsStopAtTheValueBudget) {
  // "Billion laughs": each level repeats the previous one nine times (9^9 values in 400 bytes).
  std::string bomb = "a: &a [x, x, x, x, x, x, x, x, x]\n";
  for (char c = 'b'; c <= 'j'; ++c) {
    const std::string prev(1, static_cast<char>(c - 1));
    bomb += std::string(1, c) + ": &" + c + " [*" + prev + ", *" + prev + ", *" + prev + ", *" +
            prev + ", *" + prev + ", *" + prev + ", *" + prev + ", *" + prev + ", *" + prev + "]\n";
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::string problem = ParseProblem(bomb);
  EXPECT_NE(problem.find("expands to more than"), std::string::npos) << problem;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10.0);
  // Few values but long strings repeated: the text budget stops it.
  const std::string long_strings = "a: &a \"" + std::string(1 << 20, 'x') +
                                   "\"\nb: &b [*a, *a, *a, *a, *a, *a, *a, *a]\n"
                                   "c: &c [*b, *b, *b, *b, *b, *b, *b, *b]\n"
                                   "d: [*c, *c, *c, *c, *c, *c, *c, *c]\n";
  EXPECT_NE(ParseProblem(long_strings).find("bytes of text"), std::string::npos);
  // A modest use of aliases still works.
  const Json ok = ParseYaml("base: &b {lr: 0.1}\nx: *b\ny: [*b, *b]\n");
  EXPECT_EQ(ok["y"][1]["lr"], 0.1);
}

TEST(YamlFuzz, DeepNestingAndOddKeysAreErrors) {
  EXPECT_NE(ParseProblem(std::string(100, '[') + std::string(100, ']')).find("nested deeper"),
            std::string::npos);
  // yaml-cpp's own parser guard (far deeper than ours) also ends in a ConfigError.
  EXPECT_NE(ParseProblem(std::string(100000, '[')), "");
  EXPECT_NE(ParseProblem(std::string(50, '{') + "a: 1" + std::string(50, '}')), "");
  const Json nested = ParseYaml(std::string(60, '[') + "1" + std::string(60, ']'));
  EXPECT_TRUE(nested.is_array());
  EXPECT_NE(ParseProblem("[1, 2]: x").find("mapping key"), std::string::npos);
  EXPECT_NE(ParseProblem("? {a: 1}\n: x\n").find("mapping key"), std::string::npos);
  EXPECT_NE(ParseProblem("~: 1").find("mapping key"), std::string::npos);
  EXPECT_NE(ParseProblem(std::string(kTextLimitForTest, ' ')).find("limit"), std::string::npos);
}

TEST(YamlFuzz, OverridesNameTheirKey) {
  Json tree = Json::object();
  for (const std::string value : {"&a [*a]", "[", "{a: 1", "&a [*a, *a]", "*undefined"}) {
    try {
      ApplyOverride(tree, "agent.ppo.hidden_sizes=" + value);
      ADD_FAILURE() << value << " was accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("--set agent.ppo.hidden_sizes"), std::string::npos)
          << e.what();
    }
  }
}

TEST(YamlFuzz, EndlessOversizedAndMissingFiles) {
  if (fs::exists("/dev/zero")) {
    try {
      LoadYamlFile("/dev/zero");
      ADD_FAILURE() << "/dev/zero was read";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("'/dev/zero' is larger than"), std::string::npos)
          << e.what();
    }
  }
  const fs::path dir = fs::temp_directory_path() / "neuromod_yaml_fuzz";
  fs::remove_all(dir);
  fs::create_directories(dir);
  EXPECT_THROW(LoadYamlFile((dir / "missing.yaml").string()), ConfigError);
  EXPECT_THROW(LoadYamlFile(dir.string()), ConfigError);
  {
    std::ofstream big(dir / "big.yaml");
    const std::string line = "# " + std::string(1022, 'x') + "\n";
    for (int i = 0; i < 17 * 1024; ++i) big << line;  // 17 MiB of comments
  }
  EXPECT_THROW(LoadYamlFile((dir / "big.yaml").string()), ConfigError);
  std::ofstream(dir / "binary.yaml", std::ios::binary) << std::string("\0\xff\xfe{[\x01", 7);
  EXPECT_NO_FATAL_FAILURE(ParseProblem(ReadAll(dir / "binary.yaml")));
  fs::remove_all(dir);
}

TEST(YamlFuzz, TruncatedAndMutatedConfigsNeverCrash) {
  std::mt19937 rng(20261220);
  const std::string alphabet = "&*[]{}:,-?!|>'\"#%@` \n\t0aZ.\\\x80\xff";
  int files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(NEUROMOD_SOURCE_DIR "/configs")) {
    if (entry.path().extension() != ".yaml") continue;
    const std::string text = ReadAll(entry.path());
    ++files;
    // Every 7th truncation point, and 40 random mutations of 1-4 bytes.
    for (size_t n = 0; n < text.size(); n += 7) ParseProblem(text.substr(0, n));
    for (int m = 0; m < 40; ++m) {
      std::string t = text;
      const int edits = 1 + static_cast<int>(rng() % 4);
      for (int e = 0; e < edits && !t.empty(); ++e) {
        const size_t at = rng() % t.size();
        switch (rng() % 3) {
          case 0:
            t[at] = alphabet[rng() % alphabet.size()];
            break;
          case 1:
            t.insert(at, 1, alphabet[rng() % alphabet.size()]);
            break;
          default:
            t.erase(at, 1);
        }
      }
      ParseProblem(t);
    }
  }
  EXPECT_GT(files, 10);
}

}  // namespace config_io_fuzz_test
}  // namespace
}  // namespace neuromod
