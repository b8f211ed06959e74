// Jerk-limited state-to-rest profile of one axis, for re-targeting a move in motion:
// from the current reference state (p0, v0, a0) to a target pT at rest (v = 0,
// a = 0), with |j| <= J, |a| <= A, |v| <= V, velocity and acceleration continuous
// (the profile starts exactly at the given state), and plan_retarget() below
// synchronising six axes (they all finish at the same time T).
//
// SI units as in axis_profile.hpp (m or rad, s, m/s, m/s^2, m/s^3).
//
// Profile family. Every profile is
//   1. a velocity change from (v0, a0) to (vc, 0): the time-optimal jerk-limited one
//      (a jerk ramp, optionally a segment at constant acceleration +-A, a ramp back to
//      a = 0). Its direction is that of vc - v_stop, where v_stop = v0 + a0|a0|/(2J)
//      is the velocity reached by only zeroing a0: when vc lies beyond v_stop the
//      acceleration first grows further (or, for a0 of the other sign, passes through
//      zero); when zeroing a0 alone would overshoot vc, the acceleration goes the
//      other way;
//   2. a cruise at vc for tc >= 0;
//   3. the standard jerk-limited stop from (vc, 0) to rest (the second half of an
//      S-curve), ending exactly at the target.
// vc may have either sign: the opposite one of the remaining distance when the axis
// cannot stop in time (overshoot and come back), or of v0 when it moves away. So a
// profile is at most 3 + 1 + 3 = 7 constant-jerk segments, stored with their start
// time, position, velocity, acceleration and jerk: at() is a short search and a cubic.
//
// plan(): the shortest time within this family. Let d(vc) be the distance covered with
// zero cruise. d is NOT monotone: it increases on the branch beyond v_stop (away from 0),
// but on the branch towards 0 a small slow-down first lengthens the move (d has a bump
// there). The remaining distance D = pT - p0 is covered by cruising at +V (D >= d(V))
// or -V (D <= d(-V)); otherwise vc is a root of d(vc) = D, searched on [v_stop, +-V]
// (beyond v_stop) when D is past d(v_stop), else on the other side of v_stop, by a
// safeguarded Newton iteration in the change's duration z (d(z) is a low-degree polynomial in
// the change's peak, or in vc once the peak is A; exactly quadratic when both the change and
// the stop reach A): each step is the nearer root of the local quadratic (f, f', f''), kept
// only when strictly inside the bracket and shrinking fast enough, else a bisection; stopped
// at a residual of 4 eps (|D| + |d(v_stop)|) or after at most kIterations steps (typically 2-3).
//
// plan_with_duration(T): a profile lasting exactly T and covering exactly D. First, when the
// minimum-time profile cruises (tc* > 0) and T - Tmin <= tc*: keep vc*, shorten the cruise to
// tc* - (T - Tmin) and stretch the stop to Ts_min + 2 (T - Tmin) with a lower peak deceleration
// ap = 2|vc*| / (Ts + sqrt(Ts^2 - 4|vc*|/J)) (closed form; jerks still +-J or 0). This closes the
// former gap just above the minimum of an axis that cruises (e.g. at V). Otherwise the family
// with a lowered cruise: mirror so that vc* >= 0; for 0 <= u <= vc*, Tz(u) = duration with zero
// cruise, F(u) = d(u) + u (T - Tz(u)) - D; F(vc*) = vc* (T - Tmin) >= 0, F(0) <= 0; a safeguarded
// Newton iteration (analytic F') on [0, vc*], points with Tz > T counted on the low side. When
// no root is found (the distance residual is checked) the duration is refused with
// DurationTooShort although T > Tmin: a remaining, rarer gap (an axis that must slow below its
// current velocity and has no cruise to give up). plan_retarget() then searches the smallest
// common duration that every axis can last (T0 (1 + 2^k/64), then kRetargetRefine bisection
// steps). vc* = 0 (D = d(0)): brake to rest and hold at the target.
//
// What it does not do (be honest about the difference with Ruckig, which is
// time-optimal for general state-to-state motion with target velocities and
// accelerations and handles states beyond the limits by a braking pre-phase):
//   - the target is always at rest (no target velocity or acceleration);
//   - plan() is time-optimal within the family above, not proven time-optimal in
//     general; the tests check it is never slower than "brake to rest, then the
//     rest-to-rest S-curve to the target", and strictly faster when cruising towards
//     the target;
//   - no position limits: an overshoot-and-return may leave the interval [p0, pT];
//   - states outside the limits are refused, not brought back (see below).
//
// Validation, with slack = 64 epsilon (relative):
//   - p0, v0, a0, pT, total_time not finite -> NonFiniteInput;
//   - V, A or J not finite and > 0 -> InvalidLimits;
//   - |v0| > V (1 + slack), |a0| > A (1 + slack), or pT - p0 overflows, or a non-finite
//     plan -> OutOfRange;
//   - |v_stop| > V (a state from which any jerk-limited motion must pass V: a0 pushes the
//     velocity past V before it can be zeroed, as a trapezoid's reference just before its
//     cruise) is planned with V raised to |v_stop| for that axis, at most A^2/(2J) above V;
//   - total_time below the minimum time -> DurationTooShort; also, above the minimum, a
//     total_time that no profile of the family lasts (see plan_with_duration above).
// Within the slack, v0 and a0 are clamped to +-V, +-A before planning (a change of a
// few ulps; at(t <= 0) returns that clamped state). On any error the profile is
// unchanged.
//
// Rounding policy (as axis_profile.hpp): the planned jerks are exactly +-J or 0, the
// planned peak accelerations <= A and |vc| <= V (shaved with min()); at() keeps each
// sample within |v| <= V and |a| <= A (V the raised one above, when it was raised). The
// end is exact: the stop phase is placed from the target backwards, at(t >= duration())
// returns exactly (target, 0, 0), and the only seam is the position at the start of the
// stop phase (the residual of the root finder: a few ulps of the distance).
//
// No heap, no exceptions, no RTTI, no virtuals; float-safe (no double for S = float).
// Explicitly instantiated for float and double in platform/src/retarget_profile.cpp.
#pragma once

#include <array>
#include <cmath>
#include <limits>

#include "platform/axis_profile.hpp"
#include "platform/types.hpp"

namespace sixdof {

template <class S>
class RetargetProfile {
 public:
  static constexpr int kMaxSegments = 8;
  /// Bound on the safeguarded Newton steps of both solves (typically 2-3 are taken).
  static constexpr int kIterations = std::numeric_limits<S>::digits > 30 ? 48 : 24;

  /// One constant-jerk piece: from time t0 for `duration`, starting at (p, v, a) with jerk j.
  struct Segment {
    S t0;
    S duration;
    S p, v, a, j;
  };

  /// A default profile holds position 0 at rest, duration 0.
  RetargetProfile() = default;

  /// Shortest move (within the family above) from `state` to `target` at rest.
  PlanError plan(const AxisSample<S>& state, S target, const AxisLimits<S>& limits);

  /// The same end, lasting exactly total_time (>= the minimum time), within the limits.
  PlanError plan_with_duration(const AxisSample<S>& state, S target, const AxisLimits<S>& limits, S total_time);

  /// State at t seconds after the plan: t <= 0 (or NaN) the start state, t >= duration()
  /// exactly the target at rest.
  AxisSample<S> at(S t) const;

  S duration() const { return T_; }
  S target() const { return target_; }
  const AxisSample<S>& start() const { return start_; }
  S cruise_velocity() const { return vc_; }  ///< signed, |vc| <= V
  S cruise_time() const { return tc_; }
  int segment_count() const { return n_; }
  /// Segment i, 0 <= i < segment_count() (precondition, not checked).
  const Segment& segment(int i) const { return seg_[static_cast<unsigned>(i)]; }

 private:
  // Time-optimal change from (v0, a0) to (vc, 0): first ramp of jerk j1 for t1, constant
  // acceleration ap (signed) for t2, ramp of jerk -j1 for t3; T = t1 + t2 + t3 and the
  // signed distance covered.
  struct Change {
    S j1, ap, t1, t2, t3, T, dist;
  };
  // The minimum-time solution.
  struct Solution {
    S vc, tc, T;  // T: the duration (0 when not yet known)
  };

  static bool positive_finite(S x) { return std::isfinite(x) && x > S(0); }
  static S abs_of(S x) { return x < S(0) ? -x : x; }
  static S min_of(S a, S b) { return b < a ? b : a; }
  static S clamp_to(S x, S lo, S hi) { return x < lo ? lo : (x > hi ? hi : x); }
  static S slack() { return S(64) * std::numeric_limits<S>::epsilon(); }

  static Change change(S v0, S a0, S vc, S A, S J);
  // One axis's start state (clamped) and limits: the zero-cruise distance and duration d(vc), Tz(vc).
  // Zero-cruise distance and duration at vc, their derivatives in vc (dd, dt), the change time tc
  // and the first two derivatives of the distance in the change time (dz, dz2).
  struct Zero {
    S dist, time, dd, dt, tc, dz, dz2;
  };
  struct Axis {
    S v0, a0, A, J;
    Zero zero_cruise(S vc) const;
    S vc_at(S z, S s) const;  // vc on the branch of direction s whose change lasts z
  };
  // Safeguarded Newton root finder on a bracket (see the header comment).
  template <class Eval>
  static S solve(const Eval& eval, S lo, S hi, S x, S f, S df, S d2, S ftol, S xtol);
  static Solution minimum_time(const Axis& ax, S D, S V);
  // A profile lasting exactly T > Tmin from the minimum-time `sol`: false when none is found.
  static bool stretch(const Axis& ax, S D, S V, S T, S Tmin, Solution& sol, S& stop_peak);
  // `minimum`: this state's minimum-time plan when already known (plan_retarget), else null.
  PlanError build(const AxisSample<S>& state, S target, const AxisLimits<S>& limits, bool fixed_time, S total_time,
                  const RetargetProfile* minimum = nullptr);
  template <class T>
  friend PlanError plan_retarget(const std::array<AxisSample<T>, kAxes>& state, const Vector6<T>& target,
                                 const std::array<AxisLimits<T>, kAxes>& limits,
                                 std::array<RetargetProfile<T>, kAxes>& out, int* error_axis);

  std::array<Segment, kMaxSegments> seg_{};
  int n_ = 0;
  AxisSample<S> start_{S(0), S(0), S(0)};
  S target_ = S(0);
  S T_ = S(0);
  S vc_ = S(0);
  S tc_ = S(0);
  S V_ = S(0);
  S A_ = S(0);
};

/// Bound on the probes of plan_retarget's search for a feasible common duration above a gap
/// (T0 (1 + 2^k / 64), k = 0, 1, ...).
constexpr int kRetargetRaises = 32;
/// Bisection steps of plan_retarget between the last refused and the first feasible duration.
constexpr int kRetargetRefine = 10;

/// Six synchronised state-to-rest profiles: the axis with the longest minimum time sets T,
/// every other axis is planned with plan_with_duration(T). When an axis has no profile of the
/// family lasting exactly T (DurationTooShort although T is above its minimum), the smallest
/// feasible common T is searched (raises T/64, 2T/64, ... then a bisection): the common
/// duration can then exceed the slowest axis's minimum, by little. On error `out` is unchanged
/// and *error_axis (when error_axis is not null) names the first failing axis; on success
/// it is -1.
template <class S>
PlanError plan_retarget(const std::array<AxisSample<S>, kAxes>& state, const Vector6<S>& target,
                        const std::array<AxisLimits<S>, kAxes>& limits, std::array<RetargetProfile<S>, kAxes>& out,
                        int* error_axis);

// ---------------------------------------------------------------------------

template <class S>
typename RetargetProfile<S>::Change RetargetProfile<S>::change(S v0, S a0, S vc, S A, S J) {
  using std::sqrt;
  const S two_J = S(2) * J;
  const S v_stop = v0 + a0 * abs_of(a0) / two_J;
  const S s = vc >= v_stop ? S(1) : S(-1);
  // Mirrored so that the change goes up: a0m -> ap >= max(a0m, 0) -> 0.
  const S a0m = s * a0;
  const S dv = s * (vc - v0);
  S ap2 = (two_J * dv + a0m * a0m) * S(0.5);
  if (ap2 < S(0)) ap2 = S(0);
  S ap = sqrt(ap2);
  S th = S(0);
  if (ap > A) {
    ap = A;
    th = (dv - (S(2) * A * A - a0m * a0m) / two_J) / A;
    if (th < S(0)) th = S(0);
  }
  if (ap < a0m) ap = a0m;  // rounding only (a0m <= A)
  Change c{};
  c.j1 = s * J;
  c.ap = s * ap;
  c.t1 = (ap - a0m) / J;
  c.t2 = th;
  c.t3 = ap / J;
  c.T = c.t1 + c.t2 + c.t3;
  // Distance: the first ramp from the start, the constant part, the last ramp from the
  // end state (vc, 0) backwards (distance of a ramp of jerk j ending at (vc, 0): vc t + j t^3/6).
  const S t1 = c.t1;
  const S x1 = t1 * (v0 + t1 * (a0 * S(0.5) + t1 * c.j1 / S(6)));
  const S v1 = v0 + t1 * (a0 + t1 * c.j1 * S(0.5));
  const S x2 = c.t2 * (v1 + c.t2 * c.ap * S(0.5));
  const S x3 = c.t3 * (vc - c.t3 * c.t3 * c.j1 / S(6));
  c.dist = x1 + x2 + x3;
  return c;
}

template <class S>
template <class Eval>
S RetargetProfile<S>::solve(const Eval& eval, S lo, S hi, S x, S f, S df, S d2, S ftol, S xtol) {
  S best = x, f_best = abs_of(f);
  bool have = true;                       // f, df known at x
  S dx_old = abs_of(hi - lo), dx = dx_old;  // the last two step lengths
  for (int i = 0; i < kIterations && f_best > ftol && abs_of(hi - lo) > xtol; ++i) {
    S xn = lo + (hi - lo) * S(0.5);
    if (have && std::isfinite(df) && df != S(0) && !(abs_of(S(2) * f) > abs_of(dx_old * df))) {
      // The nearer root of the local quadratic f + df h + d2 h^2 / 2 (Newton when d2 = 0 or the
      // quadratic has no root), kept when strictly inside the bracket.
      using std::sqrt;
      const S disc = df * df - S(2) * f * d2;
      const S den = disc > S(0) ? df + (df < S(0) ? -sqrt(disc) : sqrt(disc)) : df;
      const S w = x - S(2) * f / (disc > S(0) ? den : S(2) * df);
      if ((w > lo && w < hi) || (w < lo && w > hi)) xn = w;
    }
    dx_old = dx;
    dx = abs_of(xn - x);
    x = xn;
    have = eval(x, f, df, d2);
    if (!have) {  // the lo side, without a value
      lo = x;
      continue;
    }
    if (abs_of(f) < f_best) {
      best = x;
      f_best = abs_of(f);
    }
    if (f < S(0))
      lo = x;
    else
      hi = x;
  }
  return best;
}

template <class S>
typename RetargetProfile<S>::Zero RetargetProfile<S>::Axis::zero_cruise(S vc) const {
  const Change c1 = change(v0, a0, vc, A, J);
  const Change c3 = change(vc, S(0), S(0), A, J);
  Zero z{};
  z.dist = c1.dist + c3.dist;
  z.time = c1.T + c3.T;
  // Derivatives (see the header): d/dvc of the stop's distance and time, of the change's (singular
  // where the change's peak is 0, at v_stop with a0 <= 0 mirrored), and d dist / d (change time).
  const S two_J = S(2) * J;
  const S stop_dd = c3.ap != S(0) ? -vc / c3.ap + abs_of(c3.ap) / two_J : S(0);
  const S stop_dt = c3.ap != S(0) ? S(-1) / c3.ap : S(0);
  const S inf = std::numeric_limits<S>::infinity();
  z.dd = c1.ap != S(0) ? vc / c1.ap + abs_of(c1.ap) / two_J + stop_dd : inf;
  z.dt = c1.ap != S(0) ? S(1) / c1.ap + stop_dt : inf;
  z.dz = vc + c1.ap * abs_of(c1.ap) / two_J + c1.ap * stop_dd;
  z.tc = c1.T;
  // d/dz of dz: the change's peak grows at J/2 per unit of z while below A (else vc grows at A).
  const S stop_d2 = c3.ap == S(0) ? S(0) : (c3.t2 > S(0) ? S(1) : S(0.75)) / -c3.ap;  // d stop_dd / dvc
  S dz2 = c1.ap + c1.ap * c1.ap * stop_d2;
  if (!(c1.t2 > S(0))) dz2 += (c1.ap + (c1.j1 > S(0) ? J : -J) * stop_dd) * S(0.5);
  z.dz2 = dz2;
  return z;
}

template <class S>
S RetargetProfile<S>::Axis::vc_at(S z, S s) const {
  const S a0m = s * a0;
  const S zt = (S(2) * A - a0m) / J;  // change time where the peak reaches A
  if (z <= zt) {
    S ap = (J * z + a0m) * S(0.5);
    const S ap_min = a0m > S(0) ? a0m : S(0);
    if (ap < ap_min) ap = ap_min;
    return v0 + s * (ap * ap - a0m * a0m * S(0.5)) / J;
  }
  return v0 + s * (A * (z - zt) + (S(2) * A * A - a0m * a0m) / (S(2) * J));
}

template <class S>
typename RetargetProfile<S>::Solution RetargetProfile<S>::minimum_time(const Axis& ax, S D, S V) {
  // d(vc) increases on the branch beyond v_stop away from 0 and may have a bump on the branch
  // through 0 (slowing down first lengthens the move), so the root is searched on the branch
  // holding it: beyond v_stop when D is past d(v_stop), else on the other side.
  const S v_stop = clamp_to(ax.v0 + ax.a0 * abs_of(ax.a0) / (S(2) * ax.J), -V, V);
  const Zero zV = ax.zero_cruise(V);
  if (D >= zV.dist) return Solution{V, (D - zV.dist) / V, zV.time + (D - zV.dist) / V};  // cruise at +V: closed form
  const Zero zmV = ax.zero_cruise(-V);
  if (D <= zmV.dist) return Solution{-V, (zmV.dist - D) / V, zmV.time + (zmV.dist - D) / V};  // cruise at -V: closed form
  const Zero zs = ax.zero_cruise(v_stop);
  // Newton on the change time z (d is smooth in z: polynomial in the change's peak while it is
  // below A, in vc beyond), from the end nearer the root, inside the bracket [z(v_stop), z(+-V)].
  const bool up = D >= zs.dist;
  const S s = up ? S(1) : S(-1);
  const Zero& ze = up ? zV : zmV;
  const S ftol = S(4) * std::numeric_limits<S>::epsilon() * (abs_of(D) + abs_of(zs.dist));
  auto eval = [&](S z, S& f, S& df, S& d2) {
    const Zero r = ax.zero_cruise(ax.vc_at(z, s));
    f = r.dist - D;
    df = r.dz;
    d2 = r.dz2;
    return true;
  };
  const S fs = zs.dist - D, fe = ze.dist - D;
  const bool start_s = abs_of(fs) <= abs_of(fe);
  const S z_lo = up ? zs.tc : ze.tc, z_hi = up ? ze.tc : zs.tc;  // f(z_lo) <= 0 <= f(z_hi)
  const S z = solve(eval, z_lo, z_hi, start_s ? zs.tc : ze.tc, start_s ? fs : fe, start_s ? zs.dz : ze.dz,
                    start_s ? zs.dz2 : ze.dz2,                     ftol, S(4) * std::numeric_limits<S>::epsilon() * (zs.tc + ze.tc));
  S vc = ax.vc_at(z, s);
  if (z == zs.tc) vc = v_stop;
  if (z == ze.tc) vc = s * V;
  return Solution{clamp_to(vc, -V, V), S(0), S(0)};
}

template <class S>
bool RetargetProfile<S>::stretch(const Axis& ax, S D, S V, S T, S Tmin, Solution& sol, S& stop_peak) {
  const S eps = std::numeric_limits<S>::epsilon();
  const S tol = S(1024) * eps;
  // 1. Cruise left at vc*: keep vc*, shorten the cruise by 2 (T - Tmin) and stretch the stop by
  //    as much, with a lower peak deceleration (closed form; see the header comment).
  const S extra = T - Tmin;
  const S u_star = abs_of(sol.vc);
  if (sol.tc > S(0) && extra <= sol.tc && u_star > S(0)) {
    const Change c1 = change(ax.v0, ax.a0, sol.vc, ax.A, ax.J);
    const Change c3min = change(sol.vc, S(0), S(0), ax.A, ax.J);
    const S Ts = c3min.T + S(2) * extra;
    S disc = Ts * Ts - S(4) * u_star / ax.J;
    if (disc < S(0)) disc = S(0);
    using std::sqrt;
    const S ap = min_of(S(2) * u_star / (Ts + sqrt(disc)), ax.A);
    if (ap > S(0)) {
      const Change c3 = change(sol.vc, S(0), S(0), ap, ax.J);
      const S tc = T - c1.T - c3.T;
      const S residual = abs_of(c1.dist + sol.vc * tc + c3.dist - D);
      if (tc >= S(0) && residual <= tol * (abs_of(D) + abs_of(c1.dist) + abs_of(c3.dist) + V * T)) {
        sol = Solution{sol.vc, tc, T};
        stop_peak = ap;
        return true;
      }
    }
  }
  // 2. Lower cruise: u = |vc| in [0, |vc*|], F(u) = sigma (D(u) - D) with D(u) = d(u) + u (T - Tz(u)),
  //    F(vc*) = vc* (T - Tmin) >= 0, F(0) = sigma (d(0) - D) <= 0; points with Tz(u) > T are on the
  //    lo side without a value.
  const S sigma = sol.vc < S(0) ? S(-1) : S(1);
  const Zero z0 = ax.zero_cruise(S(0));
  const Zero zs = ax.zero_cruise(sol.vc);
  auto eval = [&](S u, S& f, S& df, S& d2) {
    d2 = S(0);
    const Zero r = ax.zero_cruise(sigma * u);
    if (r.time > T) return false;
    f = sigma * (r.dist - D) + u * (T - r.time);
    df = r.dd + (T - r.time) - sigma * u * r.dt;
    return true;
  };
  const S ftol = S(4) * eps * (abs_of(D) + abs_of(z0.dist));
  const S f_hi = u_star * extra;
  const S df_hi = zs.dd + (T - zs.time) - sigma * u_star * zs.dt;
  const S u = solve(eval, S(0), u_star, u_star, f_hi, df_hi, S(0), ftol, S(2) * eps * V);
  const Zero zu = ax.zero_cruise(sigma * u);
  const S du = zu.dist;
  S tc = T - zu.time;
  if (tc < S(0)) tc = S(0);  // rounding only
  // No root in the component of {Tz <= T} searched: refuse.
  const S residual = abs_of(du + sigma * u * tc - D);
  if (!(residual <= tol * (abs_of(D) + abs_of(du) + V * T))) return false;
  sol = Solution{sigma * u, tc, T};
  stop_peak = ax.A;
  return true;
}

template <class S>
PlanError RetargetProfile<S>::build(const AxisSample<S>& state, S target, const AxisLimits<S>& limits,
                                    bool fixed_time, S total_time, const RetargetProfile* minimum) {
  const S p0 = state.position;
  if (!std::isfinite(p0) || !std::isfinite(state.velocity) || !std::isfinite(state.acceleration) ||
      !std::isfinite(target))
    return PlanError::NonFiniteInput;
  if (fixed_time && !std::isfinite(total_time)) return PlanError::NonFiniteInput;
  if (!positive_finite(limits.velocity) || !positive_finite(limits.acceleration) || !positive_finite(limits.jerk))
    return PlanError::InvalidLimits;
  const S A = limits.acceleration, J = limits.jerk;
  S V = limits.velocity;
  const S grow = S(1) + slack();
  if (abs_of(state.velocity) > V * grow || abs_of(state.acceleration) > A * grow) return PlanError::OutOfRange;
  const S v0 = clamp_to(state.velocity, -V, V);
  const S a0 = clamp_to(state.acceleration, -A, A);
  // A state whose acceleration cannot be brought to 0 at jerk J before the velocity passes V (a
  // trapezoid's reference just before its cruise: v0 near V, a0 = A) reaches v_stop whatever the plan:
  // V is raised to |v_stop| for this axis, at most A^2 / (2J) above it, rather than the state refused.
  const S v_stop = abs_of(v0 + a0 * abs_of(a0) / (S(2) * J));
  if (v_stop > V * grow) V = v_stop;
  const S D = target - p0;
  if (!std::isfinite(D)) return PlanError::OutOfRange;

  const Axis ax{v0, a0, A, J};
  Solution sol = minimum != nullptr ? Solution{minimum->vc_, minimum->tc_, minimum->T_} : minimum_time(ax, D, V);
  const S Tmin = sol.T > S(0) ? sol.T : ax.zero_cruise(sol.vc).time + sol.tc;
  if (!std::isfinite(Tmin)) return PlanError::OutOfRange;

  S T = Tmin;
  S stop_peak = A;  // peak deceleration of the stop phase
  if (fixed_time && total_time != Tmin) {
    if (!(total_time > Tmin)) return PlanError::DurationTooShort;
    T = total_time;
    if (!stretch(ax, D, V, T, Tmin, sol, stop_peak)) return PlanError::DurationTooShort;
  }

  // Segments: the change forward from the start, the stop backwards from the end.
  RetargetProfile p;
  p.start_ = AxisSample<S>{p0, v0, a0};
  p.target_ = target;
  p.T_ = T;
  p.vc_ = sol.vc;
  p.tc_ = sol.tc;
  p.V_ = V;
  p.A_ = A;
  const Change c1 = change(v0, a0, sol.vc, A, J);
  const Change c3 = change(sol.vc, S(0), S(0), stop_peak, J);
  S t = S(0), pos = p0, vel = v0, acc = a0;
  auto push = [&](S dur, S jerk, S a_end) {
    if (!(dur > S(0))) return;
    p.seg_[static_cast<unsigned>(p.n_++)] = Segment{t, dur, pos, vel, acc, jerk};
    pos += dur * (vel + dur * (acc * S(0.5) + dur * jerk / S(6)));
    vel += dur * (acc + dur * jerk * S(0.5));
    acc = a_end;  // known exactly
    t += dur;
  };
  push(c1.t1, c1.j1, c1.ap);
  push(c1.t2, S(0), c1.ap);
  push(c1.t3, -c1.j1, S(0));
  vel = sol.vc;  // the change ends exactly at (vc, 0)
  acc = S(0);
  S t_stop = T - c3.T;
  if (t_stop < t) t_stop = t;
  push(t_stop - t, S(0), S(0));  // cruise
  t = t_stop;
  pos = target - c3.dist;
  vel = sol.vc;
  acc = S(0);
  push(c3.t1, c3.j1, c3.ap);
  push(c3.t2, S(0), c3.ap);
  push(c3.t3, -c3.j1, S(0));
  for (int i = 0; i < p.n_; ++i) {
    const Segment& g = p.seg_[static_cast<unsigned>(i)];
    if (!std::isfinite(g.t0) || !std::isfinite(g.duration) || !std::isfinite(g.p) || !std::isfinite(g.v) ||
        !std::isfinite(g.a))
      return PlanError::OutOfRange;
  }
  if (!std::isfinite(p.T_) || !std::isfinite(p.tc_)) return PlanError::OutOfRange;
  *this = p;
  return PlanError::None;
}

template <class S>
PlanError RetargetProfile<S>::plan(const AxisSample<S>& state, S target, const AxisLimits<S>& limits) {
  return build(state, target, limits, false, S(0));
}

template <class S>
PlanError RetargetProfile<S>::plan_with_duration(const AxisSample<S>& state, S target, const AxisLimits<S>& limits,
                                                 S total_time) {
  return build(state, target, limits, true, total_time);
}

template <class S>
AxisSample<S> RetargetProfile<S>::at(S t) const {
  if (!(t > S(0))) return start_;
  if (t >= T_ || n_ == 0) return AxisSample<S>{target_, S(0), S(0)};
  int i = n_ - 1;
  while (i > 0 && seg_[static_cast<unsigned>(i)].t0 > t) --i;
  const Segment& g = seg_[static_cast<unsigned>(i)];
  S u = t - g.t0;
  if (u < S(0)) u = S(0);
  if (u > g.duration) u = g.duration;
  const S p = g.p + u * (g.v + u * (g.a * S(0.5) + u * g.j / S(6)));
  const S v = g.v + u * (g.a + u * g.j * S(0.5));
  const S a = g.a + u * g.j;
  return AxisSample<S>{p, clamp_to(v, -V_, V_), clamp_to(a, -A_, A_)};
}

template <class S>
PlanError plan_retarget(const std::array<AxisSample<S>, kAxes>& state, const Vector6<S>& target,
                        const std::array<AxisLimits<S>, kAxes>& limits, std::array<RetargetProfile<S>, kAxes>& out,
                        int* error_axis) {
  std::array<RetargetProfile<S>, kAxes> minimum{};
  S T = S(0);
  for (int i = 0; i < kAxes; ++i) {
    const unsigned k = static_cast<unsigned>(i);
    const PlanError e = minimum[k].plan(state[k], target(i), limits[k]);
    if (e != PlanError::None) {
      if (error_axis != nullptr) *error_axis = i;
      return e;
    }
    if (minimum[k].duration() > T) T = minimum[k].duration();
  }
  // Every axis planned to last T; the slowest keeps its minimum-time plan. DurationTooShort from
  // an axis above its minimum is the family's gap (see the header); other errors are returned.
  auto fit = [&](S Tc, std::array<RetargetProfile<S>, kAxes>& plans, int& axis) {
    for (int i = 0; i < kAxes; ++i) {
      const unsigned k = static_cast<unsigned>(i);
      if (minimum[k].duration() == Tc) {
        plans[k] = minimum[k];
        continue;
      }
      const PlanError e = plans[k].build(state[k], target(i), limits[k], true, Tc, &minimum[k]);
      if (e != PlanError::None) {
        axis = i;
        return e;
      }
    }
    return PlanError::None;
  };
  std::array<RetargetProfile<S>, kAxes> next = minimum;
  int axis = -1;
  PlanError e = fit(T, next, axis);
  if (e == PlanError::DurationTooShort) {
    // A gap at T: find a feasible T above, raising by T/64, 2T/64, 4T/64... (at most
    // kRetargetRaises probes), then bisect between the last refused and the first feasible
    // duration (kRetargetRefine steps), keeping the feasible plans.
    const S T0 = T;
    S step = T0 * S(0.015625), lo = T0, hi = T0;
    std::array<RetargetProfile<S>, kAxes> trial = minimum;
    for (int round = 0; round < kRetargetRaises && e == PlanError::DurationTooShort; ++round) {
      hi = T0 + step;
      e = fit(hi, next, axis);
      if (e == PlanError::DurationTooShort) lo = hi;
      step *= S(2);
    }
    if (e == PlanError::None) {
      for (int k = 0; k < kRetargetRefine; ++k) {
        const S mid = lo + (hi - lo) * S(0.5);
        if (!(mid > lo && mid < hi)) break;
        int a = -1;
        const PlanError em = fit(mid, trial, a);
        if (em == PlanError::None) {
          hi = mid;
          next = trial;
        } else if (em == PlanError::DurationTooShort) {
          lo = mid;
        } else {
          e = em;
          axis = a;
          break;
        }
      }
    }
  }
  if (e != PlanError::None) {
    if (error_axis != nullptr) *error_axis = axis;
    return e;
  }
  out = next;
  if (error_axis != nullptr) *error_axis = -1;
  return PlanError::None;
}

extern template class RetargetProfile<float>;
extern template class RetargetProfile<double>;
extern template PlanError plan_retarget<float>(const std::array<AxisSample<float>, kAxes>&, const Vector6<float>&,
                                               const std::array<AxisLimits<float>, kAxes>&,
                                               std::array<RetargetProfile<float>, kAxes>&, int*);
extern template PlanError plan_retarget<double>(const std::array<AxisSample<double>, kAxes>&, const Vector6<double>&,
                                                const std::array<AxisLimits<double>, kAxes>&,
                                                std::array<RetargetProfile<double>, kAxes>&, int*);

}  // namespace sixdof
