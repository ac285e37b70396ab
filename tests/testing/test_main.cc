// The main() of neuromod's grouped test executables.
//
// Test files are compiled into a few executables (tests/CMakeLists.txt: one per area, in unity
// batches, for a faster first build), yet each file stays its own CTest test, with its own
// timeout and its own process: CTest runs `<executable> --test_file=<name>_test.cc`, and this
// main runs only the tests defined in that file (GoogleTest records each test's source file).
// Without --test_file the executable runs all its tests, and --gtest_filter works as usual.

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <string_view>

namespace {

constexpr std::string_view kFileFlag = "--test_file=";

bool EndsWithFile(std::string_view path, std::string_view file) {
  if (path.size() < file.size() || path.substr(path.size() - file.size()) != file) return false;
  return path.size() == file.size() || path[path.size() - file.size() - 1] == '/';
}

// The GoogleTest filter that selects exactly the tests of `file`, or "" (with a message on stderr)
// when there are none or when a test of that file shares its full name with a test of another
// file (the filter could not tell them apart).
std::string FilterForFile(std::string_view file) {
  const ::testing::UnitTest& unit = *::testing::UnitTest::GetInstance();
  std::map<std::string, std::string> file_of;  // full test name -> source file
  std::string filter;
  for (int i = 0; i < unit.total_test_suite_count(); ++i) {
    const ::testing::TestSuite& suite = *unit.GetTestSuite(i);
    for (int j = 0; j < suite.total_test_count(); ++j) {
      const ::testing::TestInfo& test = *suite.GetTestInfo(j);
      const std::string name = std::string(suite.name()) + "." + test.name();
      auto [it, fresh] = file_of.emplace(name, test.file());
      const bool mine = EndsWithFile(test.file(), file);
      if (!fresh && (mine || EndsWithFile(it->second, file))) {
        std::fprintf(stderr, "test_main: %s is defined in both %s and %s\n", name.c_str(),
                     it->second.c_str(), test.file());
        return "";
      }
      if (mine) filter += (filter.empty() ? "" : ":") + name;
    }
  }
  if (filter.empty()) {
    std::fprintf(stderr,
                 "test_main: --test_file=%.*s: this executable has no tests from that file\n",
                 static_cast<int>(file.size()), file.data());
  }
  return filter;
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  std::string file;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg.substr(0, kFileFlag.size()) == kFileFlag) {
      file = arg.substr(kFileFlag.size());
    } else {
      std::fprintf(stderr,
                   "test_main: unknown argument %s (allowed: --test_file=<name>_test.cc "
                   "and GoogleTest's --gtest_* flags)\n",
                   argv[i]);
      return 2;
    }
  }
  if (!file.empty()) {
    if (GTEST_FLAG_GET(filter) != "*") {
      std::fprintf(stderr, "test_main: give --test_file or --gtest_filter, not both\n");
      return 2;
    }
    const std::string filter = FilterForFile(file);
    if (filter.empty()) return 2;
    GTEST_FLAG_SET(filter, filter);
  }
  return RUN_ALL_TESTS();
}
