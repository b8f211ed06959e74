// The platform's motion: the workspace controller (float) and what it is doing
// — homing, holding, a planned move (re-targeted in motion by a new one), a
// stream of set-points, a jog, a braking stop — with the target, the
// in-position verdict and the controller's clock. The App calls control() once
// per period and hands it the accepted commands; every command is checked here
// against the soft limits, the workspace and the legs (never clamped) and
// refused with the reason the CommandAck carries.
//
// Coordinates: every pose a command gives or telemetry reports is the
// operator's (platform/operator_frames.hpp): the tool frame in the work frame,
// rotations about the pivot. Plans are made in those coordinates and the
// controller maps its reference to the platform's each cycle; with the default
// frames (identity, pivot at the platform origin) the two are the same.
// No heap, no exceptions.
#pragma once

#include <cstdint>

#include "firmware/drive_master.hpp"
#include "firmware/firmware_config.hpp"
#include "firmware/protocol/protocol.hpp"
#include "firmware/supervisor.hpp"
#include "platform/gain_table.hpp"
#include "platform/mpr_seed.hpp"
#include "platform/workspace_controller.hpp"

namespace sixdof {

/// "In position", the end of a move, is every axis held on target (the controller's HoldWindow: a few µm
/// and µrad). These are the looser tolerances of the end of homing (near home) and of "at rest" (the end
/// of a stop).
struct MotionTolerances {
  float position = 1e-3f;               ///< m
  float angle = 3.5e-3f;                ///< rad (0.2°)
  float velocity = 5e-3f;               ///< m/s
  float rate = 0.02f;                   ///< rad/s
  uint32_t settle_us = 2000000;         ///< after the planned end: a move ends anyway (not in position), homing fails
  uint32_t stream_timeout_us = 100000;  ///< a stream whose set-points stop arriving this long is stopped
  uint32_t jog_deadman_us = 200000;     ///< a jog without a fresh JogCommand this long brakes to rest
};

/// Where a pose or a path fails the checks: the CommandAck reason, the limit, the axis or leg, and how far
/// along the path (by time, 0 the start, 1 the target).
struct PoseCheck {
  protocol::AckReason reason = protocol::AckReason::None;
  protocol::LimitKind limit = protocol::LimitKind::None;
  uint8_t index = 0;
  float fraction = 0;
};

/// Moves, and homing are planned within these fractions of the [motion] limits,
/// which are the controller's command limits: eq. 15 raises Vr by U·ts/2 per period, so following a
/// planned acceleration a takes U = 2a, and the feedback needs room on top of that.
constexpr float kPlanVelocityFraction = 0.8f;
constexpr float kPlanAccelerationFraction = 0.25f;  ///< also of the jerk limit
/// The planning limits of a move: the fractions above × the MoveExecute scales × the [motion] limits.
std::array<AxisLimits<float>, kAxes> planning_limits(const FirmwareConfig& c, float velocity_scale,
                                                     float acceleration_scale, float jerk_scale);

/// The controller settings the App runs with: the configuration's period, command limits and PI
/// gains, the table's MPC rows, the paper's velocity law (eq. 15), MPC selected.
ControllerSettings<float> controller_settings(const FirmwareConfig& c, const GainTable& table);

class Motion {
 public:
  /// At boot, after the image was validated: the geometry, the seed and the settings. False when the
  /// MPR table cannot be loaded (its degree is beyond the seed's capacity).
  bool load(const FirmwareConfig& config, const GainTable& table, const MprTable& mpr);

  /// One control period (DESIGN §3 steps 2–8): the drives' feedback in, the leg set-points out; homing
  /// starts, moves end, stops come to rest, and a failed FK or a singular pose latches a fault. True
  /// when it stopped a stream whose set-points stopped arriving (the App forgets command halves then,
  /// as after any stop).
  bool control(uint64_t now, DriveMaster& master, Supervisor& supervisor);
  /// The period is over: a stream's next set-point may take another step.
  void end_period() { setpoint_since_tick_ = false; }

  // Commands, already checked against the supervisor's state by the App.
  /// A move to `target`; while a move runs (Running, not a stream or a jog) it re-targets it: the new plan
  /// starts from the reference's position, velocity and acceleration (jerk-limited whatever the profile).
  protocol::AckReason move(const Vector6<float>& target, const protocol::MoveExecute& m, uint64_t now,
                           Supervisor& supervisor);
  /// What move() would answer now, and where the path fails; nothing changes.
  PoseCheck check(const Vector6<float>& target, const protocol::MoveExecute& m, uint64_t now,
                  const Supervisor& supervisor) const;
  protocol::AckReason stream(const Vector6<float>& setpoint, uint64_t now, Supervisor& supervisor);
  /// A jog command: velocities as fractions of the planning limits, in the work or the tool frame's axes.
  /// Starts a jog from Idle, or renews the running one (its deadman).
  protocol::AckReason jog(const protocol::JogCommand& j, uint64_t now, Supervisor& supervisor);
  /// A frame's position or orientation (refused unless `idle`: nothing moves); the held pose stays where
  /// it is and is re-expressed, the soft limits return to the workspace's bounds.
  protocol::AckReason set_frame(protocol::FrameId frame, bool orientation, const Vector3<float>& value, bool idle,
                                uint64_t now);
  /// One axis's soft limits (refused unless `idle`, beyond the workspace's bounds, or with the held pose
  /// outside them).
  protocol::AckReason set_soft_limits(int axis, float lower, float upper, bool idle);
  /// Stop: a running motion brakes onto the pose it can stop at; Refusal as the supervisor's.
  Refusal stop(Reason reason, uint64_t now, Supervisor& supervisor);
  /// MPC or PI; in Idle the platform keeps holding the same pose with a fresh PI integrator.
  void select(ControllerKind kind, bool idle, uint64_t now);
  /// The drives are (re)started: homing again, no stream.
  void restart() {
    homing_started_ = false;
    streaming_ = jogging_ = false;
  }
  /// An E-stop: no stream or jog continues.
  void end_stream() { streaming_ = jogging_ = false; }

  ControllerKind controller() const { return settings_.kind; }
  bool streaming() const { return streaming_; }
  bool jogging() const { return jogging_; }
  const OperatorFrames<float>& frames() const { return frames_; }
  const Vector6<float>& soft_lower() const { return soft_lower_; }
  const Vector6<float>& soft_upper() const { return soft_upper_; }
  /// The measured and the reference pose of the last cycle in the operator's coordinates.
  Vector6<float> operator_pose() const { return frames_.to_operator(cycle_.pose); }
  Vector6<float> operator_reference() const;
  /// A move ended (in position, settled out, stopped or re-targeted) since the last call: its result.
  bool take_move_result(protocol::MoveResult* out);
  bool in_position() const { return in_position_; }
  const CycleResult<float>& last_cycle() const { return cycle_; }
  const Trajectory<float>& trajectory() const { return controller_.trajectory(); }
  const WorkspaceController<float>& workspace_controller() const { return controller_; }
  uint32_t fk_cold_starts() const { return fk_cold_starts_; }
  /// The controller's clock at `now`: seconds since the current motion (move, hold, stream step) began.
  float time(uint64_t now) const;

 private:
  void start_homing(const Vector6<float>& lengths, uint64_t now, Supervisor& supervisor);
  bool track_progress(uint64_t now, Supervisor& supervisor);  ///< true: a stream timed out
  void jog_step(uint64_t now, Supervisor& supervisor);
  /// The plan move() would follow to `target` (from the held pose, or re-targeting the running move).
  PoseCheck plan_move(const Vector6<float>& target, const protocol::MoveExecute& m, uint64_t now,
                      SupervisorState state, Trajectory<float>* path) const;
  bool move_running(SupervisorState s) const { return s == SupervisorState::Running && !streaming_ && !jogging_; }
  /// The workspace box and the soft limits (unless `box` is false: homing starts wherever the platform is;
  /// `soft` false: a stop's pose), then the legs' limits and the conditioning, of an operator pose.
  PoseCheck check_pose(const Vector6<float>& pose, bool box = true, bool soft = true) const;
  PoseCheck check_path(const Trajectory<float>& path, bool box = true) const;
  /// The operator-coordinate bounds of the workspace box (the soft limits' widest), after a frame change.
  void update_bounds();
  void end_move(protocol::MoveOutcome outcome);
  void begin(uint64_t now) { start_us_ = now; }

  const FirmwareConfig* config_ = nullptr;
  uint64_t ts_us_ = 4000;
  Geometry<float> geometry_;
  MprSeed<float> seed_;
  ControllerSettings<float> settings_;
  WorkspaceController<float> controller_;
  CycleResult<float> cycle_;
  OperatorFrames<float> frames_;
  Vector6<float> bounds_lower_ = Vector6<float>::Zero(), bounds_upper_ = Vector6<float>::Zero();
  Vector6<float> soft_lower_ = Vector6<float>::Zero(), soft_upper_ = Vector6<float>::Zero();
  Trajectory<float> plan_;  ///< a scratch plan (a member: too large for an MCU's stack frame)
  Vector6<float> target_ = Vector6<float>::Zero();  ///< where the current motion ends (operator coordinates)
  float cycle_time_ = 0;                            ///< the controller's clock at the last cycle
  // The move being executed and its result, once it ended.
  bool move_active_ = false;
  uint8_t move_id_ = 0;
  protocol::MoveResult result_;
  bool result_pending_ = false;
  // A jog: the velocity commanded (fractions, in `jog_frame_`'s axes), the one being followed (m/s, rad/s,
  // ramped), the set-point it moves, the last renewal.
  bool jogging_ = false;
  protocol::JogCommand jog_;
  Vector6<float> jog_velocity_ = Vector6<float>::Zero();
  uint64_t last_jog_us_ = 0;
  uint64_t start_us_ = 0;  ///< the controller's clock is seconds since this (float stays exact)
  bool homing_started_ = false;
  bool in_position_ = false;
  bool streaming_ = false;
  int rest_cycles_ = 0;
  uint64_t last_setpoint_us_ = 0;
  bool setpoint_since_tick_ = false;  ///< a second set-point in one period may not add a second step
  uint32_t fk_cold_starts_ = 0;
};

}  // namespace sixdof
