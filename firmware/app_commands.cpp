// The App's side of the command protocol (firmware/protocol/sixdof.dbc): what
// each command does, when it is refused and why. Every ModeCommand,
// MoveTarget* and MoveExecute is answered by a CommandAck (tag = its counter or
// move id); a StreamSetpoint pair is answered only when refused (tag = its
// sequence), so a 250 Hz stream does not double the traffic; heartbeats and
// E-stops are not answered. A refused command changes nothing.
#include <cmath>

#include "firmware/app.hpp"

namespace sixdof {

using protocol::AckReason;
using protocol::MessageKind;

namespace {

/// Frames handled per poll() at most, so a flooded bus cannot starve the cycle.
constexpr int kMaxFramesPerPoll = 256;
/// Poses checked along a planned path (besides its end).
constexpr int kPathSamples = 32;

AckReason refusal_reason(Refusal r) { return r == Refusal::None ? AckReason::None : AckReason::WrongState; }

}  // namespace

std::array<AxisLimits<float>, kAxes> planning_limits(const FirmwareConfig& c, float velocity_scale,
                                                     float acceleration_scale, float jerk_scale) {
  std::array<AxisLimits<float>, kAxes> l;
  for (int i = 0; i < kAxes; ++i) {
    l[size_t(i)] = {kPlanVelocityFraction * velocity_scale * float(c.max_velocity[i]),
                    kPlanAccelerationFraction * acceleration_scale * float(c.max_acceleration[i]),
                    kPlanAccelerationFraction * jerk_scale * float(c.max_jerk[i])};
  }
  return l;
}

namespace {}  // namespace

void App::poll(uint64_t now) {
  const uint64_t started = clock_ != nullptr ? clock_->now_us() : 0;
  now = monotonic(now);
  hal::CanFrame f;
  for (int n = 0; n < kMaxFramesPerPoll && bus_.receive(&f) == hal::CanResult::Ok; ++n) {
    if (protocol::is_estop(f)) {  // acted on whether or not it decodes
      estop(now);
      continue;
    }
    const MessageKind kind = protocol::classify(f);
    if (kind == MessageKind::None) {
      master_.on_frame(f, now);  // CANopen traffic of the drives (the master ignores anything else)
    } else {
      on_command(f, kind, now);
    }
  }
  if (clock_ != nullptr) poll_compute_us_ += clock_->now_us() - started;  // counts in the cycle's compute time
}

void App::forget_halves() {
  have_target_position_ = have_target_orientation_ = false;
  have_stream_position_ = have_stream_orientation_ = false;
}

void App::on_command(const hal::CanFrame& f, MessageKind kind, uint64_t now) {
  using protocol::Result;
  if (kind == MessageKind::SupervisorHeartbeat) {
    protocol::SupervisorHeartbeat m;
    if (protocol::decode(f, &m) == Result::Ok) {
      heartbeat_seen_ = true;
      last_heartbeat_us_ = now;
    }
    return;
  }
  switch (kind) {
    case MessageKind::ModeCommand: {
      protocol::ModeCommand m;
      ++stats_.commands;
      if (protocol::decode(f, &m) != Result::Ok) return acknowledge(f.id, AckReason::Malformed, 0);
      return acknowledge(f.id, on_mode(m, now), m.counter);
    }
    case MessageKind::MoveTargetPosition: {
      ++stats_.commands;
      have_target_position_ = protocol::decode(f, &target_position_) == Result::Ok;  // a bad frame voids the half
      if (!have_target_position_) return acknowledge(f.id, AckReason::Malformed, 0);
      return acknowledge(f.id, AckReason::None, target_position_.move_id);
    }
    case MessageKind::MoveTargetOrientation: {
      ++stats_.commands;
      have_target_orientation_ = protocol::decode(f, &target_orientation_) == Result::Ok;
      if (!have_target_orientation_) return acknowledge(f.id, AckReason::Malformed, 0);
      return acknowledge(f.id, AckReason::None, target_orientation_.move_id);
    }
    case MessageKind::MoveExecute: {
      protocol::MoveExecute m;
      ++stats_.commands;
      if (protocol::decode(f, &m) != Result::Ok) return acknowledge(f.id, AckReason::Malformed, 0);
      return acknowledge(f.id, on_move(m, now), m.move_id);
    }
    case MessageKind::StreamSetpointPosition:
    case MessageKind::StreamSetpointOrientation: {
      ++stats_.commands;
      const bool position = kind == MessageKind::StreamSetpointPosition;
      const Result r = position ? protocol::decode(f, &stream_position_) : protocol::decode(f, &stream_orientation_);
      (position ? have_stream_position_ : have_stream_orientation_) = r == Result::Ok;
      if (r != Result::Ok) return acknowledge(f.id, AckReason::Malformed, 0);
      // The pair is complete when both halves carry the same sequence; it is used once.
      if (!have_stream_position_ || !have_stream_orientation_ ||
          stream_position_.sequence != stream_orientation_.sequence)
        return;
      have_stream_position_ = have_stream_orientation_ = false;
      const AckReason reason = on_stream(now);
      if (reason != AckReason::None) acknowledge(f.id, reason, stream_position_.sequence);
      return;
    }
    default:
      return;  // another node's telemetry or acknowledgement
  }
}

AckReason App::on_mode(const protocol::ModeCommand& m, uint64_t now) {
  using protocol::ModeCommandCode;
  const SupervisorState s = supervisor_.state();
  switch (m.command) {
    case ModeCommandCode::Arm:
      if (!supervisor_heartbeat_ok()) return AckReason::WrongState;  // not without a live supervisor
      return refusal_reason(supervisor_.arm(now));
    case ModeCommandCode::Disarm:
      return refusal_reason(supervisor_.disarm(now));
    case ModeCommandCode::ResetFault:
      if (supervisor_.reset(now) != Refusal::None) return AckReason::WrongState;
      master_.reset(now);  // bring-up from boot-up, then homing again
      homing_started_ = false;
      streaming_ = false;
      forget_halves();
      return AckReason::None;
    case ModeCommandCode::SelectMpc:
    case ModeCommandCode::SelectPi: {
      if (s == SupervisorState::Homing || s == SupervisorState::Running || s == SupervisorState::Stopping)
        return AckReason::Busy;
      settings_.kind = m.command == ModeCommandCode::SelectMpc ? ControllerKind::Mpc : ControllerKind::Pi;
      if (s == SupervisorState::Idle) {  // a fresh PI integrator, still holding the same pose
        controller_.reset(geometry_, &seed_, controller_.pose());
        controller_.hold(target_);
        begin_motion(now);
      }
      return AckReason::None;
    }
    case ModeCommandCode::Stop:
      return refusal_reason(stop_motion(Reason::StopCommanded, now));
  }
  return AckReason::UnknownCommand;
}

AckReason App::on_move(const protocol::MoveExecute& m, uint64_t now) {
  const SupervisorState s = supervisor_.state();
  if (s == SupervisorState::Running || s == SupervisorState::Stopping) return AckReason::Busy;
  if (s != SupervisorState::Idle || !supervisor_.armed() || !supervisor_heartbeat_ok()) return AckReason::WrongState;
  if (!have_target_position_ || !have_target_orientation_ || target_position_.move_id != m.move_id ||
      target_orientation_.move_id != m.move_id)
    return AckReason::MoveIdMismatch;
  Vector6<float> target;
  target << target_position_.x, target_position_.y, target_position_.z, target_orientation_.roll,
      target_orientation_.pitch, target_orientation_.yaw;
  AckReason reason = check_pose(target);
  if (reason != AckReason::None) return reason;
  // The decoder has checked the scales to (0, 1]: a fraction of the configured limits, never more.
  const auto limits = planning_limits(image_.config, m.velocity_scale, m.acceleration_scale, m.jerk_scale);
  Trajectory<float> path;
  const ProfileShape shape =
      m.profile == protocol::MotionProfile::SCurve ? ProfileShape::SCurve : ProfileShape::Trapezoidal;
  if (path.plan(target_, target, limits, shape) != PlanError::None) return AckReason::LimitExceeded;
  reason = check_path(path);
  if (reason != AckReason::None) return reason;
  if (supervisor_.start_move(now) != Refusal::None) return AckReason::WrongState;
  controller_.follow(path, 0.0f);
  target_ = target;
  move_id_ = m.move_id;
  streaming_ = false;
  in_position_ = false;
  have_target_position_ = have_target_orientation_ = false;  // a target is executed once
  begin_motion(now);
  return AckReason::None;
}

AckReason App::on_stream(uint64_t now) {
  const SupervisorState s = supervisor_.state();
  if ((s == SupervisorState::Running && !streaming_) || s == SupervisorState::Stopping) return AckReason::Busy;
  if ((s != SupervisorState::Idle && s != SupervisorState::Running) || !supervisor_.armed() ||
      !supervisor_heartbeat_ok())
    return AckReason::WrongState;
  Vector6<float> setpoint;
  setpoint << stream_position_.x, stream_position_.y, stream_position_.z, stream_orientation_.roll,
      stream_orientation_.pitch, stream_orientation_.yaw;
  const AckReason reason = check_pose(setpoint);
  if (reason != AckReason::None) return reason;
  // Each step must be one the axis speed limits allow in the time since the previous set-point
  // (at most 0.1 s; at least one period for the first set-point of a period, so a stream at the
  // control rate may jitter, but a burst within one period adds no second step); the first step is
  // taken from the held pose in one period.
  const FirmwareConfig& c = image_.config;
  double dt = c.ts;
  if (streaming_) {
    dt = double(now - last_setpoint_us_) * 1e-6;
    if (!setpoint_since_tick_ && dt < c.ts) dt = c.ts;
    if (dt > 0.1) dt = 0.1;
  }
  for (int i = 0; i < kAxes; ++i) {
    const double step = std::fabs(double(setpoint(i)) - double(target_(i)));
    if (step > c.max_velocity[i] * dt * 1.001 + 1e-5) return AckReason::LimitExceeded;  // 1e-5: the wire's step
  }
  if (!streaming_) {
    if (supervisor_.start_move(now) != Refusal::None) return AckReason::WrongState;
    streaming_ = true;
  }
  controller_.hold(setpoint);
  target_ = setpoint;
  last_setpoint_us_ = now;
  setpoint_since_tick_ = true;
  begin_motion(now);
  return AckReason::None;
}

AckReason App::check_pose(const Vector6<float>& pose, bool box) const {
  const FirmwareConfig& c = image_.config;
  for (int i = 0; box && i < kAxes; ++i) {
    if (!(std::fabs(double(pose(i)) - c.home[i]) <= c.workspace_half_range[i] + 1e-6)) return AckReason::OutOfWorkspace;
  }
  if (!inverse_kinematics(geometry_, pose).reachable()) return AckReason::OutOfWorkspace;
  if (checked_jacobian(geometry_, pose).status != JacobianStatus::Ok) return AckReason::NearSingularity;
  return AckReason::None;
}

AckReason App::check_path(const Trajectory<float>& path, bool box) const {
  for (int k = 1; k <= kPathSamples; ++k) {
    const AckReason r = check_pose(path.at(path.duration() * float(k) / float(kPathSamples)).position, box);
    if (r != AckReason::None) return r;
  }
  return AckReason::None;
}

Refusal App::stop_motion(Reason reason, uint64_t now) {
  const bool running = supervisor_.state() == SupervisorState::Running;
  const Refusal r = supervisor_.stop(now, reason);
  if (!running || r != Refusal::None) return r;
  // Hold the pose the platform brakes to: p + v|v| / (2 a) with a the planning deceleration
  // (kPlanAccelerationFraction of the limit, as a planned move brakes), kept inside the workspace box.
  const FirmwareConfig& c = image_.config;
  Vector6<float> stop = cycle_.pose;
  for (int i = 0; i < kAxes; ++i) {
    const float v = cycle_.pose_rate(i);
    const float lo = float(c.home[i] - c.workspace_half_range[i]), hi = float(c.home[i] + c.workspace_half_range[i]);
    stop(i) += v * std::fabs(v) / (2.0f * kPlanAccelerationFraction * float(c.max_acceleration[i]));
    stop(i) = stop(i) < lo ? lo : (stop(i) > hi ? hi : stop(i));
  }
  if (check_pose(stop) != AckReason::None) stop = cycle_.pose;
  controller_.hold(stop);
  target_ = stop;
  streaming_ = false;
  forget_halves();
  rest_cycles_ = 0;
  begin_motion(now);
  return r;
}

void App::estop(uint64_t now) {
  supervisor_.estop(now);
  master_.halt();  // at once, not at the next tick
  streaming_ = false;
  forget_halves();
}

void App::acknowledge(uint32_t id, AckReason reason, uint8_t tag) {
  protocol::CommandAck a;
  a.acked_id = uint16_t(id);
  a.accepted = reason == AckReason::None;
  a.reason = reason;
  a.tag = tag;
  if (!a.accepted) ++stats_.rejected;
  hal::CanFrame f;
  if (protocol::encode(a, &f) == protocol::Result::Ok) send(f);
}

}  // namespace sixdof
