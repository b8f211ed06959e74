// Numbers in the host tools' messages.
#pragma once

#include <cstdio>
#include <string>

namespace sixdof {

/// A number as a person reads it in a message: up to 6 significant digits ("1e+308", not 309 digits).
inline std::string readable(double v) {
  char s[32];
  std::snprintf(s, sizeof s, "%.6g", v);
  return s;
}

}  // namespace sixdof
