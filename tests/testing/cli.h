// Runs the `neuromod` CLI binary from tests and captures its output, for the end-to-end suites
// (tests/cli_test.cc, tests/cli_hardening_test.cc).
#ifndef NEUROMOD_TESTS_TESTING_CLI_H_
#define NEUROMOD_TESTS_TESTING_CLI_H_

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace neuromod::testing {
namespace fs = std::filesystem;
using Json = nlohmann::json;

struct Result {
  int status = -1;
  std::string out;
  std::string err;
};

// Runs the CLI with `args` (a shell-quoted string), capturing stdout and stderr.
inline Result Cli(const std::string& args) {
  static std::atomic<int> counter{0};  // Cli may be called from several threads
  const fs::path err_path =
      fs::temp_directory_path() / ("neuromod_cli_test_" + std::to_string(::getpid()) + "_" +
                                   std::to_string(counter++) + ".err");
  const std::string cmd = std::string(NEUROMOD_CLI_PATH) + " " + args + " 2>" + err_path.string();
  Result r;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  std::array<char, 4096> buffer{};
  size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    r.out.append(buffer.data(), n);
  const int raw = ::pclose(pipe);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::ifstream in(err_path);
  std::stringstream ss;
  ss << in.rdbuf();
  r.err = ss.str();
  fs::remove(err_path);
  return r;
}

inline std::vector<Json> JsonLines(const std::string& text) {
  std::vector<Json> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) out.push_back(Json::parse(line));
  }
  return out;
}

inline fs::path TempDir(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("neuromod_cli_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

}  // namespace neuromod::testing

#endif  // NEUROMOD_TESTS_TESTING_CLI_H_
