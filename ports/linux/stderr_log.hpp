// hal::LogSink to stderr, one line per event, stamped with the firmware's time:
//     [   12.345678] supervisor: boot -> configure_drives (power_on)
#pragma once

#include "hal/log_sink.hpp"

namespace sixdof::linux_port {

class StderrLog final : public hal::LogSink {
 public:
  explicit StderrLog(const char* program) : program_(program) {}
  /// The event as one line, written at once (threads logging together do not interleave within a line).
  void log(const hal::LogEvent& e) override;

 private:
  const char* program_;
};

}  // namespace sixdof::linux_port
