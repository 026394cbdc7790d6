#include "common/check.h"

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace adb::internal {

void ThrowFailedCheck(const char* condition, const char* file, int line,
                      const std::string& message) {
  std::ostringstream os;
  os << "failure at " << file << ":" << line << ": condition '" << condition << "' failed";
  if (!message.empty()) os << ": " << message;
  throw std::logic_error(os.str());
}

void AbortFailedCheck(const char* condition, const char* file, int line) {
  std::fprintf(stderr, "abort at %s:%d: condition '%s' failed\n", file, line, condition);
  std::abort();
}

void ThrowSizeMismatch(const char* what, long actual, long expected, const char* file, int line) {
  std::ostringstream os;
  os << "size mismatch at " << file << ":" << line << ": " << what << " is " << actual
     << ", expected " << expected;
  throw std::logic_error(os.str());
}

}  // namespace adb::internal
