// The controller application: everything the firmware runs, behind the HAL.
//
// The port constructs one App (statically) with its CAN bus, a clock and a
// watchdog, calls start() once, and then, every control period ts:
//     app.poll(now);   // drain received frames: commands, drive feedback
//     app.tick(now);   // one control cycle (app.cpp, top to bottom)
// poll() may also run more often (say, from a receive interrupt's deferred
// handler); tick() must run once per period, right after a poll(). Times are
// one monotonic clock; a time earlier than one already seen (a poll stamped
// after the period's tick time) counts as that later time.
//
// It owns the CiA 402 master, the supervisor, the workspace controller (float),
// the protocol (firmware/protocol) and the cycle statistics. It validates its
// image (configuration, gain table, MPR seed) at start and refuses to move on
// any error. Commands outside the workspace or the limits are rejected with a
// reason in CommandAck, never clamped. Every fault ends in a controlled stop:
// CiA 402 quick stop and zero velocity for all six drives, latched until reset.
// No heap, no exceptions.
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/drive_master.hpp"
#include "firmware/firmware_config.hpp"
#include "firmware/protocol/protocol.hpp"
#include "firmware/supervisor.hpp"
#include "hal/can_bus.hpp"
#include "hal/clock.hpp"
#include "hal/log_sink.hpp"
#include "hal/watchdog.hpp"
#include "platform/gain_table.hpp"
#include "platform/mpr_seed.hpp"
#include "platform/workspace_controller.hpp"

namespace sixdof {

/// What one firmware image carries: its configuration and the two generated tables.
struct AppImage {
  FirmwareConfig config;
  const uint8_t* gain_table = nullptr;
  size_t gain_table_bytes = 0;
  MprTable mpr{0, nullptr, nullptr, nullptr};
};

/// Why start() refused the image (the supervisor then stays in Fault, no reset helps).
enum class BootError : uint8_t {
  None,
  ConfigInvalid,     ///< validate(config) failed: config_error() says how
  GainTableInvalid,  ///< parse_gain_table failed: gain_table_error() says how
  GainTablePeriod,   ///< the table was computed for another control period than config.ts
  MprTableInvalid,   ///< missing, or a degree beyond the seed's capacity
};
const char* to_string(BootError e);

/// Tolerances of "in position" (end of a move, of homing) and "at rest" (end of a stop).
struct MotionTolerances {
  float position = 1e-3f;         ///< m
  float angle = 3.5e-3f;          ///< rad (0.2°)
  float velocity = 5e-3f;         ///< m/s
  float rate = 0.02f;             ///< rad/s
  float settle_s = 2.0f;          ///< after the planned end: a move ends anyway (not in position), homing fails
  float stream_timeout_s = 0.1f;  ///< a stream whose set-points stop arriving this long is stopped
};

/// Moves, and homing are planned within these fractions of the [motion] limits,
/// which are the controller's command limits: eq. 15 raises Vr by U·ts/2 per period, so following a
/// planned acceleration a takes U = 2a, and the feedback needs room on top of that.
constexpr float kPlanVelocityFraction = 0.8f;
constexpr float kPlanAccelerationFraction = 0.25f;  ///< also of the jerk limit
/// The planning limits of a move: the fractions above × the MoveExecute scales × the [motion] limits.
std::array<AxisLimits<float>, kAxes> planning_limits(const FirmwareConfig& c, float velocity_scale,
                                                     float acceleration_scale, float jerk_scale);

struct CycleStatistics {
  uint32_t cycles = 0;
  uint32_t overruns = 0;    ///< compute time above ts, or a period more than 1.5 ts
  uint32_t period_us = 0;   ///< of the last cycle (time since the previous tick)
  uint32_t compute_us = 0;  ///< of the last cycle, by the clock (0 without one)
  uint32_t max_compute_us = 0;
  uint8_t fk_iterations = 0;      ///< of the last control period
  uint32_t fk_cold_starts = 0;    ///< periods that needed the MPR seed
  uint32_t commands = 0;          ///< command frames received (heartbeats excluded)
  uint32_t rejected = 0;          ///< of them, rejected
  uint32_t telemetry_errors = 0;  ///< frames that could not be encoded or sent
  float bus_load = 0;             ///< measured over the last telemetry window, 0..1
};

/// The drive master's configuration the App derives from the firmware configuration.
DriveMasterConfig drive_master_config(const FirmwareConfig& c);
/// The controller settings the App runs with: the configuration's period, command limits and PI
/// gains, the table's MPC rows, the paper's velocity law (eq. 15), MPC selected.
ControllerSettings<float> controller_settings(const FirmwareConfig& c, const GainTable& table);

class App {
 public:
  App(hal::CanBus& bus, const AppImage& image, const hal::Clock* clock = nullptr, hal::Watchdog* watchdog = nullptr,
      hal::LogSink* log = nullptr);
  App(const App&) = delete;
  App& operator=(const App&) = delete;

  /// Validates the image and starts the drive bring-up (or latches the boot fault).
  void start(uint64_t now_us);
  /// Every received frame: E-stop first, commands (answered by CommandAck), the rest to the drive master.
  void poll(uint64_t now_us);
  /// One control cycle (DESIGN §3).
  void tick(uint64_t now_us);

  const Supervisor& supervisor() const { return supervisor_; }
  const DriveMaster& master() const { return master_; }
  BootError boot_error() const { return boot_error_; }
  FirmwareConfigError config_error() const { return config_error_; }
  GainTableError gain_table_error() const { return gain_error_; }
  ControllerKind controller() const { return settings_.kind; }
  bool streaming() const { return streaming_; }
  bool in_position() const { return in_position_; }
  bool supervisor_heartbeat_ok() const;
  const CycleResult<float>& last_cycle() const { return cycle_; }
  const CycleStatistics& stats() const { return stats_; }
  protocol::FaultCode fault_code() const;
  uint8_t fault_node() const;
  const Trajectory<float>& trajectory() const { return controller_.trajectory(); }

 private:
  /// The port's bus with the bits of every frame counted, for the measured bus load.
  class MeteredBus final : public hal::CanBus {
   public:
    explicit MeteredBus(hal::CanBus& inner) : inner_(inner) {}
    hal::CanResult send(const hal::CanFrame& f) override;
    hal::CanResult receive(hal::CanFrame* f) override;
    hal::CanBusState state() const override { return inner_.state(); }
    hal::CanErrorCounters error_counters() const override { return inner_.error_counters(); }
    hal::CanResult set_filters(const hal::CanFilter* f, size_t n) override { return inner_.set_filters(f, n); }
    hal::CanResult recover() override { return inner_.recover(); }
    uint32_t take_bits();  ///< since the last call

   private:
    hal::CanBus& inner_;
    uint32_t bits_ = 0;
  };

  // app.cpp: the cycle
  bool check_image();
  void follow_drive_master(uint64_t now);
  void supervise_heartbeat(uint64_t now);
  void control(uint64_t now);
  void start_homing(const Vector6<float>& lengths, uint64_t now);
  void track_progress(uint64_t now);
  uint64_t monotonic(uint64_t now) { return now_us_ = now > now_us_ ? now : now_us_; }
  void begin_motion(uint64_t now) { motion_start_us_ = now; }
  float motion_time(uint64_t now) const { return float(double(now - motion_start_us_) * 1e-6); }
  void forget_halves();  ///< target and stream halves: a command uses them once
  void end_cycle(uint64_t now, uint64_t started);
  void log_transitions();
  // app_commands.cpp: the protocol's commands
  void on_command(const hal::CanFrame& f, protocol::MessageKind kind, uint64_t now);
  protocol::AckReason on_mode(const protocol::ModeCommand& m, uint64_t now);
  protocol::AckReason on_move(const protocol::MoveExecute& m, uint64_t now);
  protocol::AckReason on_stream(uint64_t now);
  /// Workspace box (unless `box` is false: homing starts wherever the platform is), reachability,
  /// conditioning.
  protocol::AckReason check_pose(const Vector6<float>& pose, bool box = true) const;
  protocol::AckReason check_path(const Trajectory<float>& path, bool box = true) const;
  Refusal stop_motion(Reason reason, uint64_t now);
  void estop(uint64_t now);
  void acknowledge(uint32_t id, protocol::AckReason reason, uint8_t tag);
  // app_telemetry.cpp
  void send_telemetry(uint64_t now);
  void send(const hal::CanFrame& f);
  protocol::ControllerState controller_state() const;

  AppImage image_;
  MeteredBus bus_;
  const hal::Clock* clock_;
  hal::Watchdog* watchdog_;
  hal::LogSink* log_;
  DriveMaster master_;
  Supervisor supervisor_;
  uint32_t logged_transitions_ = 0;
  BootError boot_error_ = BootError::None;
  FirmwareConfigError config_error_ = FirmwareConfigError::None;
  GainTableError gain_error_ = GainTableError::None;

  // The controller.
  Geometry<float> geometry_;
  MprSeed<float> seed_;
  ControllerSettings<float> settings_;
  WorkspaceController<float> controller_;
  CycleResult<float> cycle_;
  Vector6<float> target_ = Vector6<float>::Zero();  ///< where the current motion ends
  uint64_t motion_start_us_ = 0;  ///< the controller's clock is seconds since this (float stays exact)
  bool homing_started_ = false;
  bool in_position_ = false;
  uint8_t move_id_ = 0;
  int rest_cycles_ = 0;

  // The supervising computer.
  bool heartbeat_seen_ = false;
  uint64_t last_heartbeat_us_ = 0;
  protocol::MoveTargetPosition target_position_;
  protocol::MoveTargetOrientation target_orientation_;
  bool have_target_position_ = false, have_target_orientation_ = false;
  protocol::StreamSetpointPosition stream_position_;
  protocol::StreamSetpointOrientation stream_orientation_;
  bool have_stream_position_ = false, have_stream_orientation_ = false;
  bool streaming_ = false;
  uint64_t last_setpoint_us_ = 0;
  bool setpoint_since_tick_ = false;  ///< a second set-point in one period may not add a second step

  // Cycle bookkeeping and telemetry.
  CycleStatistics stats_;
  uint64_t ts_us_ = 4000;
  uint64_t now_us_ = 0;           ///< the latest time seen by poll() or tick()
  uint64_t poll_compute_us_ = 0;  ///< poll()'s share of this cycle's compute time
  uint64_t last_tick_us_ = 0;
  uint64_t last_recover_us_ = 0;
  uint64_t telemetry_window_start_us_ = 0;
  uint8_t status_counter_ = 0;
  protocol::ControllerState sent_state_ = protocol::ControllerState::Boot;
  protocol::FaultCode sent_fault_ = protocol::FaultCode::None;
};

}  // namespace sixdof
