// sixdof-ctl's side of the conversation with the controller (firmware/protocol/sixdof.dbc), on any
// hal::CanBus: a SupervisorNode (ports/sim/supervisor_node.hpp: the protocol codec, the heartbeat,
// acks, status, telemetry, reports) and the commands a person gives, each a function that returns the exit
// code: 0 done, 1 refused (the CommandAck reason in words; `check`: unreachable), 3 fault (the fault
// code), 4 timeout or no controller on the bus, 2 bad usage.
// Time comes from `pump`, which waits for the next event (a frame or a 10 ms tick), lets the node
// handle it and says the time; on a real bus it is the Linux loop, in a test the sim board's cycle.
#pragma once

#include <algorithm>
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

/// One key event of a jog: at `t` s since the jog started, a key as the terminal sends it (' ' is space,
/// 'q' quit).
struct JogKey {
  double t = 0;
  char key = 0;
};

/// Reads a jog script (`sixdof-ctl jog --script FILE`): lines `T KEY`, T in s since the start (not
/// decreasing), KEY one printable character or the word `space` or `quit`; '#' starts a comment line.
/// Throws std::invalid_argument naming the line and the reason.
std::vector<JogKey> read_jog_script(std::istream& in, const std::string& name);

/// Where a jog's keys come from: the terminal (sixdof-ctl, raw mode) or a script.
class KeySource {
 public:
  /// The next key pressed by `t` s since the jog started; false when there is none (yet).
  virtual bool next(double t, char* key) = 0;
  /// No key will come any more (the end of a script).
  virtual bool ended() const = 0;

 protected:
  ~KeySource() = default;
};

/// The keys of a script, each when its time has come.
class ScriptKeys final : public KeySource {
 public:
  explicit ScriptKeys(std::vector<JogKey> keys) : keys_(std::move(keys)) {}
  bool next(double t, char* key) override;
  bool ended() const override { return next_ >= keys_.size(); }

 private:
  std::vector<JogKey> keys_;
  size_t next_ = 0;
};

/// The jog's key map and state: which axes jog which way, the speed, the frame. A key press jogs its axis
/// in its direction (the opposite key reverses it) until no press of it came for kReleaseUs (a terminal
/// repeats a held key every ~30 ms after a delay of ~0.5 s), or space.
///   x a/d, y s/w, z f/r, roll j/l, pitch k/i, yaw u/o (the first key minus, the second plus; upper case
///   the same), space stop all, 1-9 speed 0.1-0.9, 0 speed 1, t toggle work/tool (stops all first),
///   q or Esc quit.
class JogKeys {
 public:
  static constexpr uint64_t kReleaseUs = 600000;
  enum class Effect : uint8_t { None, Changed, Quit, Unknown };

  JogKeys(double speed, protocol::JogFrame frame) : speed_(speed), frame_(frame) {}
  Effect press(char key, uint64_t now_us);
  /// Releases the axes whose key did not come again for kReleaseUs; true when one was.
  bool expire(uint64_t now_us);
  void stop_all() { std::fill(direction_, direction_ + 6, 0); }
  bool moving() const;
  int direction(int axis) const { return direction_[axis]; }
  double speed() const { return speed_; }
  protocol::JogFrame frame() const { return frame_; }
  /// The JogCommand of this state: each jogging axis at ±speed.
  protocol::JogCommand command(uint8_t counter) const;
  /// "+x -yaw" (or "-"), the speed and the frame: "jog +x -yaw, speed 0.5, frame work".
  std::string describe() const;

 private:
  int direction_[6] = {};
  uint64_t pressed_us_[6] = {};
  double speed_;
  protocol::JogFrame frame_;
};

struct JogOptions {
  double speed = 0.2;  ///< fraction of the planning velocity limit, 0.05..1
  protocol::JogFrame frame = protocol::JogFrame::Work;
};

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
  /// Moves and waits for its end; prints the MoveResult. Re-targeted by another client's move: exit 0,
  /// "re-targeted by move N".
  int move(const MoveRequest& request);
  /// The move's targets latched under the next move id and checked (MoveCheck): "reachable" (0), or
  /// "unreachable: <reason>: <limit> <axis or leg> at <n>% of the path" (1). Nothing moves (a disarmed
  /// platform is armed, as for a move).
  int check(const MoveRequest& request);
  /// The work or tool frame (x, y, z, roll, pitch, yaw in m, rad) or the pivot (x, y, z): set, or
  /// shown (Query) when `value` is null.
  int frame(protocol::FrameId frame, const Vector6<double>* value);
  /// One axis's soft limits (m or rad) set, or all six shown when `axis` < 0.
  int limits(int axis, double lower, double upper);
  int legs();    ///< the six leg lengths (Query LegLengths), mm
  int drives();  ///< the six drives' CiA 402 states (Query DriveStates)
  /// Jogs from the keys of `keys` (JogKeys' map) until quit; a JogCommand every kJogPeriodUs while an
  /// axis jogs. A status line: refreshed on a terminal, one per change otherwise.
  int jog(const JogOptions& options, KeySource& keys);
  static constexpr uint64_t kJogPeriodUs = 50000;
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
  void on_ack(const protocol::CommandAck& a) override;
  void on_frame(const hal::CanFrame& f) override;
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
  /// Sends a Query and waits for its ack and for `count` (a Reports serial) to grow.
  int query(protocol::QueryItem item, const std::function<uint32_t()>& count);
  /// Connected, not faulted, and a pose telemetry row received (else its exit code, saying `during`).
  int ready(const char* during);
  int arm_if_disarmed();  ///< a move or a jog arms the platform first
  /// move's and check's first part: connect, the target (relative to the actual pose unless absolute),
  /// arming, the next move id, the two target frames latched.
  int latch(const MoveRequest& m, const char* during, uint8_t* id, Vector6<double>* target);
  void send_jog(const protocol::JogCommand& j);
  std::string pose_text() const;  ///< "x … yaw … (mm, deg)" of the last telemetry row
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
  uint8_t query_tag_ = 0;
  // The MoveResult of the move being waited for (move_id watched_), caught as its frame comes.
  int watched_ = -1;
  protocol::MoveResult result_;
  bool have_result_ = false;
  protocol::CommandAck jog_refusal_;  ///< the last refused JogCommand (acked_id 0: none)
};

}  // namespace sixdof
