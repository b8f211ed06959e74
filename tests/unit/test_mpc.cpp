// The per-axis model, the runtime evaluation of MPC gain rows, the velocity laws and the PI
// baseline. (The host's row computation: test_mpc_gains.cpp.)
#include <cmath>

#include "platform/axis_model.hpp"
#include "platform/mpc.hpp"
#include "platform/pi_controller.hpp"
#include "tests/support/reference_mpc_row.hpp"

#include <CppUTest/TestHarness.h>

using namespace sixdof;

TEST_GROUP(AxisModel){};

TEST(AxisModel, MatricesAndControllability) {
  const Matrix2<double> a = axis_model_a(0.1);
  const Vector2<double> b = axis_model_b(0.1);
  DOUBLES_EQUAL(0.1, a(0, 1), 0);
  DOUBLES_EQUAL(1.0, a(1, 1), 0);
  DOUBLES_EQUAL(0.005, b(0), 1e-18);
  DOUBLES_EQUAL(0.1, b(1), 0);
  // Constant acceleration: the exact discretisation of s̈ = a.
  const Vector2<double> x = a * Vector2<double>(0.2, 0.5) + b * 2.0;
  DOUBLES_EQUAL(0.2 + 0.5 * 0.1 + 0.5 * 2.0 * 0.01, x(0), 1e-15);
  DOUBLES_EQUAL(0.5 + 2.0 * 0.1, x(1), 1e-15);
  CHECK_TRUE(axis_controllable(0.1));
  CHECK_TRUE(axis_controllable(0.001f));
  CHECK_FALSE(axis_controllable(0.0));
  CHECK_FALSE(axis_controllable(0.0f));
}

TEST_GROUP(MpcRuntime){};

TEST(MpcRuntime, EvaluatesTheRowsInFloat) {
  // The generator's row for ts = 0.01 s, N = 20, Q1 = 10 (tests/support/reference_mpc_row.hpp).
  const double* kx = test::kReferenceRowKx;
  const double* kr = test::kReferenceRowKr;
  MpcGainRow<float> row;
  row.horizon = 20;
  row.kx[0] = float(kx[0]);
  row.kx[1] = float(kx[1]);
  float yr[kMpcMaxReference];
  double expected = kx[0] * 0.3 + kx[1] * -0.2;
  for (int i = 0; i < 42; ++i) {
    row.kr[i] = float(kr[i]);
    yr[i] = 0.01f * float(i);
    expected += kr[i] * 0.01 * i;
  }
  yr[42] = 1e9f;  // beyond 2(N+1): must not be read
  DOUBLES_EQUAL(expected, mpc_acceleration(row, 0.3f, -0.2f, yr), 1e-4 * (1 + std::fabs(expected)));
}

TEST_GROUP(VelocityCommand){};

TEST(VelocityCommand, PaperAndExactLaws) {
  const CommandLimits<float> lim{1.0f, 10.0f};
  VelocityCommand<float> c = velocity_command(VelocityLaw::Paper, 2.0f, 0.3f, 0.5f, 0.1f, lim);
  DOUBLES_EQUAL(0.5 + 2.0 * 0.05, c.velocity, 1e-6);  // Vr(k−1) + U·ts/2
  CHECK_FALSE(c.saturated);
  c = velocity_command(VelocityLaw::Exact, 2.0f, 0.3f, 0.5f, 0.1f, lim);
  DOUBLES_EQUAL(0.3 + 2.0 * 0.05, c.velocity, 1e-6);  // v(k) + U·ts/2
}

TEST(VelocityCommand, LimitsAreAppliedAndFlagged) {
  const CommandLimits<float> lim{0.2f, 1.0f};
  VelocityCommand<float> c = velocity_command(VelocityLaw::Exact, 5.0f, 0.0f, 0.0f, 0.1f, lim);
  DOUBLES_EQUAL(1.0, c.acceleration, 0);
  DOUBLES_EQUAL(0.05, c.velocity, 1e-7);
  CHECK_TRUE(c.saturated);
  c = velocity_command(VelocityLaw::Exact, -0.5f, -0.19f, 0.0f, 0.1f, lim);
  DOUBLES_EQUAL(-0.2, c.velocity, 1e-7);  // −0.19 − 0.025 → clamped
  CHECK_TRUE(c.saturated);
}

TEST_GROUP(PiController){};

TEST(PiController, ProportionalAndIntegralAction) {
  PiController<double> pi;
  pi.reset();
  const CommandLimits<double> lim{10, 1000};
  VelocityCommand<double> c = pi.step({2.0, 0.5}, 1.0, 0.0, 0.9, 0.1, lim);  // e = 0.1
  DOUBLES_EQUAL(2.0 * 0.1 + 0.5 * 0.01, c.velocity, 1e-12);
  c = pi.step({2.0, 0.5}, 1.0, 0.0, 0.9, 0.1, lim);
  DOUBLES_EQUAL(2.0 * 0.1 + 0.5 * 0.02, c.velocity, 1e-12);
}

TEST(PiController, TheReferenceVelocityIsFedForwardWithItsGain) {
  PiController<double> pi;
  pi.reset();
  const CommandLimits<double> lim{10, 1000};
  // kv = 1: the planned rate 0.3 passes through; on target (e = 0) the output is the feed-forward alone.
  VelocityCommand<double> c = pi.step({2.0, 0.5, 1.0}, 1.0, 0.3, 1.0, 0.1, lim);
  DOUBLES_EQUAL(0.3, c.velocity, 1e-12);
  c = pi.step({2.0, 0.5, 0.5}, 1.0, 0.3, 0.9, 0.1, lim);  // e = 0.1, half the rate
  DOUBLES_EQUAL(0.15 + 2.0 * 0.1 + 0.5 * 0.01, c.velocity, 1e-12);
  PiController<double> plain;
  plain.reset();
  DOUBLES_EQUAL(0.0, plain.step({2.0, 0.5}, 1.0, 0.3, 1.0, 0.1, lim).velocity, 0);  // the paper's PI: kv = 0
}

TEST(PiController, AntiWindupAndRateLimit) {
  PiController<double> pi;
  pi.reset();
  const CommandLimits<double> lim{0.1, 0.5};  // |Vr| ≤ 0.1, |ΔVr| ≤ 0.05 per 0.1 s
  VelocityCommand<double> c = pi.step({1.0, 1.0}, 10.0, 0.0, 0.0, 0.1, lim);
  DOUBLES_EQUAL(0.05, c.velocity, 1e-12);  // rate-limited
  CHECK_TRUE(c.saturated);
  for (int i = 0; i < 50; ++i) c = pi.step({1.0, 1.0}, 10.0, 0.0, 0.0, 0.1, lim);
  DOUBLES_EQUAL(0.1, c.velocity, 1e-12);
  DOUBLES_EQUAL(0.0, pi.integral(), 1e-12);  // saturated toward the error: no wind-up
  // The error reverses: the output heads down at the rate limit at once (no stored
  // wind-up to unwind); while the limit clips it toward the error, nothing integrates.
  c = pi.step({1.0, 1.0}, -0.02, 0.0, 0.0, 0.1, lim);
  DOUBLES_EQUAL(0.05, c.velocity, 1e-12);
  c = pi.step({1.0, 1.0}, -0.02, 0.0, 0.0, 0.1, lim);
  DOUBLES_EQUAL(0.0, c.velocity, 1e-12);
  DOUBLES_EQUAL(0.0, pi.integral(), 1e-12);
  c = pi.step({1.0, 1.0}, -0.02, 0.0, 0.0, 0.1, lim);
  DOUBLES_EQUAL(-0.02 - 0.002, c.velocity, 1e-12);  // inside the limits again: plain PI
  DOUBLES_EQUAL(-0.002, pi.integral(), 1e-12);
  CHECK_FALSE(c.saturated);
}
