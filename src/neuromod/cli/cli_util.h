// Small helpers shared by the CLI commands: CLI11 parsing with the contract's exit statuses.
#ifndef NEUROMOD_CLI_CLI_UTIL_H_
#define NEUROMOD_CLI_CLI_UTIL_H_

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

namespace neuromod::cli {

// Parses `args` with `app`. Returns -1 on success, else the exit status to return (0 after
// printing --help, 2 after printing a usage error).
int ParseOrExitCode(CLI::App& app, const std::vector<std::string>& args);

// Strict integer parsing of an option's text: decimal digits only (a leading '-' only where
// `lo` < 0), no wrap-around, inside [lo, hi]; otherwise UsageError naming `flag`, the text and
// the range.
int64_t ParseIntegerOption(const std::string& text, const std::string& flag, int64_t lo,
                           int64_t hi);
uint64_t ParseSeedOption(const std::string& text, const std::string& flag);  // [0, 2^64 − 1]

}  // namespace neuromod::cli

#endif  // NEUROMOD_CLI_CLI_UTIL_H_
