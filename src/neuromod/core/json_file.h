// Reading the JSON files neuromod writes into run directories (checkpoint state and manifests,
// summaries, status files) so that a damaged or hostile file is one clear error, never a crash:
// nesting is capped, and nlohmann's "[json.exception.parse_error.101] ..." text becomes one line
// naming the file; and turning any library's exception text into one line for the user.
// (Infrastructure, no thesis section; experiment configs are YAML: core/config_io.h.)
#ifndef NEUROMOD_CORE_JSON_FILE_H_
#define NEUROMOD_CORE_JSON_FILE_H_

#include <exception>
#include <string>

#include "neuromod/core/config.h"

namespace neuromod {

// Nesting deeper than this is refused (neuromod's own files are a few levels deep).
inline constexpr int kMaxJsonDepth = 64;

// Parses JSON text. Throws RuntimeFailure "<source> is not valid JSON: <reason>".
Json ParseJsonText(const std::string& text, const std::string& source);
// Reads and parses a JSON file (core/files.h ReadFile, then ParseJsonText); RuntimeFailure
// naming the file if it cannot be read or parsed.
Json ReadJsonFile(const std::string& path);

// An exception's message on one line, for users: without nlohmann's "[json.exception.<kind>] "
// prefix, without anything after the first line (LibTorch's c10::Error appends a backtrace),
// "file system: <reason>: '<path>'" for std::filesystem errors and "out of memory ..." for
// std::bad_alloc.
std::string OneLine(const std::exception& e);

}  // namespace neuromod

#endif  // NEUROMOD_CORE_JSON_FILE_H_
