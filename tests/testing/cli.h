// Runs the `neuromod` CLI binary from tests and captures its output, for the end-to-end suites
// (tests/*cli*_test.cc), and interrupts it mid-run for the resume tests.
#ifndef NEUROMOD_TESTS_TESTING_CLI_H_
#define NEUROMOD_TESTS_TESTING_CLI_H_

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace neuromod::testing {
namespace fs = std::filesystem;
using Json = nlohmann::json;

struct Result {
  int status = -1;
  std::string out;
  std::string err;
};

// Runs the shell command `cmd`, capturing stdout and stderr.
inline Result RunCommand(const std::string& cmd) {
  static std::atomic<int> counter{0};  // may be called from several threads
  const fs::path err_path =
      fs::temp_directory_path() / ("neuromod_cli_test_" + std::to_string(::getpid()) + "_" +
                                   std::to_string(counter++) + ".err");
  Result r;
  FILE* pipe = ::popen((cmd + " 2>" + err_path.string()).c_str(), "r");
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

// Runs the CLI with `args` (a shell-quoted string), capturing stdout and stderr.
inline Result Cli(const std::string& args) {
  return RunCommand(std::string(NEUROMOD_CLI_PATH) + " " + args);
}

// Starts the CLI with `args` (one string per argument, stdout and stderr discarded), sends it
// `signal` as soon as `wait_for` exists (a checkpoint file), and returns its exit status (-1 if
// it did not exit normally; `wait_for` not appearing within `timeout_seconds` still signals).
inline int InterruptWhenExists(const std::vector<std::string>& args, const fs::path& wait_for,
                               int signal, double timeout_seconds = 60.0) {
  std::vector<char*> argv;
  std::string program = NEUROMOD_CLI_PATH;
  argv.push_back(program.data());
  std::vector<std::string> copies = args;
  for (auto& a : copies) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t child = ::fork();
  if (child < 0) return -1;
  if (child == 0) {
    std::FILE* null_out = std::freopen("/dev/null", "w", stdout);
    std::FILE* null_err = std::freopen("/dev/null", "w", stderr);
    (void)null_out;
    (void)null_err;
    ::execv(program.c_str(), argv.data());
    ::_exit(127);
  }
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_seconds);
  while (!fs::exists(wait_for) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(child, signal);
  int raw = 0;
  ::waitpid(child, &raw, 0);
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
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

// The whole file as text ("" when it does not exist).
inline std::string ReadText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline fs::path TempDir(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("neuromod_cli_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

}  // namespace neuromod::testing

#endif  // NEUROMOD_TESTS_TESTING_CLI_H_
