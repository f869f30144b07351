#include "tests/fuzz/fuzz_target.h"

#include <stdexcept>

namespace reflex::fuzz {

void ExpectCleanError(const std::exception& error, const std::string& source, bool error_form) {
  const std::string message = error.what();
  if (message.compare(0, source.size(), source) != 0) {
    Violated("the error message does not start with the source name '" + source + "': " + message);
  }
  if (error_form && message.find(": error: ") == std::string::npos) {
    Violated("the error message lacks the '<source>:<line>: error: ' form: " + message);
  }
}

void Violated(const std::string& what) {
  throw std::logic_error("fuzz property violated: " + what);
}

}  // namespace reflex::fuzz
