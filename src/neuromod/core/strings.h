// Small string helpers shared by the config system, the CSV logs and the CLI.
#ifndef NEUROMOD_CORE_STRINGS_H_
#define NEUROMOD_CORE_STRINGS_H_

#include <string>
#include <string_view>
#include <vector>

namespace neuromod {

// Splits `text` at every `delimiter`, keeping empty fields: "a..b" on '.' gives {"a", "", "b"}
// and "" gives {""}.
inline std::vector<std::string> Split(std::string_view text, char delimiter) {
  std::vector<std::string> fields;
  size_t start = 0;
  for (size_t i = 0; i <= text.size(); ++i) {
    if (i == text.size() || text[i] == delimiter) {
      fields.emplace_back(text.substr(start, i - start));
      start = i + 1;
    }
  }
  return fields;
}

// Joins `items` with `separator` between them: {"a", "b"} with ", " gives "a, b"; {} gives "".
inline std::string Join(const std::vector<std::string>& items, std::string_view separator) {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += separator;
    out += items[i];
  }
  return out;
}

}  // namespace neuromod

#endif  // NEUROMOD_CORE_STRINGS_H_
