// Time-synchronised six-axis trajectory (x, y, z, roll, pitch, yaw): every axis is
// a rest-to-rest AxisProfile and all of them start and finish together. The axis
// with the longest minimum time sets the duration T; every other axis is re-planned
// to last exactly T (same acceleration/jerk limits, lower peak velocity), so each
// axis stays within its own limits.
//
// A plan can also start from a moving state (plan_from: re-targeting a move in motion): every axis a
// jerk-limited RetargetProfile from its position, velocity and acceleration to the target at rest, all
// ending together (platform/retarget_profile.hpp); or be a jog's constant-velocity ramp (plan_ramp).
//
// The planner also provides the MPC reference window Yr(k..k+N) of DESIGN §5.
// No heap, no exceptions. Explicitly instantiated for float and double in
// platform/src/trajectory.cpp.
#pragma once

#include <array>

#include "platform/axis_profile.hpp"
#include "platform/retarget_profile.hpp"
#include "platform/types.hpp"

namespace sixdof {

template <class S>
struct TrajectorySample {
  Vector6<S> position;
  Vector6<S> velocity;
  Vector6<S> acceleration;
};

template <class S>
class Trajectory {
 public:
  /// A default trajectory holds the zero pose with duration 0.
  Trajectory() = default;

  /// Plans all six axes. On error nothing changes except error_axis(), which names
  /// the first axis whose plan failed.
  PlanError plan(const Vector6<S>& start, const Vector6<S>& target, const std::array<AxisLimits<S>, kAxes>& limits,
                 ProfileShape shape);

  /// Re-targeting in motion: from `state` (every axis's position, velocity and acceleration, e.g. at(t) of
  /// the plan being followed) to `target` at rest, jerk-limited under the limits, all axes ending together
  /// (plan_retarget). On error nothing changes except error_axis().
  PlanError plan_from(const TrajectorySample<S>& state, const Vector6<S>& target,
                      const std::array<AxisLimits<S>, kAxes>& limits);

  /// A jog's reference: from `start` at constant `velocity` for `duration` (> 0), then holding there. The
  /// caller renews it every period (the velocity ramps there), so it only has to outlast the MPC horizon.
  void plan_ramp(const Vector6<S>& start, const Vector6<S>& velocity, S duration) {
    ramp_start_ = start;
    ramp_velocity_ = velocity;
    T_ = duration;
    kind_ = Kind::Ramp;
    error_axis_ = -1;
  }

  S duration() const { return T_; }

  /// All axes at time t (same conventions as AxisProfile::at).
  TrajectorySample<S> at(S t) const;
  /// Axis i (0 <= i < kAxes, not checked) at time t.
  AxisSample<S> axis_at(int i, S t) const {
    if (kind_ == Kind::RestToRest) return axes_[static_cast<unsigned>(i)].at(t);  // the cycle's usual case
    return moving_axis_at(i, t);
  }
  /// The plan started from a moving state (plan_from); then axis() is not used.
  bool from_state() const { return kind_ == Kind::FromState; }

  /// Rest-to-rest profile of axis i, 0 <= i < kAxes (precondition, not checked), of a plan().
  const AxisProfile<S>& axis(int i) const { return axes_[static_cast<unsigned>(i)]; }

  /// Axis that made the last plan() fail, -1 if it succeeded (or none was made).
  int error_axis() const { return error_axis_; }

  /// MPC reference window of one axis, stacked as in DESIGN §5:
  /// out[2*i] = position(t0 + i*ts), out[2*i+1] = velocity(t0 + i*ts), i = 0..horizon,
  /// i.e. 2*(horizon+1) values. Past the end it holds the target with zero velocity.
  /// Returns false (and writes nothing) if axis is not in [0, kAxes), horizon < 0
  /// or out is null.
  bool reference_window(int axis_index, S t0, S ts, int horizon, S* out) const;

 private:
  /// axis_at() of a plan_from() or a plan_ramp() (out of line: the rest-to-rest path stays short).
  AxisSample<S> moving_axis_at(int i, S t) const;

  std::array<AxisProfile<S>, kAxes> axes_{};
  std::array<RetargetProfile<S>, kAxes> from_{};
  Vector6<S> ramp_start_ = Vector6<S>::Zero(), ramp_velocity_ = Vector6<S>::Zero();
  enum class Kind : uint8_t { RestToRest, FromState, Ramp };
  Kind kind_ = Kind::RestToRest;
  S T_ = S(0);
  int error_axis_ = -1;
};

template <class S>
PlanError Trajectory<S>::plan(const Vector6<S>& start, const Vector6<S>& target,
                              const std::array<AxisLimits<S>, kAxes>& limits, ProfileShape shape) {
  std::array<AxisProfile<S>, kAxes> next{};
  S T = S(0);
  for (int i = 0; i < kAxes; ++i) {
    const PlanError e =
        next[static_cast<unsigned>(i)].plan(start(i), target(i), limits[static_cast<unsigned>(i)], shape);
    if (e != PlanError::None) {
      error_axis_ = i;
      return e;
    }
    const S Ti = next[static_cast<unsigned>(i)].duration();
    if (Ti > T) T = Ti;
  }
  for (int i = 0; i < kAxes; ++i) {
    AxisProfile<S>& p = next[static_cast<unsigned>(i)];
    if (p.duration() == T) continue;  // the slowest axis keeps its time-optimal plan
    const PlanError e = p.plan_with_duration(start(i), target(i), limits[static_cast<unsigned>(i)], shape, T);
    if (e != PlanError::None) {
      error_axis_ = i;
      return e;
    }
  }
  axes_ = next;
  kind_ = Kind::RestToRest;
  T_ = T;
  error_axis_ = -1;
  return PlanError::None;
}

template <class S>
PlanError Trajectory<S>::plan_from(const TrajectorySample<S>& state, const Vector6<S>& target,
                                   const std::array<AxisLimits<S>, kAxes>& limits) {
  std::array<AxisSample<S>, kAxes> from{};
  for (int i = 0; i < kAxes; ++i)
    from[static_cast<unsigned>(i)] = AxisSample<S>{state.position(i), state.velocity(i), state.acceleration(i)};
  int failing = -1;
  const PlanError e = plan_retarget(from, target, limits, from_, &failing);
  if (e != PlanError::None) {
    error_axis_ = failing;
    return e;
  }
  kind_ = Kind::FromState;
  T_ = from_[0].duration();
  error_axis_ = -1;
  return PlanError::None;
}

template <class S>
AxisSample<S> Trajectory<S>::moving_axis_at(int i, S t) const {
  if (kind_ == Kind::FromState) return from_[static_cast<unsigned>(i)].at(t);
  const S u = t > S(0) ? (t < T_ ? t : T_) : S(0);  // a ramp
  return AxisSample<S>{ramp_start_(i) + ramp_velocity_(i) * u, t >= S(0) && t < T_ ? ramp_velocity_(i) : S(0), S(0)};
}

template <class S>
TrajectorySample<S> Trajectory<S>::at(S t) const {
  TrajectorySample<S> out;
  for (int i = 0; i < kAxes; ++i) {
    const AxisSample<S> a = axis_at(i, t);
    out.position(i) = a.position;
    out.velocity(i) = a.velocity;
    out.acceleration(i) = a.acceleration;
  }
  return out;
}

template <class S>
bool Trajectory<S>::reference_window(int axis_index, S t0, S ts, int horizon, S* out) const {
  if (axis_index < 0 || axis_index >= kAxes || horizon < 0 || out == nullptr) return false;
  for (int i = 0; i <= horizon; ++i) {
    const AxisSample<S> a = axis_at(axis_index, t0 + S(i) * ts);
    const ptrdiff_t k = 2 * ptrdiff_t(i);
    out[k] = a.position;
    out[k + 1] = a.velocity;
  }
  return true;
}

extern template class Trajectory<float>;
extern template class Trajectory<double>;

}  // namespace sixdof
