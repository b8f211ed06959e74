// Every frame a program sends and receives, in can-utils' candump log format
// (`candump -L`, replayable with `canplayer`):
//     (1734567890.123456) vcan0 181#0011223344556677
// standard identifiers as 3 hex digits, extended as 8, remote frames `#R` and
// their length. Written in whole lines (line_file.hpp): flush() once a second and at the end.
#pragma once

#include <cstdint>

#include "hal/can_bus.hpp"
#include "ports/linux/line_file.hpp"

namespace sixdof::linux_port {

constexpr int kCandumpLineBytes = 96;

/// One candump log line for `frame` at `unix_us` (µs since the epoch) on `interface`, without the
/// newline; returns its length (under 90 characters: `out` holds kCandumpLineBytes).
int format_candump_line(char* out, const hal::CanFrame& frame, uint64_t unix_us, const char* interface);

class CandumpLog {
 public:
  CandumpLog() = default;
  CandumpLog(const CandumpLog&) = delete;
  CandumpLog& operator=(const CandumpLog&) = delete;
  ~CandumpLog() = default;

  /// Creates (truncates) `path`; false when it cannot be written.
  bool open(const char* path, const char* interface);
  /// Writes what is buffered and closes the file.
  void close() { file_.close(); }
  bool is_open() const { return file_.is_open(); }
  void write(const hal::CanFrame& frame, uint64_t unix_us);
  /// Writes the buffered lines to the file (the programs call it every second).
  void flush() { file_.flush(); }
  uint64_t lines() const { return lines_; }
  bool failed() const { return file_.failed(); }  ///< a write failed (disk full, …)

 private:
  LineFile file_;
  char interface_[16] = {};
  uint64_t lines_ = 0;
};

}  // namespace sixdof::linux_port
