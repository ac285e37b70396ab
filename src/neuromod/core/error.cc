#include "neuromod/core/error.h"

namespace neuromod::internal {

void FailCheck(const char* file, int line, const char* condition, const std::string& message) {
  std::ostringstream out;
  out << "internal check failed at " << file << ":" << line << ": " << condition;
  if (!message.empty()) out << " (" << message << ")";
  throw RuntimeFailure(out.str());
}

}  // namespace neuromod::internal
