// Entry point of the `neuromod` command-line tool. Maps errors to the contract's exit statuses:
// 0 success, 2 usage or configuration error, 1 runtime failure.
#include <malloc.h>

#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "neuromod/cli/commands.h"
#include "neuromod/core/error.h"
#include "neuromod/core/json_file.h"

namespace {

constexpr const char* kUsage =
    "neuromod " NEUROMOD_VERSION
    " - neuromodulated networks for lifelong RL\n\n"
    "Usage: neuromod <command> [options]\n\n"
    "Commands:\n"
    "  list                     registered environments, methods, experiments\n"
    "  env <name> [options]     inspect / step / render one environment\n"
    "  run <experiment|file>    run an experiment (curriculum, meta-RL, evolution)\n"
    "  report <run-dir>...      tables, statistics and plots from finished runs\n"
    "  bench [env|ppo|...]      throughput figures\n\n"
    "Options: --version, --help; `neuromod <command> --help` for a command's options.\n";

}  // namespace

int main(int argc, char** argv) {
  // Keep large blocks (rollout samples, parameter backups: a few hundred KB each, allocated every
  // PPO iteration) on the heap instead of fresh mmap()s whose pages fault in on every first touch.
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    std::cout << kUsage;
    return args.empty() ? 2 : 0;
  }
  if (args[0] == "--version" || args[0] == "-V") {
    std::cout << "neuromod " << NEUROMOD_VERSION << "\n";
    return 0;
  }
  const std::string command = args[0];
  const neuromod::cli::Args rest(args.begin() + 1, args.end());
  try {
    if (command == "list") return neuromod::cli::ListCommand(rest);
    if (command == "env") return neuromod::cli::EnvCommand(rest);
    if (command == "run") return neuromod::cli::RunCommand(rest);
    if (command == "report") return neuromod::cli::ReportCommand(rest);
    if (command == "bench") return neuromod::cli::BenchCommand(rest);
    std::cerr << "neuromod: unknown command '" << command
              << "'; commands: list, env, run, report, bench (see --help)\n";
    return 2;
  } catch (const neuromod::ConfigError& e) {
    std::cerr << "neuromod " << command << ": " << e.what() << "\n";
    return 2;
  } catch (const neuromod::UsageError& e) {
    std::cerr << "neuromod " << command << ": " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    // One line naming the problem: no nlohmann prefixes, LibTorch backtraces or raw
    // filesystem_error text.
    std::cerr << "neuromod " << command << ": error: " << neuromod::OneLine(e) << "\n";
    return 1;
  }
}
