#include "neuromod/cli/cli_util.h"

#include <algorithm>
#include <iostream>

namespace neuromod::cli {

int ParseOrExitCode(CLI::App& app, const std::vector<std::string>& args) {
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 wants them reversed
  try {
    app.parse(reversed);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    std::cout << app.help("", CLI::AppFormatMode::All);
    return 0;
  } catch (const CLI::ParseError& e) {
    std::cerr << "neuromod " << app.get_name() << ": " << e.what() << "\n";
    std::cerr << "Run with --help for usage.\n";
    return 2;
  }
  return -1;
}

}  // namespace neuromod::cli
