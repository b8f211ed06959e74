// Rest-to-rest motion profile of one axis: trapezoidal (velocity and acceleration
// limited) or S-curve (jerk-limited, up to seven constant-jerk segments).
//
// SI units: the axis coordinate is in m (or rad), time in s, limits in m/s, m/s^2,
// m/s^3 (or the rad equivalents).
//
// Representation. Every profile planned here is point-symmetric about its mid-time
// T/2: the deceleration half is the acceleration half mirrored. So a profile is
// stored as its acceleration phase (jerk-up [0,Tj), constant acceleration
// [Tj,Tb), jerk-down [Tb,Ta); Tj = 0 for the trapezoid), followed by cruise at the
// peak velocity vp up to T/2. at(t) evaluates the first half for t <= T/2 and,
// for t > T/2, mirrors the first half at the time-to-go T - t from the target.
// Consequences:
//   - the end is exact: as t -> T the sample tends to (target, 0, 0) with no
//     accumulated integration error, and at(t >= T) returns exactly the target;
//   - the only rounding seam is at T/2 (position agrees to a few ulps of the
//     distance there).
//
// Rounding policy. Planned values never exceed the limits: peak_velocity() <=
// limits.velocity, peak_acceleration() <= limits.acceleration and jerk() <=
// limits.jerk hold exactly, without slack (computed values are shaved with min()).
// at() additionally keeps each sample inside the planned envelope (|v| <= vp,
// |a| <= ap, position between start and target), so sampled values never exceed
// the limits either. These bounds absorb rounding only (a few ulps); they never
// hide a planning error, which is reported as a PlanError.
//
// No heap, no exceptions, no RTTI. Explicitly instantiated for float and double
// in platform/src/trajectory.cpp.
#pragma once

#include <cmath>
#include <cstdint>

namespace sixdof {

enum class ProfileShape : uint8_t {
  Trapezoidal,  ///< constant-acceleration phases; acceleration jumps at the boundaries
  SCurve,       ///< jerk-limited 7-segment profile; acceleration is continuous
};

/// Per-axis limits, all magnitudes. velocity and acceleration must be finite and
/// > 0; jerk is used (and therefore validated) by ProfileShape::SCurve only.
template <class S>
struct AxisLimits {
  S velocity;
  S acceleration;
  S jerk;
};

template <class S>
struct AxisSample {
  S position;
  S velocity;
  S acceleration;
};

enum class PlanError : uint8_t {
  None,
  NonFiniteInput,    ///< start, target or duration is NaN or infinite
  InvalidLimits,     ///< a used limit is not finite and > 0
  DurationTooShort,  ///< requested duration (or a negative one) below the minimum time
  InvalidShape,      ///< the shape is not a ProfileShape enumerator
  OutOfRange,        ///< finite inputs whose plan is not representable in S
                     ///< (e.g. distance or duration overflows, or underflows to 0)
};

/// Short, static, human-readable name of the error ("none", "non-finite input", ...).
const char* to_string(PlanError e);

template <class S>
class AxisProfile {
 public:
  /// A default profile holds position 0 with duration 0.
  AxisProfile() = default;

  /// Time-optimal rest-to-rest move from start to target under the limits.
  /// On error the profile is left unchanged.
  PlanError plan(S start, S target, const AxisLimits<S>& limits, ProfileShape shape);

  /// The same move lasting exactly `total_time` (>= the minimum time), still within
  /// the limits: the acceleration (and jerk) limits are kept and the peak velocity is
  /// lowered. A zero-length move with duration > 0 holds the position.
  /// On error the profile is left unchanged.
  PlanError plan_with_duration(S start, S target, const AxisLimits<S>& limits, ProfileShape shape, S total_time);

  S duration() const { return T_; }

  /// State at time t (seconds since the start of the move). t <= 0 (or NaN) gives
  /// the start at rest, t >= duration() exactly the target at rest. At the
  /// acceleration discontinuities of a trapezoid either one-sided value may be returned.
  AxisSample<S> at(S t) const;

  // Introspection (magnitudes; the move's sign is direction()).
  S start() const { return start_; }
  S target() const { return target_; }
  S distance() const { return dist_; }  ///< |target - start|
  S direction() const { return dir_; }  ///< +1 or -1 (+1 for a zero-length move)
  ProfileShape shape() const { return shape_; }
  S peak_velocity() const { return vp_; }      ///< <= limits.velocity
  S peak_acceleration() const { return ap_; }  ///< <= limits.acceleration (0 if no motion)
  S jerk() const { return J_; }                ///< jerk of the S-curve ramps; 0 for a trapezoid
  S jerk_time() const { return Tj_; }          ///< duration of one jerk ramp (0 for a trapezoid)
  S accel_time() const { return Ta_; }         ///< duration of the acceleration phase
  S cruise_time() const {                      ///< time spent at peak_velocity()
    const S c = T_ - S(2) * Ta_;
    return c > S(0) ? c : S(0);
  }

 private:
  // Acceleration phase of a profile (the first half up to the cruise).
  struct Phase {
    S Tj;  // jerk-up duration (0 for the trapezoid)
    S Ta;  // whole acceleration phase
    S ap;  // peak acceleration
    S vp;  // peak (cruise) velocity
  };

  static bool positive_finite(S x) { return std::isfinite(x) && x > S(0); }
  static S min_of(S a, S b) { return b < a ? b : a; }
  static S clamp_to(S x, S lo, S hi) { return x < lo ? lo : (x > hi ? hi : x); }

  static PlanError check(S start, S target, const AxisLimits<S>& limits, ProfileShape shape);
  // S-curve acceleration phase that reaches velocity vp (> 0) under A and J.
  static Phase scurve_phase(S vp, S A, S J);
  // Time-optimal phase and duration for distance d > 0.
  static Phase optimal(S d, const AxisLimits<S>& lim, ProfileShape shape, S& total);
  // Phase for distance d > 0 lasting exactly T > the optimal time (optimal phase given).
  static Phase stretched(S d, const AxisLimits<S>& lim, ProfileShape shape, const Phase& opt, S T);
  PlanError build(S start, S target, const AxisLimits<S>& limits, ProfileShape shape, bool fixed_time, S total_time);
  void set_phase(const Phase& ph);
  // First half of the normalised profile (distance >= 0 along the move) at 0 <= t <= T/2.
  void half(S t, S& s, S& v, S& a) const;

  S start_ = S(0);
  S target_ = S(0);
  S dist_ = S(0);       // |target - start|
  S half_dist_ = S(0);  // dist_ / 2
  S dir_ = S(1);
  S T_ = S(0);
  S half_T_ = S(0);
  S Tj_ = S(0);  // end of jerk-up
  S Tb_ = S(0);  // start of jerk-down
  S Ta_ = S(0);  // end of acceleration phase
  S ap_ = S(0);
  S vp_ = S(0);
  S J_ = S(0);
  S v1_ = S(0);  // velocity at Tj
  S s1_ = S(0);  // distance at Tj
  S sa_ = S(0);  // distance at Ta
  ProfileShape shape_ = ProfileShape::Trapezoidal;
};

// ---------------------------------------------------------------------------

template <class S>
PlanError AxisProfile<S>::check(S start, S target, const AxisLimits<S>& limits, ProfileShape shape) {
  if (!std::isfinite(start) || !std::isfinite(target)) return PlanError::NonFiniteInput;
  if (shape != ProfileShape::Trapezoidal && shape != ProfileShape::SCurve) return PlanError::InvalidShape;
  if (!positive_finite(limits.velocity) || !positive_finite(limits.acceleration)) return PlanError::InvalidLimits;
  if (shape == ProfileShape::SCurve && !positive_finite(limits.jerk)) return PlanError::InvalidLimits;
  return PlanError::None;
}

template <class S>
typename AxisProfile<S>::Phase AxisProfile<S>::scurve_phase(S vp, S A, S J) {
  using std::sqrt;
  const S Tjf = A / J;  // ramp time to full acceleration
  Phase ph{};
  ph.vp = vp;
  if (vp >= A * Tjf) {  // the acceleration limit is reached: constant-acceleration segment
    ph.Tj = Tjf;
    ph.ap = A;
    S tca = vp / A - Tjf;
    if (tca < S(0)) tca = S(0);
    ph.Ta = S(2) * Tjf + tca;
  } else {  // two ramps only, peak acceleration sqrt(vp*J) < A
    ph.Tj = sqrt(vp / J);
    ph.ap = min_of(J * ph.Tj, A);
    ph.Ta = S(2) * ph.Tj;
  }
  return ph;
}

template <class S>
typename AxisProfile<S>::Phase AxisProfile<S>::optimal(S d, const AxisLimits<S>& lim, ProfileShape shape, S& total) {
  using std::cbrt;
  using std::sqrt;
  const S V = lim.velocity;
  const S A = lim.acceleration;
  Phase ph{};
  if (shape == ProfileShape::Trapezoidal) {
    const S TaV = V / A;
    if (d >= V * TaV) {  // reaches V: trapezoid with cruise
      ph.Ta = TaV;
      ph.vp = V;
      total = TaV + d / V;  // = 2 Ta + (d/V - Ta)
    } else {                // triangle
      ph.Ta = sqrt(d) / sqrt(A);
      ph.vp = min_of(A * ph.Ta, V);
      total = S(2) * ph.Ta;
    }
    ph.Tj = S(0);
    ph.ap = A;
    return ph;
  }
  const S J = lim.jerk;
  const Phase full = scurve_phase(V, A, J);
  if (d >= V * full.Ta) {  // reaches V: cruise segment present
    total = full.Ta + d / V;
    return full;
  }
  const S Tjf = A / J;
  if (d >= S(2) * A * Tjf * Tjf) {
    // Reaches A but not V: solve d = A (Tjf + x)(2 Tjf + x) for the constant-
    // acceleration time x >= 0 (cancellation-free form of the quadratic root).
    const S q = d / A;
    S x = S(2) * (q - S(2) * Tjf * Tjf) / (S(3) * Tjf + sqrt(Tjf * Tjf + S(4) * q));
    if (x < S(0)) x = S(0);
    ph.Tj = Tjf;
    ph.ap = A;
    ph.vp = min_of(A * (Tjf + x), V);
    ph.Ta = S(2) * Tjf + x;
    total = S(2) * ph.Ta;
    return ph;
  }
  // Neither A nor V reached: four ramps of Tj, d = 2 J Tj^3.
  const S Tj = cbrt(d) / cbrt(S(2) * J);
  ph.Tj = Tj;
  ph.ap = min_of(J * Tj, A);
  ph.vp = min_of(J * Tj * Tj, V);
  ph.Ta = S(2) * Tj;
  total = S(4) * Tj;
  return ph;
}

template <class S>
typename AxisProfile<S>::Phase AxisProfile<S>::stretched(S d, const AxisLimits<S>& lim, ProfileShape shape,
                                                         const Phase& opt, S T) {
  using std::sqrt;
  // With the acceleration phase Ta(vp) for peak velocity vp, the move lasts
  // T(vp) = Ta(vp) + d/vp, strictly decreasing in vp on (0, opt.vp]. Find vp with
  // T(vp) = T, keeping the acceleration and jerk limits.
  const S A = lim.acceleration;
  // Closed form where Ta(vp) = vp/A + Tjf (trapezoid: Tjf = 0; S-curve reaching A):
  // vp^2/A - (T - Tjf) vp + d = 0, smaller root, written without cancellation.
  auto closed = [&](S Tjf) {
    const S Tp = T - Tjf;
    S r = S(1) - S(4) * (d / A) / Tp / Tp;
    if (r < S(0)) r = S(0);
    return min_of(S(2) * d / (Tp * (S(1) + sqrt(r))), opt.vp);
  };
  if (shape == ProfileShape::Trapezoidal) {
    Phase ph{};
    ph.Tj = S(0);
    ph.ap = A;
    ph.vp = closed(S(0));
    ph.Ta = ph.vp / A;
    return ph;
  }
  const S J = lim.jerk;
  const S Tjf = A / J;
  const S vpb = A * Tjf;  // smallest peak velocity whose phase reaches A
  if (vpb <= opt.vp && T <= S(2) * Tjf + d / vpb) return scurve_phase(closed(Tjf), A, J);
  // Ramps only: T(Tj) = 2 Tj + d/(J Tj^2), vp = J Tj^2. Bisection on Tj; the bracket
  // comes from d/T <= vp <= 2d/T (cruise time >= 0), so it spans a factor <= sqrt(2)
  // and each iteration halves it: at most ~mantissa-bits iterations.
  const S vhi = min_of(min_of(S(2) * d / T, opt.vp), vpb);
  const S vlo = min_of(d / T, vhi);
  S lo = sqrt(vlo / J);  // T(lo) >= T
  S hi = sqrt(vhi / J);  // T(hi) <= T
  for (int i = 0; i < 256; ++i) {
    const S mid = (lo + hi) * S(0.5);
    if (!(mid > lo && mid < hi)) break;
    if (S(2) * mid + d / (J * mid * mid) >= T)
      lo = mid;
    else
      hi = mid;
  }
  Phase ph{};
  ph.Tj = lo;  // the slower side: acceleration phase never longer than T/2
  ph.ap = min_of(J * lo, A);
  ph.vp = min_of(J * lo * lo, opt.vp);
  ph.Ta = S(2) * lo;
  return ph;
}

template <class S>
void AxisProfile<S>::set_phase(const Phase& ph) {
  Tj_ = ph.Tj;
  Ta_ = ph.Ta;
  Tb_ = ph.Ta - ph.Tj;
  if (Tb_ < Tj_) Tb_ = Tj_;
  ap_ = ph.ap;
  vp_ = ph.vp;
  v1_ = min_of(ph.ap * ph.Tj * S(0.5), ph.vp * S(0.5));
  s1_ = ph.ap * ph.Tj * ph.Tj / S(6);
  sa_ = ph.vp * ph.Ta * S(0.5);  // the acceleration phase is point-symmetric in v
}

template <class S>
PlanError AxisProfile<S>::build(S start, S target, const AxisLimits<S>& limits, ProfileShape shape, bool fixed_time,
                                S total_time) {
  PlanError e = check(start, target, limits, shape);
  if (e != PlanError::None) return e;
  if (fixed_time && !std::isfinite(total_time)) return PlanError::NonFiniteInput;
  const S diff = target - start;
  if (!std::isfinite(diff)) return PlanError::OutOfRange;

  AxisProfile p;
  p.start_ = start;
  p.target_ = target;
  p.shape_ = shape;
  p.dir_ = diff < S(0) ? S(-1) : S(1);
  p.dist_ = diff < S(0) ? -diff : diff;
  p.half_dist_ = p.dist_ * S(0.5);
  p.J_ = shape == ProfileShape::SCurve ? limits.jerk : S(0);

  if (p.dist_ == S(0)) {  // nothing to do: hold for the requested time (or none)
    if (fixed_time && total_time < S(0)) return PlanError::DurationTooShort;
    p.T_ = fixed_time ? total_time : S(0);
    p.set_phase(Phase{S(0), S(0), S(0), S(0)});
  } else {
    S Topt = S(0);
    const Phase opt = optimal(p.dist_, limits, shape, Topt);
    if (!std::isfinite(Topt) || !(Topt > S(0))) return PlanError::OutOfRange;
    if (!fixed_time || total_time == Topt) {
      p.T_ = Topt;
      p.set_phase(opt);
    } else {
      if (!(total_time > Topt)) return PlanError::DurationTooShort;
      p.T_ = total_time;
      p.set_phase(stretched(p.dist_, limits, shape, opt, total_time));
    }
    const S vals[] = {p.Tj_, p.Ta_, p.ap_, p.vp_, p.v1_, p.s1_, p.sa_};
    for (S x : vals)
      if (!std::isfinite(x)) return PlanError::OutOfRange;
    if (!(p.vp_ > S(0)) || !(p.ap_ > S(0))) return PlanError::OutOfRange;  // underflow
  }
  p.half_T_ = p.T_ * S(0.5);
  *this = p;
  return PlanError::None;
}

template <class S>
PlanError AxisProfile<S>::plan(S start, S target, const AxisLimits<S>& limits, ProfileShape shape) {
  return build(start, target, limits, shape, false, S(0));
}

template <class S>
PlanError AxisProfile<S>::plan_with_duration(S start, S target, const AxisLimits<S>& limits, ProfileShape shape,
                                             S total_time) {
  return build(start, target, limits, shape, true, total_time);
}

template <class S>
void AxisProfile<S>::half(S t, S& s, S& v, S& a) const {
  if (t < Ta_) {
    if (t < Tj_) {  // jerk-up (S-curve only)
      a = J_ * t;
      v = J_ * t * t * S(0.5);
      s = J_ * t * t * t / S(6);
    } else if (t <= Tb_) {  // constant acceleration
      const S u = t - Tj_;
      a = ap_;
      v = v1_ + ap_ * u;
      s = s1_ + u * (v1_ + ap_ * u * S(0.5));
    } else {  // jerk-down, written from the end of the phase
      const S u = Ta_ - t;
      a = J_ * u;
      v = vp_ - J_ * u * u * S(0.5);
      s = sa_ - u * (vp_ - J_ * u * u / S(6));
    }
  } else {  // cruise
    a = S(0);
    v = vp_;
    s = sa_ + vp_ * (t - Ta_);
  }
  a = clamp_to(a, S(0), ap_);
  v = clamp_to(v, S(0), vp_);
  s = clamp_to(s, S(0), half_dist_);
}

template <class S>
AxisSample<S> AxisProfile<S>::at(S t) const {
  if (!(t > S(0))) return AxisSample<S>{start_, S(0), S(0)};
  if (t >= T_) return AxisSample<S>{target_, S(0), S(0)};
  S s, v, a;
  if (t <= half_T_) {
    half(t, s, v, a);
    return AxisSample<S>{start_ + dir_ * s, dir_ * v, dir_ * a};
  }
  half(T_ - t, s, v, a);
  return AxisSample<S>{target_ - dir_ * s, dir_ * v, -(dir_ * a)};
}

extern template class AxisProfile<float>;
extern template class AxisProfile<double>;

}  // namespace sixdof
