// Error types and invariant checks shared by the whole library.
//
// Two tiers, as in OpenSpiel and EnvPool: user mistakes (bad config values, bad CLI input,
// invalid actions) throw `ConfigError`/`UsageError`, which the CLI maps to exit status 2 with the
// message as is; broken internal invariants throw `RuntimeFailure` via NEUROMOD_CHECK (exit 1).
// Library code never calls exit().
#ifndef NEUROMOD_CORE_ERROR_H_
#define NEUROMOD_CORE_ERROR_H_

#include <sstream>
#include <stdexcept>
#include <string>

namespace neuromod {

// A configuration key has a value that is not allowed, or the key does not exist.
class ConfigError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Command-line usage error or invalid argument passed to a public API (e.g. an action out of
// range). Maps to exit status 2.
class UsageError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Something failed at run time (I/O, numerical blow-up, broken invariant). Maps to exit status 1.
class RuntimeFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace internal {
[[noreturn]] void FailCheck(const char* file, int line, const char* condition,
                            const std::string& message);

template <class... Args>
std::string Concat(const Args&... args) {
  std::ostringstream out;
  (out << ... << args);
  return out.str();
}
}  // namespace internal

}  // namespace neuromod

// Always-on invariant check; throws neuromod::RuntimeFailure naming file, line and condition.
#define NEUROMOD_CHECK(condition, ...)                                  \
  do {                                                                  \
    if (!(condition)) {                                                 \
      ::neuromod::internal::FailCheck(                                  \
          __FILE__, __LINE__, #condition,                               \
          ::neuromod::internal::Concat("" __VA_OPT__(, ) __VA_ARGS__)); \
    }                                                                   \
  } while (false)

#endif  // NEUROMOD_CORE_ERROR_H_
