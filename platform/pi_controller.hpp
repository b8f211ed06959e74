// The PI baseline of the paper: per axis, a velocity set-point from the position
// error, Vr = Kp·e + Ki·∫e dt (+ Kv·ṙ: the reference velocity fed forward, a
// baseline that uses the information the MPC's reference window carries), under
// the same limits as the MPC (the set-point's magnitude, and its change per period
// as the acceleration limit). Anti-windup by conditional integration: the integral
// does not grow while the output is clipped by a limit in the direction the error
// pushes it.
#pragma once

#include "platform/velocity_command.hpp"

namespace sixdof {

template <class S>
struct PiGains {
  S kp;  ///< 1/s
  S ki;  ///< 1/s²
  S kv = S(0);  ///< reference-velocity feed-forward (1: the planned rate); 0 = the paper's PI
};

template <class S>
class PiController {
 public:
  void reset() {
    integral_ = S(0);
    last_ = S(0);
  }

  VelocityCommand<S> step(const PiGains<S>& g, S reference, S reference_rate, S position, S ts,
                          const CommandLimits<S>& limits) {
    const S e = reference - position;
    const S candidate_integral = integral_ + e * ts;
    const S feed_forward = g.kv * reference_rate;
    const S requested = feed_forward + g.kp * e + g.ki * candidate_integral;
    VelocityCommand<S> c = limit(requested, ts, limits);
    // Winding up: a limit clipped the output in the direction the error pushes it.
    const bool winding_up = c.saturated && ((e > S(0)) == (requested > c.velocity));
    if (!winding_up) {
      integral_ = candidate_integral;
    } else {
      c = limit(feed_forward + g.kp * e + g.ki * integral_, ts, limits);
      c.saturated = true;
    }
    last_ = c.velocity;
    return c;
  }

  /// Held still on target (HoldWindow): the output is 0, the integral kept for when control resumes.
  void hold() { last_ = S(0); }

  S integral() const { return integral_; }

 private:
  VelocityCommand<S> limit(S v, S ts, const CommandLimits<S>& limits) const {
    VelocityCommand<S> c;
    const S dv_max = limits.max_acceleration * ts;
    S out = v;
    if (out > last_ + dv_max) out = last_ + dv_max;
    if (out < last_ - dv_max) out = last_ - dv_max;
    if (out > limits.max_velocity) out = limits.max_velocity;
    if (out < -limits.max_velocity) out = -limits.max_velocity;
    c.velocity = out;
    c.acceleration = (out - last_) / ts;
    c.saturated = !(out == v);
    return c;
  }

  S integral_ = S(0);
  S last_ = S(0);
};

}  // namespace sixdof
