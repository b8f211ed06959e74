// Unit tests of OperatorFrames (platform/operator_frames.hpp): the work frame, tool frame and pivot
// point, in double and float. Hand-computed poses, the exact inverse, the pivot's invariance, and the
// rate maps against finite differences of the pose maps.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <utility>

#include "platform/operator_frames.hpp"
#include "platform/pose.hpp"
#include "platform/random.hpp"

// clang-format off
// CppUTest defines a `new` macro: it must come after the standard and Eigen headers.
#include <CppUTest/TestHarness.h>
// clang-format on

using sixdof::Matrix3;
using sixdof::OperatorFrames;
using sixdof::Rng;
using sixdof::Vector3;
using sixdof::Vector6;

// Fails with a printf-style message (built only on failure).
#define EXPECT_MSG(cond, ...)                                        \
  do {                                                               \
    if (!(cond)) FAIL(StringFromFormat(__VA_ARGS__).asCharString()); \
  } while (0)

namespace {

constexpr double kPi = 3.14159265358979323846;

template <class S>
const char* scalar_name() {
  return sizeof(S) == sizeof(double) ? "double" : "float";
}

template <class S, int N>
Eigen::Matrix<S, N, 1> vec(const double (&v)[N]) {
  Eigen::Matrix<S, N, 1> out;
  for (int i = 0; i < N; ++i) out(i) = S(v[i]);
  return out;
}

// Every component within tol of the expected value; the message names the case and the component.
template <class A, class B>
void expect_near(const A& expected, const B& actual, double tol, const char* what, int n = -1) {
  for (int i = 0; i < expected.size(); ++i) {
    const double e = double(expected(i)), a = double(actual(i));
    EXPECT_MSG(std::fabs(e - a) <= tol, "%s (case %d) [%d]: expected %.17g, got %.17g (|diff| %.3g > %.3g)", what, n, i,
               e, a, std::fabs(e - a), tol);
  }
}

template <class S>
bool same_bits(const Vector6<S>& a, const Vector6<S>& b) {
  return std::memcmp(a.data(), b.data(), sizeof(S) * 6) == 0;
}

template <class S>
Vector6<S> random_pose(Rng& rng, double m, double rad) {
  Vector6<S> p;
  for (int i = 0; i < 3; ++i) p(i) = S(rng.uniform(-m, m));
  for (int i = 3; i < 6; ++i) p(i) = S(rng.uniform(-rad, rad));
  return p;
}
template <class S>
Vector3<S> random_point(Rng& rng, double m) {
  return Vector3<S>(S(rng.uniform(-m, m)), S(rng.uniform(-m, m)), S(rng.uniform(-m, m)));
}
// Random frames within ±0.1 m and ±0.3 rad, pivot within ±0.1 m.
template <class S>
OperatorFrames<S> random_frames(Rng& rng) {
  OperatorFrames<S> f;
  const Vector6<S> work = random_pose<S>(rng, 0.1, 0.3);
  const Vector6<S> tool = random_pose<S>(rng, 0.1, 0.3);
  f.set(work, tool, random_point<S>(rng, 0.1));
  return f;
}

// The tool frame's orientation in the base frame, R_p·R_t, from the platform pose (the pose path only).
template <class S>
Matrix3<S> tool_in_base(const OperatorFrames<S>& f, const Vector6<S>& platform) {
  return sixdof::rotation(platform) * sixdof::rotation(f.tool());
}

// Richardson-extrapolated central difference of g along t at 0: error O(h⁴).
// (Evaluated into T: an Eigen expression of g's temporaries would dangle.)
template <class G, class T = decltype(std::declval<G>()(0.0))>
T derivative(const G& g, double h) {
  const T d1 = (g(h) - g(-h)) / (2 * h);
  const T d2 = (g(h / 2) - g(-h / 2)) / h;
  return (4 * d2 - d1) / 3;
}

template <class S>
struct Tol;
template <>
struct Tol<double> {
  static constexpr double hand = 1e-15, round_trip = 1e-12, pivot = 1e-12, near_identity = 1e-14;
};
template <>
struct Tol<float> {
  static constexpr double hand = 1e-6, round_trip = 2e-6, pivot = 1e-6, near_identity = 5e-7;
};

// ---------------------------------------------------------------------------

template <class S>
void identity_is_bit_exact() {
  OperatorFrames<S> def;
  CHECK_TRUE(def.identity());
  OperatorFrames<S> zero;
  zero.set(Vector6<S>::Zero(), Vector6<S>::Zero(), Vector3<S>::Zero());
  CHECK_TRUE(zero.identity());
  CHECK_TRUE(zero.pivot_in_tool() == Vector3<S>::Zero());

  Rng rng(11);
  for (int n = 0; n < 200; ++n) {
    Vector6<S> op = random_pose<S>(rng, 1.0, 3.0);
    if (n == 0) op << S(-0.0), S(1e-30), S(NAN), S(INFINITY), S(-3.14159), S(1.5707963);
    const Vector6<S> rate = random_pose<S>(rng, 1.0, 2.0);
    for (const OperatorFrames<S>* f : {&def, &zero}) {
      EXPECT_MSG(same_bits(op, f->to_platform(op)), "%s to_platform case %d", scalar_name<S>(), n);
      EXPECT_MSG(same_bits(op, f->to_operator(op)), "%s to_operator case %d", scalar_name<S>(), n);
      Vector6<S> pose, pose_rate;
      f->to_platform(op, rate, &pose, &pose_rate);
      EXPECT_MSG(same_bits(op, pose) && same_bits(rate, pose_rate), "%s rate version case %d", scalar_name<S>(), n);
    }
  }
  // Not the identity when anything is non-zero.
  for (int i = 0; i < 15; ++i) {
    Vector6<S> work = Vector6<S>::Zero(), tool = Vector6<S>::Zero();
    Vector3<S> pivot = Vector3<S>::Zero();
    (i < 6 ? work(i) : i < 12 ? tool(i - 6) : pivot(i - 12)) = S(1e-3);
    OperatorFrames<S> f;
    f.set(work, tool, pivot);
    EXPECT_MSG(!f.identity(), "%s component %d", scalar_name<S>(), i);
  }
}

// Work frame at (0.2, −0.1, 0.5), yawed 90°; tool 0.1 m along platform z; pivot at the tool origin
// (k = 0). O = (0.01, 0.02, 0.03, roll 0.3, 0, 0):
//   R_p = Rz(90°)·Rx(0.3), so (roll, pitch, yaw) = (0.3, 0, π/2);
//   R_w q = (−0.02, 0.01, 0.03);  R_p p_t = Rz(90°)·(0, −0.1 sin 0.3, 0.1 cos 0.3) = (0.1 sin 0.3, 0, 0.1 cos 0.3);
//   x_p = p_w + R_w q − R_p p_t = (0.18 − 0.1 sin 0.3, −0.09, 0.53 − 0.1 cos 0.3).
// The tool origin (= the pivot) stays at p_w + R_w q = (0.18, −0.09, 0.53) for every φ.
template <class S>
void hand_work_yawed_pivot_at_tool() {
  OperatorFrames<S> f;
  f.set(vec<S>({0.2, -0.1, 0.5, 0, 0, kPi / 2}), vec<S>({0, 0, 0.1, 0, 0, 0}), vec<S>({0, 0, 0.1}));
  CHECK_FALSE(f.identity());
  expect_near(Vector3<double>::Zero(), f.pivot_in_tool(), Tol<S>::hand, "k");

  const Vector6<S> op = vec<S>({0.01, 0.02, 0.03, 0.3, 0, 0});
  const Vector6<double> expected =
      vec<double>({0.18 - 0.1 * std::sin(0.3), -0.09, 0.53 - 0.1 * std::cos(0.3), 0.3, 0, kPi / 2});
  const Vector6<S> p = f.to_platform(op);
  expect_near(expected, p, Tol<S>::hand, "platform pose");
  expect_near(op, f.to_operator(p), Tol<S>::hand, "operator pose");

  const Vector3<double> tool_origin = vec<double>({0.18, -0.09, 0.53});
  const double angles[][3] = {{0, 0, 0}, {0.3, 0, 0}, {0, -0.25, 0}, {0, 0, 1.0}, {0.2, 0.1, -0.3}};
  for (int n = 0; n < 5; ++n) {
    Vector6<S> o = op;
    for (int i = 0; i < 3; ++i) o(3 + i) = S(angles[n][i]);
    expect_near(tool_origin, f.pivot_in_base(f.to_platform(o)), Tol<S>::hand, "tool origin", n);
  }
}

// Pivot at the platform origin, tool 0.1 m above it (k = (0, 0, −0.1)), work frame identity. A pitch
// turns the platform about its own origin, which stays at q + k: O = (0.01, 0, 0, 0, 0.2, 0) gives
// P = (0.01, 0, −0.1, 0, 0.2, 0). The tool origin is at x_p + R_p p_t = (0.01 + 0.1 sin 0.2, 0, −0.1 + 0.1 cos 0.2).
template <class S>
void hand_pivot_below_tool() {
  OperatorFrames<S> f;
  f.set(Vector6<S>::Zero(), vec<S>({0, 0, 0.1, 0, 0, 0}), Vector3<S>::Zero());
  expect_near(vec<double>({0, 0, -0.1}), f.pivot_in_tool(), Tol<S>::hand, "k");
  const Vector6<S> op = vec<S>({0.01, 0, 0, 0, 0.2, 0});
  const Vector6<S> p = f.to_platform(op);
  expect_near(vec<double>({0.01, 0, -0.1, 0, 0.2, 0}), p, Tol<S>::hand, "platform pose");
  const Vector3<S> tool = sixdof::position_of(p) + sixdof::rotation(p) * vec<S>({0, 0, 0.1});
  expect_near(vec<double>({0.01 + 0.1 * std::sin(0.2), 0, -0.1 + 0.1 * std::cos(0.2)}), tool, Tol<S>::hand,
              "tool origin");
  expect_near(op, f.to_operator(p), Tol<S>::hand, "operator pose");
}

// Tool frame yawed 90° on the platform, everything else zero (k = 0). O = (q, roll a, 0, 0):
// R_p = Rx(a)·Rz(−90°) = Rz(−90°)·Ry(a), so P = (q, 0, a, −π/2): rolling the tool about the work x axis is a
// pitch of the platform, whose y axis is the tool's x axis.
template <class S>
void hand_tool_yawed() {
  OperatorFrames<S> f;
  f.set(Vector6<S>::Zero(), vec<S>({0, 0, 0, 0, 0, kPi / 2}), Vector3<S>::Zero());
  const Vector6<S> op = vec<S>({0.03, -0.02, 0.01, 0.25, 0, 0});
  const Vector6<S> p = f.to_platform(op);
  expect_near(vec<double>({0.03, -0.02, 0.01, 0, 0.25, -kPi / 2}), p, Tol<S>::hand, "platform pose");
  expect_near(op, f.to_operator(p), Tol<S>::hand, "operator pose");
}

template <class S>
void round_trip() {
  Rng rng(2024);
  for (int n = 0; n < 1000; ++n) {
    const OperatorFrames<S> f = random_frames<S>(rng);
    const Vector6<S> op = random_pose<S>(rng, 0.1, 0.3);
    expect_near(op, f.to_operator(f.to_platform(op)), Tol<S>::round_trip, "to_operator(to_platform(O))", n);
    const Vector6<S> p = random_pose<S>(rng, 0.1, 0.3);
    expect_near(p, f.to_platform(f.to_operator(p)), Tol<S>::round_trip, "to_platform(to_operator(P))", n);
  }
}

// The pivot's base position is p_w + R_w (q + k): constant while only φ changes, moved by R_w Δq.
template <class S>
void pivot_invariance() {
  Rng rng(7);
  for (int n = 0; n < 300; ++n) {
    const OperatorFrames<S> f = random_frames<S>(rng);
    const Vector6<S> op = random_pose<S>(rng, 0.1, 0.3);
    const Matrix3<S> rw = sixdof::rotation(f.work());
    const Vector3<S> q = sixdof::position_of(op);
    const Vector3<S> expected = sixdof::position_of(f.work()) + rw * (q + f.pivot_in_tool());
    const Vector3<S> c0 = f.pivot_in_base(f.to_platform(op));
    expect_near(expected, c0, Tol<S>::pivot, "pivot at p_w + R_w (q + k)", n);
    for (int m = 0; m < 5; ++m) {
      Vector6<S> turned = op;
      turned.template tail<3>() = random_pose<S>(rng, 0.1, 0.3).template tail<3>();
      expect_near(c0, f.pivot_in_base(f.to_platform(turned)), Tol<S>::pivot, "pivot under rotation", n);
      Vector6<S> moved = turned;
      const Vector3<S> dq = random_point<S>(rng, 0.05);
      moved.template head<3>() += dq;
      const Vector3<S> shift = f.pivot_in_base(f.to_platform(moved)) - f.pivot_in_base(f.to_platform(turned));
      expect_near(rw * dq, shift, Tol<S>::pivot, "pivot shift R_w dq", n);
    }
  }
}

// Frames of 1e-15 (double) / 1e-8 (float): not the fast path, but the same result to rounding.
template <class S>
void near_identity() {
  const double tiny = sizeof(S) == sizeof(double) ? 1e-15 : 1e-8;
  Rng rng(99);
  for (int n = 0; n < 200; ++n) {
    OperatorFrames<S> f;
    Vector6<S> work, tool;
    Vector3<S> pivot;
    for (int i = 0; i < 6; ++i) work(i) = S(rng.uniform(-tiny, tiny));
    for (int i = 0; i < 6; ++i) tool(i) = S(rng.uniform(-tiny, tiny));
    for (int i = 0; i < 3; ++i) pivot(i) = S(rng.uniform(-tiny, tiny));
    f.set(work, tool, pivot);
    CHECK_FALSE(f.identity());
    const Vector6<S> op = random_pose<S>(rng, 0.1, 0.3);
    const Vector6<S> op_rate = random_pose<S>(rng, 0.1, 0.5);
    expect_near(op, f.to_platform(op), Tol<S>::near_identity, "to_platform", n);
    expect_near(op, f.to_operator(op), Tol<S>::near_identity, "to_operator", n);
    Vector6<S> pose, rate;
    f.to_platform(op, op_rate, &pose, &rate);
    expect_near(op, pose, Tol<S>::near_identity, "rate version: pose", n);
    expect_near(op_rate, rate, 4 * Tol<S>::near_identity, "rate version: rate", n);
  }
}

}  // namespace

// ---------------------------------------------------------------------------

TEST_GROUP(OperatorFrames){};

TEST(OperatorFrames, IdentityIsBitExact) {
  identity_is_bit_exact<double>();
  identity_is_bit_exact<float>();
}

TEST(OperatorFrames, AccessorsReturnWhatWasSet) {
  OperatorFrames<double> f;
  const Vector6<double> work = vec<double>({0.1, 0.2, 0.3, 0.01, 0.02, 0.03});
  const Vector6<double> tool = vec<double>({-0.1, 0, 0.05, 0, 0, kPi / 2});
  const Vector3<double> pivot = vec<double>({0.02, 0.03, 0.15});
  f.set(work, tool, pivot);
  CHECK_TRUE(f.work() == work);
  CHECK_TRUE(f.tool() == tool);
  CHECK_TRUE(f.pivot() == pivot);
  // k = R_tᵀ (c − p_t) = Rz(−90°)·(0.12, 0.03, 0.1) = (0.03, −0.12, 0.1).
  expect_near(vec<double>({0.03, -0.12, 0.1}), f.pivot_in_tool(), 1e-16, "k");
}

TEST(OperatorFrames, HandWorkYawedPivotAtTool) {
  hand_work_yawed_pivot_at_tool<double>();
  hand_work_yawed_pivot_at_tool<float>();
}

TEST(OperatorFrames, HandPivotBelowTool) {
  hand_pivot_below_tool<double>();
  hand_pivot_below_tool<float>();
}

TEST(OperatorFrames, HandToolYawed) {
  hand_tool_yawed<double>();
  hand_tool_yawed<float>();
}

TEST(OperatorFrames, RoundTrip) {
  round_trip<double>();
  round_trip<float>();
}

TEST(OperatorFrames, PivotFixedUnderRotationMovedByTranslation) {
  pivot_invariance<double>();
  pivot_invariance<float>();
}

TEST(OperatorFrames, NearIdentityAgreesWithFastPath) {
  near_identity<double>();
  near_identity<float>();
}

// The rate version against central differences of to_platform along the rate direction (double), and
// float against double.
TEST(OperatorFrames, RatesMatchFiniteDifferences) {
  Rng rng(31);
  for (int n = 0; n < 300; ++n) {
    const OperatorFrames<double> f = random_frames<double>(rng);
    const Vector6<double> op = random_pose<double>(rng, 0.1, 0.3);
    const Vector6<double> op_rate = random_pose<double>(rng, 0.5, 1.0);
    Vector6<double> pose, rate;
    f.to_platform(op, op_rate, &pose, &rate);
    expect_near(f.to_platform(op), pose, 1e-15, "rate version: pose", n);
    const Vector6<double> fd =
        derivative([&](double t) -> Vector6<double> { return f.to_platform(Vector6<double>(op + t * op_rate)); }, 1e-3);
    expect_near(fd, rate, 1e-9, "rate vs finite differences", n);
    Vector6<double> a = op, b = op_rate;
    f.to_platform(a, b, &b, &a);  // outputs aliasing the inputs, crosswise
    CHECK_TRUE(b == pose && a == rate);

    OperatorFrames<float> g;
    g.set(f.work().cast<float>(), f.tool().cast<float>(), f.pivot().cast<float>());
    Vector6<float> pose_f, rate_f;
    g.to_platform(op.cast<float>(), op_rate.cast<float>(), &pose_f, &rate_f);
    expect_near(pose, pose_f, 2e-6, "float pose", n);
    expect_near(rate, rate_f, 1e-5, "float rate", n);
  }
}

// velocity_to_work: moving the operator pose at the rates it returns moves the pivot at R_w R(φ) v in base
// axes (v along the tool axes) and turns the tool frame at ω about its own axes, by finite differences
// of to_platform alone.
TEST(OperatorFrames, VelocityToWorkMatchesFiniteDifferences) {
  Rng rng(57);
  for (int n = 0; n < 300; ++n) {
    const OperatorFrames<double> f = random_frames<double>(rng);
    const Vector6<double> op = random_pose<double>(rng, 0.1, 0.3);
    const Vector6<double> tv = random_pose<double>(rng, 0.5, 1.0);  // (v, ω) along the tool axes
    const Vector6<double> rate = f.velocity_to_work(op, tv);
    const auto pose_at = [&](double t) -> Vector6<double> { return f.to_platform(Vector6<double>(op + t * rate)); };
    const Matrix3<double> r0 = tool_in_base(f, pose_at(0));

    const Vector3<double> pivot_velocity =
        derivative([&](double t) -> Vector3<double> { return f.pivot_in_base(pose_at(t)); }, 1e-3);
    expect_near(Vector3<double>(r0 * sixdof::position_of(tv)), pivot_velocity, 1e-9, "pivot velocity", n);

    // [ω]× = R(0)ᵀ Ṙ: the angular velocity in the tool's own axes.
    const Matrix3<double> w =
        r0.transpose() * derivative([&](double t) -> Matrix3<double> { return tool_in_base(f, pose_at(t)); }, 1e-3);
    expect_near(sixdof::euler_of(tv), Vector3<double>(w(2, 1), w(0, 2), w(1, 0)), 1e-9, "angular velocity", n);
    expect_near(Vector3<double>::Zero(), Vector3<double>(w(2, 1) + w(1, 2), w(0, 2) + w(2, 0), w(1, 0) + w(0, 1)), 1e-9,
                "skew", n);

    OperatorFrames<float> g;
    g.set(f.work().cast<float>(), f.tool().cast<float>(), f.pivot().cast<float>());
    expect_near(rate, g.velocity_to_work(op.cast<float>(), tv.cast<float>()), 1e-5, "float rate", n);
  }
}

TEST(OperatorFrames, Finite) {
  Vector6<double> v = Vector6<double>::Zero();
  CHECK_TRUE(OperatorFrames<double>::finite(v));
  v(4) = NAN;
  CHECK_FALSE(OperatorFrames<double>::finite(v));
  v(4) = 0;
  v(0) = -INFINITY;
  CHECK_FALSE(OperatorFrames<double>::finite(v));
  Vector6<float> w = Vector6<float>::Constant(1e30f);
  CHECK_TRUE(OperatorFrames<float>::finite(w));
  w(5) = INFINITY;
  CHECK_FALSE(OperatorFrames<float>::finite(w));
}
