#include "ports/linux/candump_log.hpp"

#include <cstdio>
#include <cstring>
#include <ctime>

namespace sixdof::linux_port {

namespace {
constexpr char kHex[] = "0123456789ABCDEF";
}

int format_candump_line(char* out, const hal::CanFrame& f, uint64_t unix_us, const char* interface) {
  int n = std::snprintf(out, 56, "(%010llu.%06llu) %.15s ", static_cast<unsigned long long>(unix_us / 1000000u),
                        static_cast<unsigned long long>(unix_us % 1000000u), interface);
  const int digits = f.extended ? 8 : 3;
  for (int i = digits - 1; i >= 0; --i) out[n++] = kHex[(f.id >> (4 * i)) & 0xF];
  out[n++] = '#';
  const int dlc = f.dlc > 8 ? 8 : f.dlc;
  if (f.rtr) {
    out[n++] = 'R';
    // cppcheck-suppress knownConditionTrueFalse ; a remote frame may carry a DLC of 1..8
    if (dlc > 0) out[n++] = char('0' + dlc);
  } else {
    for (int i = 0; i < dlc; ++i) {
      out[n++] = kHex[f.data[i] >> 4];
      out[n++] = kHex[f.data[i] & 0xF];
    }
  }
  out[n] = '\0';
  return n;
}

bool CandumpLog::open(const char* path, const char* interface) {
  std::strncpy(interface_, interface, sizeof interface_ - 1);
  lines_ = 0;
  return file_.open(path);
}

void CandumpLog::write(const hal::CanFrame& frame, uint64_t unix_us) {
  if (!file_.is_open()) return;
  char* line = file_.reserve(kCandumpLineBytes);
  const int n = format_candump_line(line, frame, unix_us, interface_);
  line[n] = '\n';
  file_.commit(size_t(n) + 1);
  ++lines_;
}

}  // namespace sixdof::linux_port
