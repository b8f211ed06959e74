// A text file written in whole lines: lines collect in a fixed buffer and a write(2) only ever carries
// complete ones (when the buffer is full, at flush() and at close()). A file cut short by kill -9 or a
// power loss therefore ends with its last complete line and holds everything up to the last flush. The
// frame log (candump_log.hpp) and `sixdof-ctl record` write through it; they flush every second.
#pragma once

#include <cstddef>
#include <cstdint>

namespace sixdof::linux_port {

class LineFile {
 public:
  static constexpr size_t kBufferBytes = 32768;  ///< also the longest line
  LineFile() = default;
  ~LineFile() { close(); }
  LineFile(const LineFile&) = delete;
  LineFile& operator=(const LineFile&) = delete;

  /// Creates (truncates) `path`; false when it cannot be written.
  bool open(const char* path);
  /// Writes what is buffered and closes the file.
  void close();
  bool is_open() const { return fd_ >= 0; }
  /// Room for a line of up to `max_bytes` (newline included): where to write it, then commit(its length).
  char* reserve(size_t max_bytes);
  void commit(size_t bytes) { used_ += bytes; }
  /// Appends `text`, which ends with a newline (one or more whole lines, shorter than the buffer).
  void append(const char* text, size_t bytes);
  /// Writes the buffered lines to the file.
  void flush();
  bool failed() const { return failed_; }  ///< a write failed (disk full, …)

 private:
  int fd_ = -1;
  char buffer_[kBufferBytes] = {};
  size_t used_ = 0;
  bool failed_ = false;
};

}  // namespace sixdof::linux_port
