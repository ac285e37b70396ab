#include "neuromod/core/json_file.h"

#include <filesystem>
#include <new>

#include "neuromod/core/error.h"
#include "neuromod/core/files.h"

namespace neuromod {

std::string OneLine(const std::exception& e) {
  if (const auto* fs_error = dynamic_cast<const std::filesystem::filesystem_error*>(&e)) {
    std::string s = "file system: " + fs_error->code().message();
    if (!fs_error->path1().empty()) s += ": '" + fs_error->path1().string() + "'";
    if (!fs_error->path2().empty()) s += ", '" + fs_error->path2().string() + "'";
    return s;
  }
  if (dynamic_cast<const std::bad_alloc*>(&e) != nullptr) {
    return "out of memory (is a size in the configuration larger than this machine allows?)";
  }
  std::string s = e.what();
  if (s.starts_with("[json.exception.")) {
    const auto close = s.find("] ");
    if (close != std::string::npos) s = s.substr(close + 2);
  }
  const auto nl = s.find('\n');
  return nl == std::string::npos ? s : s.substr(0, nl);
}

Json ParseJsonText(const std::string& text, const std::string& source) {
  const Json::parser_callback_t limit_depth = [&](int depth, Json::parse_event_t, Json&) {
    if (depth > kMaxJsonDepth) {
      throw RuntimeFailure(internal::Concat(source, " is not valid JSON: nested deeper than ",
                                            kMaxJsonDepth, " levels"));
    }
    return true;
  };
  try {
    return Json::parse(text, limit_depth);
  } catch (const Json::exception& e) {
    throw RuntimeFailure(source + " is not valid JSON: " + OneLine(e));
  }
}

Json ReadJsonFile(const std::string& path) {
  return ParseJsonText(ReadFile(path), "'" + path + "'");
}

}  // namespace neuromod
