// The committed golden fixtures that tools/golden/*.py compute with the authors' own code (one
// JSON file per algorithm: shared settings plus named cases), as the golden tests read them.
#ifndef NEUROMOD_TESTS_TESTING_GOLDEN_FIXTURES_H_
#define NEUROMOD_TESTS_TESTING_GOLDEN_FIXTURES_H_

#include <map>
#include <memory>
#include <stdexcept>
#include <string>

#include "neuromod/core/config.h"
#include "neuromod/core/files.h"

namespace neuromod::testing {

// The fixture at `path` (relative to the source tree), parsed once per test process.
inline const Json& GoldenFixture(const std::string& path) {
  static auto* parsed = new std::map<std::string, std::unique_ptr<Json>>();
  std::unique_ptr<Json>& j = (*parsed)[path];
  if (j == nullptr) {
    j = std::make_unique<Json>(
        Json::parse(ReadFile(std::string(NEUROMOD_SOURCE_DIR) + "/" + path)));
  }
  return *j;
}

// The case named `name` in the fixture's "cases" list.
inline const Json& GoldenCase(const std::string& path, const std::string& name) {
  for (const Json& c : GoldenFixture(path).at("cases")) {
    if (c.at("name") == name) return c;
  }
  throw std::runtime_error("no case " + name + " in " + path);
}

}  // namespace neuromod::testing

#endif  // NEUROMOD_TESTS_TESTING_GOLDEN_FIXTURES_H_
