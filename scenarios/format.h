#pragma once

/// @file
/// printf-style formatting of one number, for the tables, captions and verdicts the suite writes.

#include <cstdio>
#include <string>

namespace reflex::scenarios {

/// `v` formatted by `format`, a literal with exactly one conversion of a double ("%.3f", "%g");
/// at most 63 characters are kept.
inline std::string FormatNumber(const char* format, double v) {
  char buf[64];
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wformat-nonliteral"
  std::snprintf(buf, sizeof(buf), format, v);  // the formats are literals at every call
#pragma GCC diagnostic pop
  return buf;
}

}  // namespace reflex::scenarios
