// The controller application: everything the firmware runs, behind the HAL.
//
// The port constructs one App (statically) with its CAN bus, a clock and a
// watchdog, calls start() once, and then, every control period ts:
//     app.poll(now);   // drain received frames: commands, drive feedback
//     app.tick(now);   // one control cycle (app.cpp, top to bottom)
// Both run in one context (hal/README.md); poll() may also run more often,
// tick() must run once per period, right after a poll(). Times are one
// monotonic clock; a time earlier than one already seen (a poll stamped after
// the period's tick time) counts as that later time.
//
// It joins the CiA 402 master, the supervisor, the command session (what the
// supervising computer says), the motion (the float workspace controller and
// what it is doing) and the telemetry. It validates its image (configuration,
// gain table, MPR seed) at start and refuses to move on any error. Commands
// outside the workspace or the limits are rejected with a reason in
// CommandAck, never clamped. Every fault ends in a controlled stop: CiA 402
// quick stop and zero velocity for all six drives, latched until reset.
// No heap, no exceptions.
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/command_session.hpp"
#include "firmware/config_block.hpp"
#include "firmware/drive_master.hpp"
#include "firmware/firmware_config.hpp"
#include "firmware/motion.hpp"
#include "firmware/protocol/protocol.hpp"
#include "firmware/supervisor.hpp"
#include "firmware/telemetry.hpp"
#include "hal/can_bus.hpp"
#include "hal/clock.hpp"
#include "hal/log_sink.hpp"
#include "hal/watchdog.hpp"
#include "platform/gain_table.hpp"
#include "platform/mpr_seed.hpp"

namespace sixdof {

/// What one firmware image carries: its configuration and the two generated tables.
struct AppImage {
  FirmwareConfig config;
  /// A port that reads the configuration from a flashed block (parse_config_block) says here how that
  /// went; on an error `config` is not the platform's and the App refuses to run (ConfigInvalid).
  /// None for a configuration that is compiled in or read by the host tools.
  ConfigBlockError config_block = ConfigBlockError::None;
  const uint8_t* gain_table = nullptr;
  size_t gain_table_bytes = 0;
  MprTable mpr{0, nullptr, nullptr, nullptr};
};

/// Why start() refused the image (the supervisor then stays in Fault, no reset helps).
enum class BootError : uint8_t {
  None,
  ConfigInvalid,     ///< the configuration block was refused or validate(config) failed: config_block_error(),
                     ///< config_error() say how
  GainTableInvalid,  ///< parse_gain_table failed: gain_table_error() says how
  GainTablePeriod,   ///< the table was computed for another control period than config.ts
  MprTableInvalid,   ///< missing, or a degree beyond the seed's capacity
};
const char* to_string(BootError e);

/// The drive master's configuration the App derives from the firmware configuration.
DriveMasterConfig drive_master_config(const FirmwareConfig& c);

class App {
 public:
  App(hal::CanBus& bus, const AppImage& image, const hal::Clock* clock = nullptr, hal::Watchdog* watchdog = nullptr,
      hal::LogSink* log = nullptr);
  App(const App&) = delete;
  App& operator=(const App&) = delete;
  ~App() = default;

  /// Sets the bus's acceptance filters, validates the image and starts the drive bring-up (or latches
  /// the boot fault).
  void start(uint64_t now_us);
  /// Every received frame: E-stop first, commands (answered by CommandAck), the rest to the drive master.
  void poll(uint64_t now_us);
  /// One control cycle (DESIGN §3).
  void tick(uint64_t now_us);
  /// The port is going away (SIGTERM on Linux): an E-stop (every drive quick stop, zero velocity) and
  /// one last cycle that sends it to the drives and the Status that says so. The platform never keeps
  /// its last set-point after the controller has gone.
  void shut_down(uint64_t now_us);

  const Supervisor& supervisor() const { return supervisor_; }
  const DriveMaster& master() const { return master_; }
  const Motion& motion() const { return motion_; }
  BootError boot_error() const { return boot_error_; }
  FirmwareConfigError config_error() const { return config_error_; }
  ConfigBlockError config_block_error() const { return image_.config_block; }
  GainTableError gain_table_error() const { return gain_error_; }
  /// The axis record (0..5: x, y, z, roll, pitch, yaw) the gain table was refused for, −1 for the table's
  /// own errors (size, header, CRC) or none; the boot log line names it ("gain_table.roll: …").
  int gain_table_axis() const { return gain_axis_; }
  ControllerKind controller() const { return motion_.controller(); }
  bool streaming() const { return motion_.streaming(); }
  bool in_position() const { return motion_.in_position(); }
  bool supervisor_heartbeat_ok() const;
  const CycleResult<float>& last_cycle() const { return motion_.last_cycle(); }
  const Trajectory<float>& trajectory() const { return motion_.trajectory(); }
  CycleStatistics stats() const;
  protocol::FaultCode fault_code() const { return sixdof::fault_code(supervisor_, master_); }
  uint8_t fault_node() const;

 private:
  // app.cpp, the cycle and the commands
  bool check_image();
  /// Only what the App reads reaches it: the supervisor's messages and the drives' frames.
  void set_receive_filters();
  void follow_drive_master(uint64_t now);
  void supervise_heartbeat(uint64_t now);
  void act(const Command& c, uint64_t now);
  protocol::AckReason on_mode(const protocol::ModeCommand& m, uint64_t now);
  protocol::AckReason on_move(const protocol::MoveExecute& m, uint64_t now);
  /// What on_move checks before the motion does: the state, the supervisor, the move id, the latched target.
  protocol::AckReason move_preconditions(const protocol::MoveExecute& m, Vector6<float>* target) const;
  void on_check(const protocol::MoveExecute& m, uint64_t now);
  void on_jog(uint32_t id, const protocol::JogCommand& j, uint64_t now);
  /// Nothing moves (frames and soft limits may change).
  bool at_rest() const;
  void report(protocol::QueryItem item);
  protocol::AckReason on_stream(const Vector6<float>& setpoint, uint64_t now);
  Refusal stop_motion(Reason reason, uint64_t now);
  void estop(uint64_t now);
  protocol::Status status() const;
  uint64_t monotonic(uint64_t now) { return now_us_ = now > now_us_ ? now : now_us_; }
  void end_cycle(uint64_t now, uint64_t started);
  void log_transitions();

  AppImage image_;
  MeteredBus bus_;
  const hal::Clock* clock_;
  hal::Watchdog* watchdog_;
  hal::LogSink* log_;
  DriveMaster master_;
  Supervisor supervisor_;
  CommandSession session_;
  Motion motion_;
  Telemetry telemetry_;
  uint32_t logged_transitions_ = 0;
  BootError boot_error_ = BootError::None;
  FirmwareConfigError config_error_ = FirmwareConfigError::None;
  GainTableError gain_error_ = GainTableError::None;
  int8_t gain_axis_ = -1;
  bool moved_ = false;  ///< a move was executed since start: the next id must be ahead of last_move_id_
  uint8_t last_move_id_ = 0;
  uint8_t last_jog_counter_ = 0;

  // Cycle bookkeeping.
  CycleStatistics timing_;  ///< cycles, overruns, period and compute times (the rest comes from the parts)
  uint64_t ts_us_ = 4000;
  uint64_t now_us_ = 0;           ///< the latest time seen by poll() or tick()
  uint64_t poll_compute_us_ = 0;  ///< poll()'s share of this cycle's compute time
  uint64_t last_tick_us_ = 0;
  uint64_t last_recover_us_ = 0;
};

}  // namespace sixdof
