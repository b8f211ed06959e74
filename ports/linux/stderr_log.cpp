#include "ports/linux/stderr_log.hpp"

#include <cstdio>

namespace sixdof::linux_port {

void StderrLog::log(const hal::LogEvent& e) {
  char line[512];  // the event's text, then the newline (a line too long is cut, never the newline)
  constexpr size_t kText = sizeof line - 2;
  int n = std::snprintf(line, sizeof line, "%s: [%5llu.%06llu] %s: %s -> %s (%s)", program_,
                        static_cast<unsigned long long>(e.time_us / 1000000u),
                        static_cast<unsigned long long>(e.time_us % 1000000u), e.source, e.from, e.to, e.reason);
  const auto room = [&] { return n < 0 || size_t(n) >= kText ? size_t(0) : kText + 1 - size_t(n); };
  if (e.detail_name[0] != '\0' && room() > 0) n += std::snprintf(line + n, room(), " %s=%s", e.detail_name, e.detail);
  if (e.node != 0 && room() > 0) n += std::snprintf(line + n, room(), " node=%u", unsigned(e.node));
  const size_t end = n < 0 ? 0 : size_t(n) < kText ? size_t(n) : kText;
  line[end] = '\n';
  line[end + 1] = '\0';
  (void)std::fputs(line, stderr);
}

}  // namespace sixdof::linux_port
