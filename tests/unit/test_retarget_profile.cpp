// Unit tests of the state-to-rest re-targeting planner (platform/retarget_profile.hpp):
// RetargetProfile (one axis, minimum time and fixed duration) and plan_retarget (six
// synchronised axes), against the rest-to-rest AxisProfile, a naive "brake, then
// rest-to-rest" baseline, hand-checked cases and a seeded randomized property test.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>

#include "platform/retarget_profile.hpp"
#include "platform/trajectory.hpp"

// clang-format off
// CppUTest defines a `new` macro: it must come after the standard and Eigen headers.
#include <CppUTest/TestHarness.h>
// clang-format on

using sixdof::AxisLimits;
using sixdof::AxisProfile;
using sixdof::AxisSample;
using sixdof::kAxes;
using sixdof::PlanError;
using sixdof::ProfileShape;
using sixdof::RetargetProfile;
using sixdof::Vector6;

namespace sixdof {
SimpleString StringFrom(PlanError e) { return SimpleString(to_string(e)); }
}  // namespace sixdof

#define EXPECT_CTX(cond, ...)                                                          \
  do {                                                                                 \
    if (!(cond)) FAIL((StringFromFormat(__VA_ARGS__) + " | " + ctx()).asCharString()); \
  } while (0)

namespace {

struct Rng {
  uint64_t s;
  uint64_t next() {
    s ^= s >> 12;
    s ^= s << 25;
    s ^= s >> 27;
    return s * 2685821657736338717ULL;
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double log_uniform(double lo, double hi) { return std::exp(uniform(std::log(lo), std::log(hi))); }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }
};

template <class S>
AxisLimits<S> lim(double v, double a, double j) {
  return AxisLimits<S>{S(v), S(a), S(j)};
}

template <class S>
AxisSample<S> st(double p, double v, double a) {
  return AxisSample<S>{S(p), S(v), S(a)};
}

// Independent time-optimal velocity change (long double): from (v0, a0) to (vc, 0).
// Returns the time; `dist` the distance, by fine numerical integration of the jerk
// pattern (not the planner's closed form).
long double ref_change(long double v0, long double a0, long double vc, long double A, long double J,
                       long double* dist) {
  const long double vs = v0 + a0 * std::fabs(a0) / (2 * J);
  const long double s = vc >= vs ? 1 : -1;
  const long double am = s * a0, dv = s * (vc - v0);
  long double ap = std::sqrt(std::max((2 * J * dv + am * am) / 2, 0.0L)), th = 0;
  if (ap > A) {
    ap = A;
    th = std::max((dv - (2 * A * A - am * am) / (2 * J)) / A, 0.0L);
  }
  const long double t1 = (ap - am) / J, t3 = ap / J;
  if (dist != nullptr) {
    // Exact piecewise integration of the three pieces, forward.
    long double p = 0, v = v0, a = a0;
    const long double durs[] = {t1, th, t3}, jerks[] = {s * J, 0, -s * J};
    for (int k = 0; k < 3; ++k) {
      const long double d = durs[k], j = jerks[k];
      p += v * d + a * d * d / 2 + j * d * d * d / 6;
      v += a * d + j * d * d / 2;
      a += j * d;
    }
    *dist = p;
  }
  return t1 + th + t3;
}

// Naive baseline: brake to rest (time-optimal), then the rest-to-rest S-curve to the target.
template <class S>
double baseline_time(const AxisSample<S>& s0, S target, const AxisLimits<S>& l) {
  long double db = 0;
  const long double tb = ref_change(s0.velocity, s0.acceleration, 0, l.acceleration, l.jerk, &db);
  AxisProfile<double> rr;
  const PlanError e = rr.plan(double(s0.position) + double(db), double(target),
                              lim<double>(double(l.velocity), double(l.acceleration), double(l.jerk)),
                              ProfileShape::SCurve);
  CHECK_EQUAL(PlanError::None, e);
  return double(tb) + rr.duration();
}

// Thorough check of one planned profile: exact start and end, segment structure and
// continuity at every boundary, limits on a dense grid, bounded jerk and acceleration by
// finite differences, and the sampled velocity against the position's difference quotient.
template <class S>
void check_profile(const RetargetProfile<S>& p, const AxisSample<S>& s0, S target, const AxisLimits<S>& l,
                   const char* tag, int idx) {
  const S eps = std::numeric_limits<S>::epsilon();
  const S T = p.duration();
  const S V = l.velocity, A = l.acceleration, J = l.jerk;
  const S scale = std::max({std::fabs(s0.position), std::fabs(target), V * T, std::fabs(target - s0.position),
                            std::numeric_limits<S>::min()});
  const S ep = S(64) * eps * scale, ev = S(64) * eps * (V + A * T), ea = S(64) * eps * (A + J * T);
  auto ctx = [&]() {
    return StringFromFormat("%s #%d p0=%.9g v0=%.9g a0=%.9g pT=%.9g V=%.6g A=%.6g J=%.6g T=%.9g vc=%.9g", tag, idx,
                            double(s0.position), double(s0.velocity), double(s0.acceleration), double(target),
                            double(V), double(A), double(J), double(T), double(p.cruise_velocity()));
  };
  EXPECT_CTX(std::isfinite(T) && T >= S(0), "bad duration");
  for (S t : {S(0), S(-1), -std::numeric_limits<S>::infinity()}) {
    const AxisSample<S> a = p.at(t);
    EXPECT_CTX(a.position == s0.position && a.velocity == s0.velocity && a.acceleration == s0.acceleration,
               "start not exact at t=%g", double(t));
  }
  for (S t : {T, T + S(1), std::numeric_limits<S>::infinity()}) {
    const AxisSample<S> a = p.at(t);
    EXPECT_CTX(a.position == target && a.velocity == S(0) && a.acceleration == S(0), "end not exact at t=%g",
               double(t));
  }
  EXPECT_CTX(std::fabs(p.cruise_velocity()) <= V, "|vc| > V");
  EXPECT_CTX(p.cruise_time() >= S(0), "negative cruise");
  const int n = p.segment_count();
  EXPECT_CTX(n >= 0 && n <= RetargetProfile<S>::kMaxSegments, "segment count %d", n);
  if (n == 0) {
    EXPECT_CTX(s0.position == target && s0.velocity == S(0) && s0.acceleration == S(0), "no segments but moving");
    return;
  }
  // Segments: contiguous in time, jerk exactly 0 or +-J, start values within the limits,
  // the first starts at the state, each ends where the next starts, the last at the target.
  const auto& g0 = p.segment(0);
  EXPECT_CTX(g0.t0 == S(0) && g0.p == s0.position && g0.v == s0.velocity && g0.a == s0.acceleration,
             "first segment not at the start state");
  for (int i = 0; i < n; ++i) {
    const auto& g = p.segment(i);
    EXPECT_CTX(g.duration > S(0), "empty segment %d", i);
    EXPECT_CTX(g.j == S(0) || g.j == J || g.j == -J, "segment %d jerk %.9g", i, double(g.j));
    EXPECT_CTX(std::fabs(g.v) <= V && std::fabs(g.a) <= A, "segment %d starts beyond the limits", i);
    const S u = g.duration;
    const S pe = g.p + u * (g.v + u * (g.a / S(2) + u * g.j / S(6)));
    const S ve = g.v + u * (g.a + u * g.j / S(2));
    const S ae = g.a + u * g.j;
    S np = target, nv = S(0), na = S(0), nt = T;
    if (i + 1 < n) {
      const auto& h = p.segment(i + 1);
      np = h.p, nv = h.v, na = h.a, nt = h.t0;
    }
    EXPECT_CTX(std::fabs(g.t0 + u - nt) <= S(8) * eps * T, "segment %d ends at %.9g, next at %.9g", i,
               double(g.t0 + u), double(nt));
    EXPECT_CTX(std::fabs(pe - np) <= ep, "position seam %.3g after segment %d", double(pe - np), i);
    EXPECT_CTX(std::fabs(ve - nv) <= ev, "velocity seam %.3g after segment %d", double(ve - nv), i);
    EXPECT_CTX(std::fabs(ae - na) <= ea, "acceleration seam %.3g after segment %d", double(ae - na), i);
  }
  // Dense grid: limits and Lipschitz bounds (velocity by A, acceleration by J).
  constexpr int kN = 400;
  AxisSample<S> prev = p.at(S(0));
  S tprev = S(0);
  const S grow = S(1) + S(8) * eps;
  for (int k = 1; k <= kN; ++k) {
    const S t = T * S(k) / S(kN);
    const AxisSample<S> c = p.at(t);
    EXPECT_CTX(std::fabs(c.velocity) <= V && std::fabs(c.acceleration) <= A, "limit exceeded at t=%.9g", double(t));
    const S dt = t - tprev;
    EXPECT_CTX(std::fabs(c.position - prev.position) <= V * dt * grow + S(2) * ep, "position jump at t=%.9g",
               double(t));
    EXPECT_CTX(std::fabs(c.velocity - prev.velocity) <= A * dt * grow + S(2) * ev, "velocity jump at t=%.9g",
               double(t));
    EXPECT_CTX(std::fabs(c.acceleration - prev.acceleration) <= J * dt * grow + S(2) * ea, "jerk beyond J at t=%.9g",
               double(t));
    // Mean velocity over the step against the trapezoid rule: error <= J dt^3/12 plus rounding.
    if (dt > S(0) && sizeof(S) == sizeof(double)) {
      const S mean = (c.position - prev.position) / dt;
      const S trap = (c.velocity + prev.velocity) / S(2) - (c.acceleration - prev.acceleration) * dt / S(12);
      EXPECT_CTX(std::fabs(mean - trap) <= J * dt * dt + S(4) * ep / dt + ev, "dp/dt %.12g vs v %.12g at t=%.9g",
                 double(mean), double(trap), double(t));
    }
    prev = c;
    tprev = t;
  }
}

int g_gaps = 0;  // stretched durations refused (the family's documented gap above the minimum)

// Plans and checks both minimum time and a stretched duration; returns the minimum time.
template <class S>
S plan_and_check(const AxisSample<S>& s0, S target, const AxisLimits<S>& l, const char* tag, int idx,
                 S stretch = S(1.5)) {
  RetargetProfile<S> p;
  const PlanError e = p.plan(s0, target, l);
  if (e != PlanError::None)
    FAIL(StringFromFormat("%s #%d plan: %s", tag, idx, sixdof::to_string(e)).asCharString());
  check_profile(p, s0, target, l, tag, idx);
  const S Tmin = p.duration();
  RetargetProfile<S> q;
  const S T = Tmin * stretch + S(1e-3);
  const PlanError e2 = q.plan_with_duration(s0, target, l, T);
  if (e2 == PlanError::DurationTooShort) {  // the documented gap of the family: no profile lasts exactly T
    ++g_gaps;
    return Tmin;
  }
  if (e2 != PlanError::None)
    FAIL(StringFromFormat("%s #%d plan_with_duration: %s", tag, idx, sixdof::to_string(e2)).asCharString());
  if (q.duration() != T) FAIL(StringFromFormat("%s #%d duration %.9g != %.9g", tag, idx, double(q.duration()), double(T)).asCharString());
  check_profile(q, s0, target, l, tag, idx);
  return Tmin;
}

const AxisLimits<double> kL = lim<double>(0.3, 2.0, 20.0);

}  // namespace

TEST_GROUP(RetargetProfile){};

TEST(RetargetProfile, FromRestReproducesRestToRestSCurve) {
  for (double d : {0.001, 0.01, 0.02, 0.04, 0.1, 0.5, -0.3, -0.005}) {
    AxisProfile<double> rr;
    CHECK_EQUAL(PlanError::None, rr.plan(0.1, 0.1 + d, kL, ProfileShape::SCurve));
    RetargetProfile<double> p;
    CHECK_EQUAL(PlanError::None, p.plan(st<double>(0.1, 0, 0), 0.1 + d, kL));
    DOUBLES_EQUAL(rr.duration(), p.duration(), 1e-12 * rr.duration());
    check_profile(p, st<double>(0.1, 0, 0), 0.1 + d, kL, "rest", 0);
    for (int k = 0; k <= 50; ++k) {  // the same motion, not only the same duration
      const double t = rr.duration() * k / 50.0;
      DOUBLES_EQUAL(rr.at(t).position, p.at(t).position, 1e-12);
      DOUBLES_EQUAL(rr.at(t).velocity, p.at(t).velocity, 1e-10);
    }
    // float too
    AxisProfile<float> rf;
    CHECK_EQUAL(PlanError::None, rf.plan(0.1f, float(0.1 + d), lim<float>(0.3, 2, 20), ProfileShape::SCurve));
    RetargetProfile<float> pf;
    CHECK_EQUAL(PlanError::None, pf.plan(st<float>(0.1, 0, 0), float(0.1 + d), lim<float>(0.3, 2, 20)));
    DOUBLES_EQUAL(double(rf.duration()), double(pf.duration()), 2e-5 * double(rf.duration()));
  }
}

TEST(RetargetProfile, HandComputedCruiseTowardFarTarget) {
  // At cruise 0.3 m/s, a0 = 0, far target: no change phase, cruise, then the stop of
  // 0.3/2 + 2/20 = 0.25 s covering 0.3 * 0.25 / 2 = 0.0375 m.
  RetargetProfile<double> p;
  CHECK_EQUAL(PlanError::None, p.plan(st<double>(0, 0.3, 0), 1.0, kL));
  DOUBLES_EQUAL(0.3, p.cruise_velocity(), 0);
  DOUBLES_EQUAL((1.0 - 0.0375) / 0.3, p.cruise_time(), 1e-12);
  DOUBLES_EQUAL((1.0 - 0.0375) / 0.3 + 0.25, p.duration(), 1e-12);
  CHECK_EQUAL(4, p.segment_count());
  check_profile(p, st<double>(0, 0.3, 0), 1.0, kL, "cruise", 0);
  // Strictly better than braking first.
  CHECK(p.duration() < baseline_time(st<double>(0, 0.3, 0), 1.0, kL) - 0.2);
}

TEST(RetargetProfile, NearTargetOvershootsAndReturns) {
  const AxisSample<double> s0 = st<double>(0, 0.3, 0);
  RetargetProfile<double> p;
  CHECK_EQUAL(PlanError::None, p.plan(s0, 0.01, kL));  // stopping takes 0.0375 m
  CHECK(p.cruise_velocity() < 0);
  double pmax = 0;
  for (int k = 0; k <= 1000; ++k) pmax = std::max(pmax, p.at(p.duration() * k / 1000.0).position);
  DOUBLES_EQUAL(0.0375, pmax, 1e-3);  // the stop distance, roughly: the peak is after the brake
  check_profile(p, s0, 0.01, kL, "overshoot", 0);
  CHECK(p.duration() <= baseline_time(s0, 0.01, kL) + 1e-12);
  plan_and_check(s0, 0.01, kL, "overshoot", 1);
}

TEST(RetargetProfile, MovingAwayFromTarget) {
  const AxisSample<double> s0 = st<double>(0.05, -0.2, -1.0);
  RetargetProfile<double> p;
  CHECK_EQUAL(PlanError::None, p.plan(s0, 0.3, kL));
  CHECK(p.cruise_velocity() > 0);
  double pmin = 1;
  for (int k = 0; k <= 1000; ++k) pmin = std::min(pmin, p.at(p.duration() * k / 1000.0).position);
  CHECK(pmin < 0.05);
  CHECK(p.duration() <= baseline_time(s0, 0.3, kL) + 1e-12);
  plan_and_check(s0, 0.3, kL, "away", 0);
}

TEST(RetargetProfile, NonZeroAccelerationBothSigns) {
  int i = 0;
  for (double a0 : {-2.0, -1.3, -0.2, 0.2, 1.3, 2.0})
    for (double v0 : {-0.2, 0.0, 0.1})
      for (double d : {-0.4, -0.01, 0.0, 0.003, 0.05, 0.6}) {
        const double vs = v0 + a0 * std::fabs(a0) / 40.0;
        if (std::fabs(vs) > 0.3) continue;
        const AxisSample<double> s0 = st<double>(0.02, v0, a0);
        const double Tmin = plan_and_check(s0, 0.02 + d, kL, "a0", i++);
        CHECK(Tmin <= baseline_time(s0, 0.02 + d, kL) * (1 + 1e-12));
      }
  CHECK(i > 80);
}

TEST(RetargetProfile, AtVelocityAndAccelerationLimits) {
  // At +V with a = 0; at +A with v_stop = V exactly (the edge of the feasible states);
  // at -A moving up.
  const double vA = 0.3 - 4.0 / 40.0;
  const AxisSample<double> states[] = {st<double>(0, 0.3, 0), st<double>(0, -0.3, 0), st<double>(0, vA, 2.0),
                                       st<double>(0, 0.3, -2.0), st<double>(0, -vA, -2.0)};
  int i = 0;
  for (const auto& s0 : states)
    for (double d : {-0.5, -0.02, 0.0, 0.02, 0.5}) {
      const double Tmin = plan_and_check(s0, d, kL, "limits", i++);
      CHECK(Tmin <= baseline_time(s0, d, kL) * (1 + 1e-12));
    }
}

TEST(RetargetProfile, ZeroDistanceWithMotion) {
  const AxisSample<double> s0 = st<double>(0.1, 0.15, 0.5);
  RetargetProfile<double> p;
  CHECK_EQUAL(PlanError::None, p.plan(s0, 0.1, kL));
  CHECK(p.cruise_velocity() < 0);  // goes past and comes back
  CHECK(p.duration() > 0);
  check_profile(p, s0, 0.1, kL, "zero", 0);
  plan_and_check(s0, 0.1, kL, "zero", 1, 3.0);
  // At rest at the target: nothing to do; with a duration, hold.
  RetargetProfile<double> q;
  CHECK_EQUAL(PlanError::None, q.plan(st<double>(0.1, 0, 0), 0.1, kL));
  DOUBLES_EQUAL(0, q.duration(), 0);
  CHECK_EQUAL(PlanError::None, q.plan_with_duration(st<double>(0.1, 0, 0), 0.1, kL, 2.0));
  DOUBLES_EQUAL(2.0, q.duration(), 0);
  DOUBLES_EQUAL(0.1, q.at(1.0).position, 0);
}

TEST(RetargetProfile, FixedDurationExactAndWithinLimits) {
  const AxisSample<double> states[] = {st<double>(0, 0.3, 0), st<double>(0, 0.2, 1.0), st<double>(0, -0.1, 0.5),
                                       st<double>(0, 0, 0)};
  int i = 0;
  for (const auto& s0 : states)
    for (double d : {-0.3, 0.001, 0.05, 0.4})
      for (double f : {1.0, 1.0 + 1e-9, 1.01, 1.3, 2.0, 10.0}) plan_and_check(s0, d, kL, "fixed", i++, f);
  // Formerly the gap: cruising at V, 1 % more time than the minimum: the cruise at V is kept,
  // shortened, and the stop stretched with a lower peak deceleration; with twice the time, a
  // slower cruise.
  RetargetProfile<double> g;
  CHECK_EQUAL(PlanError::None, g.plan(states[0], 0.05, kL));
  const double Tg = g.duration();
  CHECK_EQUAL(PlanError::None, g.plan_with_duration(states[0], 0.05, kL, Tg * 1.01 + 1e-3));
  DOUBLES_EQUAL(Tg * 1.01 + 1e-3, g.duration(), 0);
  DOUBLES_EQUAL(0.3, g.cruise_velocity(), 0);
  check_profile(g, states[0], 0.05, kL, "stretched stop", 0);
  CHECK_EQUAL(PlanError::None, g.plan_with_duration(states[0], 0.05, kL, Tg * 2));
  CHECK(g.cruise_velocity() > 0 && g.cruise_velocity() < 0.3);
  // Exactly the minimum time reproduces the minimum-time plan.
  RetargetProfile<double> p, q;
  CHECK_EQUAL(PlanError::None, p.plan(states[1], 0.05, kL));
  CHECK_EQUAL(PlanError::None, q.plan_with_duration(states[1], 0.05, kL, p.duration()));
  DOUBLES_EQUAL(p.cruise_velocity(), q.cruise_velocity(), 0);
}

TEST(RetargetProfile, SixAxesEndTogether) {
  std::array<AxisSample<double>, kAxes> s{};
  std::array<AxisLimits<double>, kAxes> l{};
  Vector6<double> target;
  const double v[] = {0.3, -0.1, 0.0, 0.5, -0.6, 0.2};
  const double a[] = {0.0, 1.0, -1.5, 2.0, 3.0, 0.0};
  const double d[] = {0.05, -0.02, 0.0, 0.1, 0.2, -0.3};
  for (unsigned i = 0; i < 6; ++i) {
    l[i] = i < 3 ? lim<double>(0.3, 2.0, 20.0) : lim<double>(0.6, 4.0, 40.0);
    s[i] = st<double>(0.01 * i, v[i], a[i]);
    target(int(i)) = 0.01 * i + d[i];
  }
  std::array<RetargetProfile<double>, kAxes> out{};
  int err = 99;
  CHECK_EQUAL(PlanError::None, sixdof::plan_retarget(s, target, l, out, &err));
  CHECK_EQUAL(-1, err);
  double T = 0;
  for (unsigned i = 0; i < 6; ++i) {
    RetargetProfile<double> alone;
    CHECK_EQUAL(PlanError::None, alone.plan(s[i], target(int(i)), l[i]));
    T = std::max(T, alone.duration());
  }
  for (unsigned i = 0; i < 6; ++i) {
    DOUBLES_EQUAL(T, out[i].duration(), 0);
    check_profile(out[i], s[i], target(int(i)), l[i], "six", int(i));
  }
  // An axis formerly in the gap (cruising at V, the others' T 1 % longer): T is not raised.
  {
    std::array<AxisSample<double>, kAxes> s2{};
    Vector6<double> t2 = Vector6<double>::Zero();
    const AxisLimits<double> lx = lim<double>(0.3, 2.0, 20.0);
    std::array<AxisLimits<double>, kAxes> l2{};
    for (unsigned i = 0; i < 6; ++i) l2[i] = lx;
    RetargetProfile<double> a0p, a1p;
    s2[0] = st<double>(0, 0.3, 0);  // minimum 0.2917 s for 0.05 m
    t2(0) = 0.05;
    CHECK_EQUAL(PlanError::None, a0p.plan(s2[0], 0.05, lx));
    // Axis 1 from rest, its minimum 1 % above axis 0's: axis 0 has no profile of that time.
    double lo = 0, hi = 0.2;
    for (int k = 0; k < 100; ++k) {
      const double mid = 0.5 * (lo + hi);
      a1p.plan(st<double>(0, 0, 0), mid, lx);
      (a1p.duration() < a0p.duration() * 1.01 + 1e-3 ? lo : hi) = mid;
    }
    t2(1) = hi;
    std::array<RetargetProfile<double>, kAxes> o2{};
    CHECK_EQUAL(PlanError::None, sixdof::plan_retarget(s2, t2, l2, o2, &err));
    RetargetProfile<double> a1m;
    CHECK_EQUAL(PlanError::None, a1m.plan(st<double>(0, 0, 0), hi, lx));
    DOUBLES_EQUAL(a1m.duration(), o2[0].duration(), 0);
    for (unsigned i = 0; i < 6; ++i) {
      DOUBLES_EQUAL(o2[0].duration(), o2[i].duration(), 0);
      check_profile(o2[i], s2[i], t2(int(i)), lx, "gap", int(i));
    }
  }
  // Errors name the axis and leave out unchanged.
  s[4].velocity = std::nan("");
  CHECK_EQUAL(PlanError::NonFiniteInput, sixdof::plan_retarget(s, target, l, out, &err));
  CHECK_EQUAL(4, err);
  DOUBLES_EQUAL(T, out[0].duration(), 0);
}

template <class S>
void randomized(uint64_t seed, int count) {
  Rng r{seed};
  int planned = 0;
  g_gaps = 0;
  for (int k = 0; k < count; ++k) {
    const double V = r.log_uniform(0.05, 2.0), A = r.log_uniform(0.2, 20.0), J = r.log_uniform(2.0, 400.0);
    const AxisLimits<S> l = lim<S>(V, A, J);
    double a0 = r.chance(0.2) ? 0.0 : r.uniform(-A, A);
    double v0 = r.chance(0.2) ? 0.0 : r.uniform(-V, V);
    if (r.chance(0.05)) v0 = r.chance(0.5) ? V : -V;
    if (r.chance(0.05)) a0 = r.chance(0.5) ? A : -A;
    const double vs = v0 + a0 * std::fabs(a0) / (2 * J);
    if (std::fabs(vs) > V) {  // must pass V: planned with V raised to |v_stop|, and within that
      RetargetProfile<S> p;
      const AxisSample<S> s0 = st<S>(0, v0, a0);
      const S target = S((r.chance(0.5) ? -1 : 1) * r.log_uniform(1e-4, 1.0));
      CHECK_EQUAL(PlanError::None, p.plan(s0, target, l));
      check_profile(p, s0, target, lim<S>(std::fabs(vs) * (1 + 1e-5), A, J), "raised V", k);
      continue;
    }
    const double p0 = r.uniform(-0.5, 0.5);
    const double d = r.chance(0.05) ? 0.0 : (r.chance(0.5) ? -1 : 1) * r.log_uniform(1e-5, 3.0);
    const AxisSample<S> s0 = st<S>(p0, v0, a0);
    const S target = S(p0 + d);
    const S Tmin = plan_and_check(s0, target, l, sizeof(S) == 4 ? "random float" : "random double", k,
                                  S(1) + S(r.log_uniform(1e-6, 4.0)));
    // Not slower than braking first (computed in double from the same float state).
    const double base = baseline_time(s0, target, l);
    if (!(double(Tmin) <= base * (1 + 1e-9) + (sizeof(S) == 4 ? 1e-5 * base : 0.0)))
      FAIL(StringFromFormat("#%d slower than brake-then-move: %.9g > %.9g", k, double(Tmin), base).asCharString());
    ++planned;
  }
  CHECK(planned > count / 2);
  // The gap is the exception (durations just above the minimum of an axis that must slow down).
  if (!(g_gaps * 10 < planned)) FAIL(StringFromFormat("%d of %d stretched plans refused", g_gaps, planned).asCharString());
}

// How much longer than the slowest axis's minimum the synchronised duration is, over randomized
// six-axis states (random limits per axis, some axes cruising at their limit): printed, and bounded.
template <class S>
void sync_overshoot(uint64_t seed, int count, double max_bound, double mean_bound) {
  Rng r{seed};
  double worst = 1, sum = 0;
  int n = 0, raised = 0;
  for (int k = 0; k < count; ++k) {
    std::array<AxisSample<S>, kAxes> s{};
    std::array<AxisLimits<S>, kAxes> l{};
    Vector6<S> target;
    for (unsigned i = 0; i < kAxes; ++i) {
      const double V = r.log_uniform(0.05, 2.0), A = r.log_uniform(0.2, 20.0), J = r.log_uniform(2.0, 400.0);
      l[i] = lim<S>(V, A, J);
      double v0 = r.chance(0.3) ? (r.chance(0.5) ? V : -V) : r.uniform(-V, V);
      double a0 = r.chance(0.3) ? 0.0 : r.uniform(-A, A);
      const double vs = v0 + a0 * std::fabs(a0) / (2 * J);
      if (std::fabs(vs) > V) a0 = 0;
      if (std::fabs(v0 + a0 * std::fabs(a0) / (2 * J)) > V) v0 = 0;
      const double p0 = r.uniform(-0.5, 0.5);
      s[i] = st<S>(p0, v0, a0);
      target(int(i)) = S(p0 + (r.chance(0.5) ? -1 : 1) * r.log_uniform(1e-4, 1.0));
    }
    std::array<RetargetProfile<S>, kAxes> out{};
    int err = 0;
    const PlanError e = sixdof::plan_retarget(s, target, l, out, &err);
    if (e != PlanError::None) FAIL(StringFromFormat("#%d axis %d: %s", k, err, sixdof::to_string(e)).asCharString());
    double Tmin = 0;
    for (unsigned i = 0; i < kAxes; ++i) {
      RetargetProfile<S> p;
      CHECK_EQUAL(PlanError::None, p.plan(s[i], target(int(i)), l[i]));
      Tmin = std::max(Tmin, double(p.duration()));
    }
    const double ratio = double(out[0].duration()) / Tmin;
    if (ratio > 1) ++raised;
    worst = std::max(worst, ratio);
    sum += ratio;
    ++n;
    for (unsigned i = 0; i < kAxes; ++i) {
      if (out[i].duration() != out[0].duration()) FAIL("axes do not end together");
      if (k % 16 == 0) check_profile(out[i], s[i], target(int(i)), l[i], "sync", k);
    }
  }
  std::printf("\n  sync overshoot (%s, %d updates): T / max Tmin  max %.6f  mean %.8f  raised %d\n",
              sizeof(S) == 4 ? "float" : "double", n, worst, sum / n, raised);
  CHECK(worst <= max_bound);
  CHECK(sum / n <= mean_bound);
}

TEST(RetargetProfile, SynchronisedDurationOvershoot) {
  sync_overshoot<double>(0x5ca1ab1eu, 3000, 1.05, 1.001);
  sync_overshoot<float>(0xfeedu, 3000, 1.05, 1.001);
}

TEST(RetargetProfile, RandomizedDouble) { randomized<double>(0x5eed1234u, 3000); }
TEST(RetargetProfile, RandomizedFloat) { randomized<float>(0xf10a7u, 3000); }

TEST(RetargetProfile, StatesSampledFromRestToRestMoves) {
  // Mid-move states of real S-curve moves (what the firmware re-plans from), new targets.
  Rng r{77};
  const AxisLimits<float> l = lim<float>(0.24, 0.5, 5.0);  // the firmware's planning limits of x
  for (int k = 0; k < 500; ++k) {
    AxisProfile<float> m;
    CHECK_EQUAL(PlanError::None, m.plan(float(r.uniform(-0.1, 0.1)), float(r.uniform(-0.1, 0.1)), l,
                                        ProfileShape::SCurve));
    const AxisSample<float> s0 = m.at(m.duration() * float(r.uniform(0, 1)));
    plan_and_check(s0, float(r.uniform(-0.1, 0.1)), l, "sampled", k, float(r.uniform(1, 3)));
  }
}

TEST(RetargetProfile, Errors) {
  RetargetProfile<double> p;
  CHECK_EQUAL(PlanError::None, p.plan(st<double>(0, 0.1, 0), 0.2, kL));
  const double T0 = p.duration();
  const double nan = std::nan(""), inf = std::numeric_limits<double>::infinity();
  CHECK_EQUAL(PlanError::NonFiniteInput, p.plan(st<double>(nan, 0, 0), 0.2, kL));
  CHECK_EQUAL(PlanError::NonFiniteInput, p.plan(st<double>(0, inf, 0), 0.2, kL));
  CHECK_EQUAL(PlanError::NonFiniteInput, p.plan(st<double>(0, 0, nan), 0.2, kL));
  CHECK_EQUAL(PlanError::NonFiniteInput, p.plan(st<double>(0, 0, 0), nan, kL));
  CHECK_EQUAL(PlanError::NonFiniteInput, p.plan_with_duration(st<double>(0, 0, 0), 0.2, kL, nan));
  CHECK_EQUAL(PlanError::InvalidLimits, p.plan(st<double>(0, 0, 0), 0.2, lim<double>(0, 2, 20)));
  CHECK_EQUAL(PlanError::InvalidLimits, p.plan(st<double>(0, 0, 0), 0.2, lim<double>(0.3, -2, 20)));
  CHECK_EQUAL(PlanError::InvalidLimits, p.plan(st<double>(0, 0, 0), 0.2, lim<double>(0.3, 2, inf)));
  CHECK_EQUAL(PlanError::InvalidLimits, p.plan(st<double>(0, 0, 0), 0.2, lim<double>(0.3, 2, nan)));
  CHECK_EQUAL(PlanError::OutOfRange, p.plan(st<double>(0, 0.31, 0), 0.2, kL));
  CHECK_EQUAL(PlanError::OutOfRange, p.plan(st<double>(0, 0, -2.01), 0.2, kL));
  CHECK_EQUAL(PlanError::OutOfRange, p.plan(st<double>(-1e308, 0, 0), 1e308, kL));
  CHECK_EQUAL(PlanError::DurationTooShort, p.plan_with_duration(st<double>(0, 0.1, 0), 0.2, kL, T0 * 0.999));
  CHECK_EQUAL(PlanError::DurationTooShort, p.plan_with_duration(st<double>(0, 0.1, 0), 0.2, kL, -1.0));
  DOUBLES_EQUAL(T0, p.duration(), 0);  // unchanged by every failed plan
  // v_stop = 0.25 + 2^2/40 = 0.35 > V: no jerk-limited motion stays below V; planned with V raised to 0.35,
  // the velocity peaks there as a0 reaches 0 and the profile ends at rest on the target.
  RetargetProfile<double> raised;
  CHECK_EQUAL(PlanError::None, raised.plan(st<double>(0, 0.25, 2.0), 0.2, kL));
  double peak = 0;
  for (int k = 0; k <= 2000; ++k) peak = std::fmax(peak, raised.at(raised.duration() * k / 2000.0).velocity);
  DOUBLES_EQUAL(0.35, peak, 1e-4);
  check_profile(raised, st<double>(0, 0.25, 2.0), 0.2, lim<double>(0.35 * (1 + 1e-9), 2.0, 20.0), "raised", 0);
  DOUBLES_EQUAL(0.2, p.target(), 0);
  // Within the slack: accepted, clamped to the limit.
  CHECK_EQUAL(PlanError::None, p.plan(st<double>(0, 0.3 * (1 + 1e-15), 0), 0.2, kL));
  DOUBLES_EQUAL(0.3, p.at(0).velocity, 0);
}
