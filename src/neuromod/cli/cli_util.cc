#include "neuromod/cli/cli_util.h"

#include <algorithm>
#include <iostream>
#include <string_view>

#include "neuromod/core/error.h"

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

namespace {

// Digits of a non-negative decimal integer, or "" if `text` is not one.
std::string_view Digits(std::string_view text) {
  if (text.empty() || text.size() > 40) return {};
  for (char c : text) {
    if (c < '0' || c > '9') return {};
  }
  return text;
}

[[noreturn]] void BadInteger(const std::string& text, const std::string& flag,
                             const std::string& range) {
  throw UsageError(flag + ": '" + text + "' is not allowed; expected an integer in " + range);
}

}  // namespace

int64_t ParseIntegerOption(const std::string& text, const std::string& flag, int64_t lo,
                           int64_t hi) {
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  const bool negative = !text.empty() && text[0] == '-';
  const std::string_view digits = Digits(negative ? std::string_view(text).substr(1) : text);
  if (digits.empty() || (negative && lo >= 0)) BadInteger(text, flag, range);
  // Accumulate in unsigned 64 bits, refusing overflow.
  uint64_t value = 0;
  for (char c : digits) {
    const uint64_t d = static_cast<uint64_t>(c - '0');
    if (value > (UINT64_MAX - d) / 10) BadInteger(text, flag, range);
    value = value * 10 + d;
  }
  if (!negative && value > static_cast<uint64_t>(hi)) BadInteger(text, flag, range);
  if (negative && value > static_cast<uint64_t>(-(lo + 1)) + 1) BadInteger(text, flag, range);
  const int64_t signed_value =
      negative ? -static_cast<int64_t>(value - 1) - 1 : static_cast<int64_t>(value);
  if (signed_value < lo || signed_value > hi) BadInteger(text, flag, range);
  return signed_value;
}

uint64_t ParseSeedOption(const std::string& text, const std::string& flag) {
  const std::string_view digits = Digits(text);
  const std::string range = "[0, 18446744073709551615]";
  if (digits.empty()) BadInteger(text, flag, range);
  uint64_t value = 0;
  for (char c : digits) {
    const uint64_t d = static_cast<uint64_t>(c - '0');
    if (value > (UINT64_MAX - d) / 10) BadInteger(text, flag, range);
    value = value * 10 + d;
  }
  return value;
}

}  // namespace neuromod::cli
