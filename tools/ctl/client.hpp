// sixdof-ctl's side of the conversation with the controller (firmware/protocol/sixdof.dbc), on any
// hal::CanBus: a SupervisorNode (ports/sim/supervisor_node.hpp: the protocol codec, the heartbeat,
// acks, status, telemetry) and the commands a person gives, each a function that returns the exit code:
//   0 done, 1 refused (the CommandAck reason in words), 3 fault (the fault code), 4 timeout or no
//   controller on the bus, 2 bad usage.
// Time comes from `pump`, which waits for the next event (a frame or a 10 ms tick), lets the node
// handle it and says the time; on a real bus it is the Linux loop, in a test the sim board's cycle.
#pragma once

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "ports/sim/supervisor_node.hpp"

namespace sixdof {

namespace exit_code {
constexpr int kDone = 0, kRefused = 1, kUsage = 2, kFault = 3, kTimeout = 4;
}

struct MoveRequest {
  Vector6<double> pose = Vector6<double>::Zero();  ///< m, rad: the target, or the offset from the actual pose
  bool absolute = false;
  protocol::MotionProfile profile = protocol::MotionProfile::Trapezoid;
  double speed = 1;  ///< fraction of the configured limits, 0.005..1
};

/// One streamed set-point: time from the start (s) and pose (m, rad).
struct StreamPoint {
  double t = 0;
  Vector6<double> pose = Vector6<double>::Zero();
};

/// Reads a stream file: a header line `t,x,y,z,roll,pitch,yaw` then rows in s, mm and degrees, times
/// increasing; '#' starts a comment line. Throws std::invalid_argument naming the line and the reason.
std::vector<StreamPoint> read_stream_csv(std::istream& in, const std::string& name);

/// Where `record` writes its CSV: whole lines, flushed once a second of telemetry and at the end, so a
/// recording cut short ends with its last complete line (sixdof-ctl: a LineFile, ports/linux/line_file.hpp).
class RecordSink {
 public:
  virtual void line(const std::string& text) = 0;  ///< one line, with its newline
  virtual void flush() = 0;
  virtual bool failed() const = 0;  ///< a write failed (disk full, …)

 protected:
  ~RecordSink() = default;
};

class Client final : private sim::SupervisorNode::Listener {
 public:
  /// Waits for the next event and handles it (node.cycle); returns the time in µs, or false when asked
  /// to stop (SIGINT).
  using Pump = std::function<bool(uint64_t* now_us)>;

  Client(hal::CanBus& bus, Pump pump, std::ostream& out, std::ostream& err, bool terminal);

  int status();
  int mode(protocol::ModeCommandCode command);  ///< arm, disarm, mpc, pi, stop
  int reset();                                  ///< fault reset, then waits until homed (Disarmed)
  int estop();
  int move(const MoveRequest& request);
  int stream(const std::vector<StreamPoint>& points);
  /// Telemetry: one line per frame (or refreshed in place on a terminal); to `csv` when given (exit 2
  /// when a write to it failed). Runs until the pump stops, or for `seconds` (0: forever).
  int watch(RecordSink* csv, double seconds);

  sim::SupervisorNode& node() { return node_; }
  /// How long the controller has to answer a command, and to be heard at all, µs.
  uint64_t answer_timeout_us = 1000000;
  uint64_t move_timeout_us = 120000000;

 private:
  void on_telemetry(const sim::TelemetryRow& r) override;
  void on_status(const protocol::Status&) override { last_status_us_ = now_; }
  /// No Status from the controller for answer_timeout_us (it died or left the bus): exit 4, not a wait
  /// of move_timeout_us.
  bool silent() const { return now_ - last_status_us_ > answer_timeout_us; }
  int silent_exit(const char* during);
  bool pump(uint64_t* now);
  /// Pumps until done() or the timeout; false on timeout or stop.
  bool wait(const std::function<bool()>& done, uint64_t timeout_us);
  /// The first Status with the heartbeat seen by the controller, else exit 4.
  int connect();
  int command(const hal::CanFrame& frame, uint8_t tag);  ///< sends it and waits for its ack
  int fault_exit(const char* during);
  bool faulted() const;
  std::string describe(const protocol::Status& s) const;

  sim::SupervisorNode node_;
  Pump pump_;
  std::ostream& out_;
  std::ostream& err_;
  bool terminal_;
  uint64_t now_ = 0, last_status_us_ = 0;
  sim::TelemetryRow last_row_;
  uint32_t rows_ = 0;
  std::function<void(const sim::TelemetryRow&)> on_row_;
};

}  // namespace sixdof
