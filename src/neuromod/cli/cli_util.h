// Small helpers shared by the CLI commands: CLI11 parsing with the contract's exit statuses.
#ifndef NEUROMOD_CLI_CLI_UTIL_H_
#define NEUROMOD_CLI_CLI_UTIL_H_

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace neuromod::cli {

// Parses `args` with `app`. Returns -1 on success, else the exit status to return (0 after
// printing --help, 2 after printing a usage error).
int ParseOrExitCode(CLI::App& app, const std::vector<std::string>& args);

}  // namespace neuromod::cli

#endif  // NEUROMOD_CLI_CLI_UTIL_H_
