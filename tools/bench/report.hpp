// Printing helpers shared by the benchmark programs.
#pragma once

#include <cstdarg>
#include <cstdio>
#include <string>

namespace sixdof::bench {

/// printf into a std::string (lines of a table; at most 511 characters).
inline std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
inline std::string format(const char* fmt, ...) {
  char buf[512];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, args);
  va_end(args);
  return buf;
}

/// A table header, then a rule with '+' under every '|'.
inline void print_rule(const std::string& header) {
  std::string rule(header.size(), '-');
  for (size_t i = 0; i < header.size(); ++i) {
    if (header[i] == '|') rule[i] = '+';
    if (i < 2) rule[i] = ' ';
  }
  std::printf("%s\n%s\n", header.c_str(), rule.c_str());
}

}  // namespace sixdof::bench
