// What the platform does, period by period: homing, holding, moves, streams and stops (motion.hpp).
#include "firmware/motion.hpp"

#include <cmath>

namespace sixdof {

using protocol::AckReason;

namespace {

/// Poses checked along a planned path (besides its end).
constexpr int kPathSamples = 32;
/// A stream step may take the time since the previous set-point, at most this long.
constexpr uint64_t kStreamStepMaxUs = 100000;

bool all_below(const Vector6<float>& v, float linear, float angular) {
  for (int i = 0; i < kAxes; ++i) {
    if (!(std::fabs(v(i)) <= (i < 3 ? linear : angular))) return false;
  }
  return true;
}

}  // namespace

std::array<AxisLimits<float>, kAxes> planning_limits(const FirmwareConfig& c, float velocity_scale,
                                                     float acceleration_scale, float jerk_scale) {
  std::array<AxisLimits<float>, kAxes> l{};
  for (int i = 0; i < kAxes; ++i) {
    l[size_t(i)] = {kPlanVelocityFraction * velocity_scale * c.max_velocity[i],
                    kPlanAccelerationFraction * acceleration_scale * c.max_acceleration[i],
                    kPlanAccelerationFraction * jerk_scale * c.max_jerk[i]};
  }
  return l;
}

ControllerSettings<float> controller_settings(const FirmwareConfig& c, const GainTable& table) {
  ControllerSettings<float> s;
  s.ts = c.ts;
  s.kind = ControllerKind::Mpc;
  s.law = VelocityLaw::Paper;
  s.max_leg_velocity = c.max_leg_velocity;
  for (int i = 0; i < kAxes; ++i) {
    s.limits[i] = CommandLimits<float>{c.max_velocity[i], c.max_acceleration[i]};
    s.mpc[i] = table.axis[i].row;
    s.pi[i] = PiGains<float>{c.pi_kp[i], c.pi_ki[i]};
  }
  return s;
}

bool Motion::load(const FirmwareConfig& config, const GainTable& table, const MprTable& mpr) {
  if (!seed_.load(mpr)) return false;
  config_ = &config;
  ts_us_ = period_us(config);
  geometry_ = geometry(config);
  settings_ = controller_settings(config, table);
  return true;
}

float Motion::time(uint64_t now) const {
  const uint64_t us = now - start_us_;
  return float(us > 0xFFFFFFFFu ? 0xFFFFFFFFu : uint32_t(us)) / 1e6f;  // correctly rounded: µs / 10⁶
}

// --- the period ----------------------------------------------------------------------------------

bool Motion::control(uint64_t now, DriveMaster& master, Supervisor& supervisor) {
  const bool drives_ready = master.state() == MasterState::Operational && !master.halted();
  if (!supervisor.motion_allowed() || !drives_ready) {
    for (int i = 0; i < kDrives; ++i) master.set_leg_velocity(i, 0.0f);
    in_position_ = false;  // Status reports nothing stale while nothing is controlled
    cycle_.saturated = 0;
    cycle_.leg_speed_limited = false;
    return false;
  }
  // A cycle without every TPDO1 repeats the previous set-points; the master faults at the second.
  if (!master.feedback_complete()) return false;
  Vector6<float> lengths, rates;
  for (int i = 0; i < kDrives; ++i) {
    lengths(i) = master.leg_length(i);
    rates(i) = master.leg_velocity(i);
  }
  if (supervisor.state() == SupervisorState::Homing && !homing_started_) {
    start_homing(lengths, now, supervisor);
    if (!supervisor.motion_allowed()) return false;
  }

  cycle_ = controller_.step(settings_, lengths, rates, time(now));
  if (cycle_.fk_cold_start) ++fk_cold_starts_;
  if (cycle_.status != CycleStatus::Ok) {  // the controller commanded zero: stop and latch
    supervisor.fault(cycle_.status == CycleStatus::FkFailed ? Reason::FkFailed : Reason::SingularPose, now);
    for (int i = 0; i < kDrives; ++i) master.set_leg_velocity(i, 0.0f);
    return false;
  }
  for (int i = 0; i < kDrives; ++i) master.set_leg_velocity(i, cycle_.leg_velocity(i));
  return track_progress(now, supervisor);
}

void Motion::start_homing(const Vector6<float>& lengths, uint64_t now, Supervisor& supervisor) {
  homing_started_ = true;
  // Where is the platform? A cold start: the MPR seed, then Newton–Raphson.
  const FkResult<float> fk = forward_kinematics(geometry_, lengths, seed_(lengths), settings_.fk);
  if (!fk.converged) return supervisor.fault(Reason::FkFailed, now);
  controller_.reset(geometry_, &seed_, fk.pose);
  const float k = config_->homing_speed;
  const auto limits = planning_limits(*config_, k, k, k);
  Trajectory<float> path;
  if (path.plan(fk.pose, geometry_.home, limits, ProfileShape::Trapezoidal) != PlanError::None ||
      check_path(path, false) != AckReason::None) {
    return supervisor.homing_finished(false, now);
  }
  controller_.follow(path, 0.0f);
  target_ = geometry_.home;
  begin(now);
}

bool Motion::track_progress(uint64_t now, Supervisor& supervisor) {
  constexpr MotionTolerances tol{};
  // In position: every axis held still on target, inside its HoldWindow (µm, µrad; the controller's
  // settings). Homing needs only to get near home (the tolerances), whatever the law can reach.
  in_position_ = cycle_.held == 0x3F;
  const bool near = in_position_ || (all_below(cycle_.pose - target_, tol.position, tol.angle) &&
                                     all_below(cycle_.pose_rate, tol.velocity, tol.rate));
  // On the controller's clock: past the planned end, and past it by the settling time.
  const float t = time(now), end = controller_.trajectory().duration();
  const bool past_end = t >= end;
  const bool settled_out = t > end + float(tol.settle_us) / 1e6f;
  switch (supervisor.state()) {
    case SupervisorState::Homing:
      if (past_end && near) {
        supervisor.homing_finished(true, now);
        controller_.hold(target_);  // Idle: hold home; restart the clock so it never grows large
        begin(now);
      } else if (settled_out) {
        supervisor.homing_finished(false, now);
      }
      break;
    case SupervisorState::Running:
      if (streaming_) {
        if (now - last_setpoint_us_ > tol.stream_timeout_us)
          return stop(Reason::StreamTimeout, now, supervisor) == Refusal::None;
      } else if (past_end && (in_position_ || settled_out)) {
        supervisor.move_finished(now);
        controller_.hold(target_);  // Idle: hold the target; restart the clock so it never grows large
        begin(now);
      }
      break;
    case SupervisorState::Stopping:
      rest_cycles_ = all_below(cycle_.pose_rate, tol.velocity, tol.rate) ? rest_cycles_ + 1 : 0;
      if (rest_cycles_ >= 5 || now - start_us_ > tol.settle_us) {  // at rest, or held the stop pose for settle_us
        supervisor.stopped(now);
        streaming_ = false;
        // Idle: hold the stop pose. The braking reference may not have reached it yet (the platform came
        // to rest first); left to run on, Idle's reference would still move (the fault soak saw 7 µm).
        controller_.hold(target_);
        begin(now);
      }
      break;
    default:
      break;
  }
  return false;
}

// --- commands ------------------------------------------------------------------------------------

AckReason Motion::move(const Vector6<float>& target, const protocol::MoveExecute& m, uint64_t now,
                       Supervisor& supervisor) {
  AckReason reason = check_pose(target);
  if (reason != AckReason::None) return reason;
  // The decoder has checked the scales to (0, 1]: a fraction of the configured limits, never more.
  const auto limits = planning_limits(*config_, m.velocity_scale, m.acceleration_scale, m.jerk_scale);
  Trajectory<float> path;
  const ProfileShape shape =
      m.profile == protocol::MotionProfile::SCurve ? ProfileShape::SCurve : ProfileShape::Trapezoidal;
  if (path.plan(target_, target, limits, shape) != PlanError::None) return AckReason::LimitExceeded;
  reason = check_path(path);
  if (reason != AckReason::None) return reason;
  if (supervisor.start_move(now) != Refusal::None) return AckReason::WrongState;
  controller_.follow(path, 0.0f);
  target_ = target;
  streaming_ = false;
  in_position_ = false;
  begin(now);
  return AckReason::None;
}

AckReason Motion::stream(const Vector6<float>& setpoint, uint64_t now, Supervisor& supervisor) {
  const AckReason reason = check_pose(setpoint);
  if (reason != AckReason::None) return reason;
  // Each step must be one the axis speed limits allow in the time since the previous set-point
  // (at most 0.1 s; at least one period for the first set-point of a period, so a stream at the
  // control rate may jitter, but a burst within one period adds no second step); the first step is
  // taken from the held pose in one period.
  uint64_t dt_us = ts_us_;
  if (streaming_) {
    dt_us = now - last_setpoint_us_;
    if (!setpoint_since_tick_ && dt_us < ts_us_) dt_us = ts_us_;
    if (dt_us > kStreamStepMaxUs) dt_us = kStreamStepMaxUs;
  }
  const float dt = float(uint32_t(dt_us)) / 1e6f;
  for (int i = 0; i < kAxes; ++i) {
    const float step = std::fabs(setpoint(i) - target_(i));
    if (step > config_->max_velocity[i] * dt * 1.001f + 1e-5f)
      return AckReason::LimitExceeded;  // 1e-5: the wire's step
  }
  if (!streaming_) {
    if (supervisor.start_move(now) != Refusal::None) return AckReason::WrongState;
    streaming_ = true;
  }
  controller_.hold(setpoint);
  target_ = setpoint;
  last_setpoint_us_ = now;
  setpoint_since_tick_ = true;
  begin(now);
  return AckReason::None;
}

Refusal Motion::stop(Reason reason, uint64_t now, Supervisor& supervisor) {
  const bool running = supervisor.state() == SupervisorState::Running;
  const Refusal r = supervisor.stop(now, reason);
  if (!running || r != Refusal::None) return r;
  // Brake along a planned reference, not onto a step (a controller's unconstrained law asked to jump to a
  // pose at speed saturates and runs past it): every axis decelerates from its measured rate v to rest in
  // the same time T = max |v| / a (v: the rate last commanded, which the drives still follow; a: the planning
  // deceleration, kPlanAccelerationFraction of the limit, as a planned move brakes). The reference is the second half
  // of a rest-to-rest plan from p − v·T/2 to p + v·T/2 with the velocity limit |v| and the acceleration |v|/T: a
  // triangle whose peak, |v| at T, is where the platform is now. Where that stop pose is outside the workspace box or
  // unreachable, it holds the pose it is at.
  const FirmwareConfig& c = *config_;
  float brake_time = 0;
  for (int i = 0; i < kAxes; ++i) {
    const float t = std::fabs(cycle_.axis_velocity(i)) / (kPlanAccelerationFraction * c.max_acceleration[i]);
    brake_time = t > brake_time ? t : brake_time;
  }
  Vector6<float> from = cycle_.pose, stop = cycle_.pose;
  std::array<AxisLimits<float>, kAxes> limits = planning_limits(c, 1, 1, 1);
  for (int i = 0; brake_time > 0 && i < kAxes; ++i) {
    const float v = cycle_.axis_velocity(i), half = v * brake_time / 2;
    if (std::fabs(v) > 1e-6f * c.max_velocity[i]) limits[size_t(i)] = {std::fabs(v), std::fabs(v) / brake_time, 1e9f};
    from(i) -= half;
    stop(i) += half;
  }
  Trajectory<float> path;
  if (brake_time > 0 && check_pose(stop) == AckReason::None &&
      path.plan(from, stop, limits, ProfileShape::Trapezoidal) == PlanError::None) {
    controller_.follow(path, -path.duration() / 2);
  } else {
    stop = cycle_.pose;
    controller_.hold(stop);
  }
  target_ = stop;
  streaming_ = false;
  rest_cycles_ = 0;
  begin(now);
  return r;
}

void Motion::select(ControllerKind kind, bool idle, uint64_t now) {
  settings_.kind = kind;
  if (!idle) return;
  controller_.reset(geometry_, &seed_, controller_.pose());  // a fresh PI integrator, still holding the same pose
  controller_.hold(target_);
  begin(now);
}

AckReason Motion::check_pose(const Vector6<float>& pose, bool box) const {
  const FirmwareConfig& c = *config_;
  for (int i = 0; box && i < kAxes; ++i) {
    if (!(std::fabs(pose(i) - c.home[i]) <= c.workspace_half_range[i] + 1e-6f)) return AckReason::OutOfWorkspace;
  }
  if (!inverse_kinematics(geometry_, pose).reachable()) return AckReason::OutOfWorkspace;
  if (checked_jacobian(geometry_, pose).status != JacobianStatus::Ok) return AckReason::NearSingularity;
  return AckReason::None;
}

AckReason Motion::check_path(const Trajectory<float>& path, bool box) const {
  for (int k = 1; k <= kPathSamples; ++k) {
    const AckReason r = check_pose(path.at(path.duration() * float(k) / float(kPathSamples)).position, box);
    if (r != AckReason::None) return r;
  }
  return AckReason::None;
}

}  // namespace sixdof
