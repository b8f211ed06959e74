// What the platform does, period by period: homing, holding, moves, streams and stops (motion.hpp).
#include "firmware/motion.hpp"

#include <cmath>

namespace sixdof {

using protocol::AckReason;
using protocol::LimitKind;

namespace {

/// Poses checked along a planned path (besides its end).
constexpr int kPathSamples = 32;
/// A stream step may take the time since the previous set-point, at most this long.
constexpr uint64_t kStreamStepMaxUs = 100000;

/// Soft limits are set within the workspace box's bounds in the operator's coordinates: with frames that
/// rotate, the bounds of the box's 64 corners widened by this fraction of their span (the image of a box
/// is not a box; the workspace box itself is always checked as well).
constexpr float kBoundsMargin = 0.05f;

bool all_below(const Vector6<float>& v, float linear, float angular) {
  for (int i = 0; i < kAxes; ++i) {
    if (!(std::fabs(v(i)) <= (i < 3 ? linear : angular))) return false;
  }
  return true;
}

/// Largest |error| of the linear and of the angular axes.
void largest_errors(const Vector6<float>& e, float* linear, float* angular) {
  *linear = *angular = 0;
  for (int i = 0; i < kAxes; ++i) {
    float& m = i < 3 ? *linear : *angular;
    const float a = std::fabs(e(i));
    if (a > m) m = a;
  }
}

PoseCheck refused(AckReason reason, LimitKind limit = LimitKind::None, int index = 0) {
  PoseCheck c;
  c.reason = reason;
  c.limit = limit;
  c.index = uint8_t(index);
  return c;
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
  frames_.set(Vector6<float>::Zero(), Vector6<float>::Zero(),
              Vector3<float>(config.pivot[0], config.pivot[1], config.pivot[2]));
  controller_.set_frames(&frames_);
  update_bounds();
  return true;
}

void Motion::update_bounds() {
  const FirmwareConfig& c = *config_;
  if (frames_.identity()) {
    for (int i = 0; i < kAxes; ++i) {
      bounds_lower_(i) = c.home[i] - c.workspace_half_range[i];
      bounds_upper_(i) = c.home[i] + c.workspace_half_range[i];
    }
  } else {
    bounds_lower_.setConstant(1e9f);
    bounds_upper_.setConstant(-1e9f);
    for (int corner = 0; corner < 64; ++corner) {
      Vector6<float> p;
      for (int i = 0; i < kAxes; ++i) p(i) = c.home[i] + ((corner >> i) & 1 ? 1.0f : -1.0f) * c.workspace_half_range[i];
      const Vector6<float> o = frames_.to_operator(p);
      bounds_lower_ = bounds_lower_.cwiseMin(o);
      bounds_upper_ = bounds_upper_.cwiseMax(o);
    }
    const Vector6<float> margin = kBoundsMargin * (bounds_upper_ - bounds_lower_);
    bounds_lower_ -= margin;
    bounds_upper_ += margin;
  }
  soft_lower_ = bounds_lower_;
  soft_upper_ = bounds_upper_;
}

Vector6<float> Motion::operator_reference() const {
  if (frames_.identity()) return cycle_.reference;
  return controller_.trajectory().at(cycle_time_ - controller_.trajectory_start()).position;
}

bool Motion::take_move_result(protocol::MoveResult* out) {
  if (!result_pending_) return false;
  *out = result_;
  result_pending_ = false;
  return true;
}

void Motion::end_move(protocol::MoveOutcome outcome) {
  if (!move_active_) return;
  move_active_ = false;
  result_.move_id = move_id_;
  result_.outcome = outcome;
  largest_errors(operator_pose() - target_, &result_.position_error, &result_.orientation_error);
  result_pending_ = true;
}

float Motion::time(uint64_t now) const {
  const uint64_t us = now - start_us_;
  return float(us > 0xFFFFFFFFu ? 0xFFFFFFFFu : uint32_t(us)) / 1e6f;  // correctly rounded: µs / 10⁶
}

// --- the period ----------------------------------------------------------------------------------

bool Motion::control(uint64_t now, DriveMaster& master, Supervisor& supervisor) {
  const bool drives_ready = master.state() == MasterState::Operational && !master.halted();
  const SupervisorState state = supervisor.state();
  if (move_active_ && state != SupervisorState::Running) end_move(protocol::MoveOutcome::Stopped);  // a fault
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

  if (jogging_ && supervisor.state() == SupervisorState::Running) jog_step(now, supervisor);
  cycle_time_ = time(now);
  cycle_ = controller_.step(settings_, lengths, rates, cycle_time_);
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
  const Vector6<float> home = frames_.to_operator(geometry_.home);
  if (plan_.plan(frames_.to_operator(fk.pose), home, limits, ProfileShape::Trapezoidal) != PlanError::None ||
      check_path(plan_, false).reason != AckReason::None) {
    return supervisor.homing_finished(false, now);
  }
  controller_.follow(plan_, 0.0f);
  target_ = home;
  begin(now);
}

bool Motion::track_progress(uint64_t now, Supervisor& supervisor) {
  constexpr MotionTolerances tol{};
  // In position: every axis held still on target, inside its HoldWindow (µm, µrad; the controller's
  // settings). Homing needs only to get near home (the tolerances), whatever the law can reach.
  in_position_ = cycle_.held == 0x3F;
  const bool near = in_position_ || (all_below(cycle_.pose - frames_.to_platform(target_), tol.position, tol.angle) &&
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
      } else if (jogging_) {
        // jog_step() ends it
      } else if (past_end && (in_position_ || settled_out)) {
        end_move(in_position_ ? protocol::MoveOutcome::InPosition : protocol::MoveOutcome::NotInPosition);
        supervisor.move_finished(now);
        controller_.hold(target_);  // Idle: hold the target; restart the clock so it never grows large
        begin(now);
      }
      break;
    case SupervisorState::Stopping:
      rest_cycles_ = all_below(cycle_.pose_rate, tol.velocity, tol.rate) ? rest_cycles_ + 1 : 0;
      if (rest_cycles_ >= 5 || now - start_us_ > tol.settle_us) {  // at rest, or held the stop pose for settle_us
        supervisor.stopped(now);
        streaming_ = jogging_ = false;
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

PoseCheck Motion::plan_move(const Vector6<float>& target, const protocol::MoveExecute& m, uint64_t now,
                            SupervisorState state, Trajectory<float>* path) const {
  if (!OperatorFrames<float>::finite(target)) return refused(AckReason::OutOfWorkspace, LimitKind::Workspace);
  // The decoder has checked the scales to (0, 1]: a fraction of the configured limits, never more.
  const auto limits = planning_limits(*config_, m.velocity_scale, m.acceleration_scale, m.jerk_scale);
  PlanError e = PlanError::None;
  if (move_running(state)) {
    // Re-targeting: from where the reference is now — position, velocity, acceleration — jerk-limited.
    // A state beyond the new scales' limits (a slower move asked for mid-way) is refused: LimitExceeded.
    e = path->plan_from(controller_.trajectory().at(time(now) - controller_.trajectory_start()), target, limits);
  } else {
    const ProfileShape shape =
        m.profile == protocol::MotionProfile::SCurve ? ProfileShape::SCurve : ProfileShape::Trapezoidal;
    e = path->plan(target_, target, limits, shape);
  }
  if (e != PlanError::None) return refused(AckReason::LimitExceeded, LimitKind::Profile, path->error_axis());
  return check_path(*path);
}

PoseCheck Motion::check(const Vector6<float>& target, const protocol::MoveExecute& m, uint64_t now,
                        const Supervisor& supervisor) const {
  // A plan of its own on the stack is too large for an MCU's frame: plan into a static scratch. check() runs
  // in the App's one context (never re-entered), as everything here.
  static Trajectory<float> scratch;
  return plan_move(target, m, now, supervisor.state(), &scratch);
}

AckReason Motion::move(const Vector6<float>& target, const protocol::MoveExecute& m, uint64_t now,
                       Supervisor& supervisor) {
  const SupervisorState state = supervisor.state();
  const bool retarget = move_running(state);
  const PoseCheck c = plan_move(target, m, now, state, &plan_);
  if (c.reason != AckReason::None) return c.reason;
  if (retarget) {
    end_move(protocol::MoveOutcome::Retargeted);
  } else if (supervisor.start_move(now) != Refusal::None) {
    return AckReason::WrongState;
  }
  controller_.follow(plan_, 0.0f);
  target_ = target;
  streaming_ = false;
  in_position_ = false;
  move_active_ = true;
  move_id_ = m.move_id;
  begin(now);
  return AckReason::None;
}

AckReason Motion::stream(const Vector6<float>& setpoint, uint64_t now, Supervisor& supervisor) {
  const AckReason reason = check_pose(setpoint).reason;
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
  end_move(protocol::MoveOutcome::Stopped);
  // The pose and the rate commanded, in the operator's coordinates (the rate by a difference over one period
  // when frames are set: the map is smooth, and the brake needs no better).
  const Vector6<float> at = operator_pose();
  Vector6<float> rate = cycle_.axis_velocity;
  if (!frames_.identity()) rate = (frames_.to_operator(cycle_.pose + rate * c.ts) - at) / c.ts;
  float brake_time = 0;
  for (int i = 0; i < kAxes; ++i) {
    const float t = std::fabs(rate(i)) / (kPlanAccelerationFraction * c.max_acceleration[i]);
    brake_time = t > brake_time ? t : brake_time;
  }
  Vector6<float> from = at, stop = at;
  std::array<AxisLimits<float>, kAxes> limits = planning_limits(c, 1, 1, 1);
  for (int i = 0; brake_time > 0 && i < kAxes; ++i) {
    const float v = rate(i), half = v * brake_time / 2;
    if (std::fabs(v) > 1e-6f * c.max_velocity[i]) limits[size_t(i)] = {std::fabs(v), std::fabs(v) / brake_time, 1e9f};
    from(i) -= half;
    stop(i) += half;
  }
  // The stop pose is checked against the workspace and the legs, not the soft limits (a jog brakes into them).
  if (brake_time > 0 && check_pose(stop, true, false).reason == AckReason::None &&
      plan_.plan(from, stop, limits, ProfileShape::Trapezoidal) == PlanError::None) {
    controller_.follow(plan_, -plan_.duration() / 2);
  } else {
    stop = at;
    controller_.hold(stop);
  }
  target_ = stop;
  streaming_ = jogging_ = false;
  rest_cycles_ = 0;
  begin(now);
  return r;
}

AckReason Motion::jog(const protocol::JogCommand& j, uint64_t now, Supervisor& supervisor) {
  if (!jogging_) {
    if (supervisor.start_move(now) != Refusal::None) return AckReason::WrongState;
    jogging_ = true;
    streaming_ = false;
    jog_velocity_.setZero();
    in_position_ = false;
  }
  jog_ = j;
  last_jog_us_ = now;
  return AckReason::None;
}

void Motion::jog_step(uint64_t now, Supervisor& supervisor) {
  constexpr MotionTolerances tol{};
  const FirmwareConfig& c = *config_;
  const float ts = c.ts;
  const bool alive = now - last_jog_us_ <= tol.jog_deadman_us;
  // The velocity asked for (in the jog frame's axes), ramped at the planning acceleration: no step.
  bool at_rest = true;
  for (int i = 0; i < kAxes; ++i) {
    const float wanted = alive ? jog_.velocity[i] * kPlanVelocityFraction * c.max_velocity[i] : 0.0f;
    const float step = kPlanAccelerationFraction * c.max_acceleration[i] * ts;
    const float v = jog_velocity_(i);
    jog_velocity_(i) = wanted > v + step ? v + step : (wanted < v - step ? v - step : wanted);
    at_rest = at_rest && jog_velocity_(i) == 0.0f;
  }
  if (at_rest && !alive) {  // the deadman ran out and the jog has come to rest: holding, Idle
    jogging_ = false;
    controller_.hold(target_);
    begin(now);
    supervisor.move_finished(now);
    return;
  }
  Vector6<float> rate = jog_.frame == protocol::JogFrame::Tool ? frames_.velocity_to_work(target_, jog_velocity_)
                                                                : jog_velocity_;
  // Braking distance to the soft limits: an axis heading for one may go no faster than it can stop there
  // (v² ≤ 2·a·d); the whole velocity is scaled down together, so a jog keeps its direction and stops at the
  // first limit it meets.
  float scale = 1;
  for (int i = 0; i < kAxes; ++i) {
    const float d = rate(i) > 0 ? soft_upper_(i) - target_(i) : target_(i) - soft_lower_(i);
    const float a = kPlanAccelerationFraction * c.max_acceleration[i];
    const float fastest = d > 0 ? std::sqrt(2 * a * d) : 0.0f;
    const float v = std::fabs(rate(i));
    if (v > fastest && v > 0) scale = std::fmin(scale, fastest / v);
  }
  if (scale < 1) {
    jog_velocity_ *= scale;
    rate *= scale;
  }
  Vector6<float> next = target_ + rate * ts;
  for (int i = 0; i < kAxes; ++i) next(i) = std::fmin(std::fmax(next(i), soft_lower_(i)), soft_upper_(i));
  if (check_pose(next).reason != AckReason::None) {  // the workspace or a leg's limit: stop where it is
    jog_velocity_.setZero();
    controller_.hold(target_);
    begin(now);
    return;
  }
  // The reference: the set-point moving on at the jog's rate (the MPC sees the velocity ahead, not a step
  // to hold), renewed every period; it outlasts any horizon.
  target_ = next;
  plan_.plan_ramp(target_, rate, 0.1f);
  controller_.follow(plan_, 0.0f);
  begin(now);
}

AckReason Motion::set_frame(protocol::FrameId frame, bool orientation, const Vector3<float>& value, bool idle,
                            uint64_t now) {
  if (!idle) return AckReason::WrongState;
  if (!OperatorFrames<float>::finite(Vector6<float>(value(0), value(1), value(2), 0, 0, 0)))
    return AckReason::Malformed;
  // The stated bounds: the work frame anywhere the wire can say (±1 m, ±1.3 rad); the tool frame's origin and
  // the pivot within 0.5 m of the platform's origin.
  if (!orientation && frame != protocol::FrameId::Work && !(value.cwiseAbs().maxCoeff() <= 0.5f))
    return AckReason::LimitExceeded;
  Vector6<float> work = frames_.work(), tool = frames_.tool();
  Vector3<float> pivot = frames_.pivot();
  if (frame == protocol::FrameId::Pivot) {
    if (orientation) return AckReason::Malformed;
    pivot = value;
  } else {
    (frame == protocol::FrameId::Work ? work : tool).segment<3>(orientation ? 3 : 0) = value;
  }
  const Vector6<float> held = frames_.to_platform(target_);  // stays where it is, in the new coordinates
  frames_.set(work, tool, pivot);
  controller_.set_frames(&frames_);
  update_bounds();
  target_ = frames_.to_operator(held);
  controller_.hold(target_);
  begin(now);
  return AckReason::None;
}

AckReason Motion::set_soft_limits(int axis, float lower, float upper, bool idle) {
  if (!idle) return AckReason::WrongState;
  if (axis < 0 || axis >= kAxes || !(lower <= upper)) return AckReason::Malformed;
  if (!(lower >= bounds_lower_(axis) - 1e-6f) || !(upper <= bounds_upper_(axis) + 1e-6f))
    return AckReason::LimitExceeded;
  if (!(target_(axis) >= lower - 1e-6f && target_(axis) <= upper + 1e-6f)) return AckReason::OutOfWorkspace;
  soft_lower_(axis) = lower;
  soft_upper_(axis) = upper;
  return AckReason::None;
}

void Motion::select(ControllerKind kind, bool idle, uint64_t now) {
  settings_.kind = kind;
  if (!idle) return;
  controller_.reset(geometry_, &seed_, controller_.pose());  // a fresh PI integrator, still holding the same pose
  controller_.hold(target_);
  begin(now);
}

PoseCheck Motion::check_pose(const Vector6<float>& pose, bool box, bool soft) const {
  const FirmwareConfig& c = *config_;
  const Vector6<float> platform = frames_.to_platform(pose);
  for (int i = 0; box && i < kAxes; ++i) {
    if (!(std::fabs(platform(i) - c.home[i]) <= c.workspace_half_range[i] + 1e-6f))
      return refused(AckReason::OutOfWorkspace, LimitKind::Workspace, i);
  }
  for (int i = 0; box && soft && i < kAxes; ++i) {
    if (!(pose(i) >= soft_lower_(i) - 1e-6f && pose(i) <= soft_upper_(i) + 1e-6f))
      return refused(AckReason::OutOfWorkspace, LimitKind::SoftLimit, i);
  }
  const IkResult<float> ik = inverse_kinematics(geometry_, platform);
  if (!ik.reachable()) {
    uint8_t legs = 0;
    for (uint8_t v : ik.violations) legs |= v;
    int leg = 0;
    while (leg < kLegs - 1 && ((legs >> leg) & 1u) == 0) ++leg;
    return refused(AckReason::OutOfWorkspace, LimitKind::Leg, leg);
  }
  if (checked_jacobian(geometry_, platform).status != JacobianStatus::Ok)
    return refused(AckReason::NearSingularity, LimitKind::Singularity);
  return PoseCheck{};
}

PoseCheck Motion::check_path(const Trajectory<float>& path, bool box) const {
  for (int k = 1; k <= kPathSamples; ++k) {
    const float fraction = float(k) / float(kPathSamples);
    PoseCheck r = check_pose(path.at(path.duration() * fraction).position, box);
    if (r.reason != AckReason::None) {
      r.fraction = fraction;
      return r;
    }
  }
  return PoseCheck{};
}

}  // namespace sixdof
