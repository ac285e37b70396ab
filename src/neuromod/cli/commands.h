// The `neuromod` command-line tool: one function per command (the contract is docs/cli.md).
// Each returns the process exit status; usage/config errors are thrown as UsageError/ConfigError
// and mapped to exit status 2 by main().
#ifndef NEUROMOD_CLI_COMMANDS_H_
#define NEUROMOD_CLI_COMMANDS_H_

#include <string>
#include <vector>

namespace neuromod::cli {

using Args = std::vector<std::string>;  // arguments after the command name

int ListCommand(const Args& args);
int EnvCommand(const Args& args);
int RunCommand(const Args& args);
int ReportCommand(const Args& args);
int BenchCommand(const Args& args);

// Where the shipped configs live: the source tree when run from a build tree, else the install.
std::string ConfigRoot();

}  // namespace neuromod::cli

#endif  // NEUROMOD_CLI_COMMANDS_H_
