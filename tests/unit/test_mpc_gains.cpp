// The MPC gain rows of the host generator (tools/gaingen/mpc_gains.hpp) against independent
// formulations: the Riccati recursion and the uncondensed KKT system. (Their evaluation in the
// firmware: test_mpc.cpp.)
#include <Eigen/Dense>
#include <cmath>

#include "platform/axis_model.hpp"
#include "platform/random.hpp"
#include "tests/support/reference_mpc_row.hpp"
#include "tools/gaingen/mpc_gains.hpp"

#include <CppUTest/TestHarness.h>

using namespace sixdof;

namespace {

/// First LQ gain by the backward Riccati recursion of the same finite-horizon problem.
Eigen::RowVector2d riccati_first_gain(double ts, const MpcWeights& w) {
  const Eigen::Matrix2d a = axis_model_a(ts);
  const Eigen::Vector2d b = axis_model_b(ts);
  Eigen::Matrix2d p = Eigen::Vector2d(w.p[0], w.p[1]).asDiagonal();
  const Eigen::Matrix2d q = Eigen::Vector2d(w.q[0], w.q[1]).asDiagonal();
  Eigen::RowVector2d k = Eigen::RowVector2d::Zero();
  for (int i = w.horizon - 1; i >= 0; --i) {
    k = (b.transpose() * p * a) / (w.r + (b.transpose() * p * b)(0));
    p = q + a.transpose() * p * (a - b * k);
  }
  return -k;  // u = −K·x
}

/// u(0) of the tracking problem solved as an equality-constrained QP over the
/// states and inputs together (KKT system), with no condensing at all.
double kkt_first_input(double ts, const MpcWeights& w, const Eigen::Vector2d& x0, const Eigen::VectorXd& yr) {
  const int n = w.horizon;
  const int nx = 2 * n, nu = n, nz = nx + nu;  // z = [x1..xN, u0..u(N−1)]
  const Eigen::Matrix2d a = axis_model_a(ts);
  const Eigen::Vector2d b = axis_model_b(ts);
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(nz, nz);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(nz);
  for (int i = 1; i <= n; ++i) {
    const Eigen::Vector2d wt = i < n ? Eigen::Vector2d(w.q[0], w.q[1]) : Eigen::Vector2d(w.p[0], w.p[1]);
    for (int d = 0; d < 2; ++d) {
      h(2 * (i - 1) + d, 2 * (i - 1) + d) = 2 * wt(d);
      g(2 * (i - 1) + d) = -2 * wt(d) * yr(2 * i + d);
    }
  }
  for (int i = 0; i < n; ++i) h(nx + i, nx + i) = 2 * w.r;
  Eigen::MatrixXd e = Eigen::MatrixXd::Zero(nx, nz);  // x(i+1) − A·x(i) − B·u(i) = 0
  Eigen::VectorXd f = Eigen::VectorXd::Zero(nx);
  for (int i = 0; i < n; ++i) {
    e.block<2, 2>(2 * i, 2 * i) = Eigen::Matrix2d::Identity();
    if (i > 0) e.block<2, 2>(2 * i, 2 * (i - 1)) = -a;
    e.block<2, 1>(2 * i, nx + i) = -b;
  }
  f.segment<2>(0) = a * x0;
  Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(nz + nx, nz + nx);
  kkt.topLeftCorner(nz, nz) = h;
  kkt.topRightCorner(nz, nx) = e.transpose();
  kkt.bottomLeftCorner(nx, nz) = e;
  Eigen::VectorXd rhs(nz + nx);
  rhs << -g, f;
  const Eigen::VectorXd z = kkt.fullPivLu().solve(rhs);
  return z(nx);
}

}  // namespace

TEST_GROUP(MpcGains){};

TEST(MpcGains, KxEqualsTheRiccatiFirstGain) {
  Rng rng(4);
  for (int n = 0; n < 200; ++n) {
    MpcWeights w;
    w.p[0] = std::pow(10, rng.uniform(-2, 3));
    w.p[1] = std::pow(10, rng.uniform(-2, 3));
    w.q[0] = std::pow(10, rng.uniform(-2, 3));
    w.q[1] = std::pow(10, rng.uniform(-2, 3));
    w.r = std::pow(10, rng.uniform(-4, 1));
    w.horizon = 1 + int(rng.uniform(0, 20));
    const double ts = rng.uniform(0.002, 0.1);
    const MpcGains g = compute_mpc_gains(ts, w);
    const Eigen::RowVector2d k = riccati_first_gain(ts, w);
    DOUBLES_EQUAL(k(0), g.kx[0], 1e-7 * (1 + std::fabs(k(0))));
    DOUBLES_EQUAL(k(1), g.kx[1], 1e-7 * (1 + std::fabs(k(1))));
    CHECK_EQUAL(size_t(2 * (w.horizon + 1)), g.kr.size());
  }
}

TEST(MpcGains, RowsGiveTheOptimalFirstMoveOfTheTrackingProblem) {
  Rng rng(5);
  for (int n = 0; n < 100; ++n) {
    MpcWeights w;
    w.p[0] = std::pow(10, rng.uniform(-1, 2));
    w.p[1] = std::pow(10, rng.uniform(-1, 2));
    w.q[0] = std::pow(10, rng.uniform(-1, 2));
    w.q[1] = std::pow(10, rng.uniform(-1, 2));
    w.r = std::pow(10, rng.uniform(-3, 0));
    w.horizon = 1 + int(rng.uniform(0, 12));
    const double ts = 0.1;
    const MpcGains g = compute_mpc_gains(ts, w);
    const Eigen::Vector2d x0(rng.uniform(-1, 1), rng.uniform(-1, 1));
    Eigen::VectorXd yr(2 * (w.horizon + 1));
    for (int i = 0; i < yr.size(); ++i) yr(i) = rng.uniform(-1, 1);
    double u = g.kx[0] * x0(0) + g.kx[1] * x0(1);
    for (int i = 0; i < yr.size(); ++i) u += g.kr[size_t(i)] * yr(i);
    const double expected = kkt_first_input(ts, w, x0, yr);
    DOUBLES_EQUAL(expected, u, 1e-7 * (1 + std::fabs(expected)));
  }
}

TEST(MpcGains, ReferenceTermsIgnoreTheCurrentSample) {
  // Q̄'s first block weighs X(k) − Yr(k), which no input can change: its gains are 0.
  MpcWeights w;
  w.horizon = 5;
  const MpcGains g = compute_mpc_gains(0.05, w);
  DOUBLES_EQUAL(0, g.kr[0], 1e-15);
  DOUBLES_EQUAL(0, g.kr[1], 1e-15);
  // On the reference (X = Yr for a state that needs no input), u = 0: Kx = −Kr·Ā.
  double sx = 0, sv = 0;
  for (int i = 0; i <= w.horizon; ++i) {
    sx += g.kr[size_t(2 * i)];
    sv += g.kr[size_t(2 * i)] * 0.05 * i + g.kr[size_t(2 * i + 1)];
  }
  DOUBLES_EQUAL(-g.kx[0], sx, 1e-12);
  DOUBLES_EQUAL(-g.kx[1], sv, 1e-12);
}

TEST(MpcGains, RefusesIllPosedProblems) {
  MpcWeights w;
  CHECK_THROWS(std::invalid_argument, compute_mpc_gains(0.0, w));
  w.horizon = 0;
  CHECK_THROWS(std::invalid_argument, compute_mpc_gains(0.1, w));
  w.horizon = 3;
  w.r = 0;
  CHECK_THROWS(std::invalid_argument, compute_mpc_gains(0.1, w));
  w.r = 1;
  w.q[0] = NAN;
  CHECK_THROWS(std::invalid_argument, compute_mpc_gains(0.1, w));
}

TEST(MpcGains, TheCoreSuitesReferenceRowIsTheGeneratorsRow) {
  // unit_control evaluates this row without the generator; it must stay the generator's row.
  MpcWeights w;
  w.horizon = test::kReferenceRowHorizon;
  w.q[0] = test::kReferenceRowQ1;
  const MpcGains g = compute_mpc_gains(test::kReferenceRowTs, w);
  for (int k = 0; k < 2; ++k) DOUBLES_EQUAL(test::kReferenceRowKx[k], g.kx[k], 1e-12 * (1 + std::fabs(g.kx[k])));
  CHECK_EQUAL(size_t(2 * (w.horizon + 1)), g.kr.size());
  for (size_t i = 0; i < g.kr.size(); ++i) DOUBLES_EQUAL(test::kReferenceRowKr[i], g.kr[i], 1e-12);
}

namespace {

/// One period of the offset-free law's plant written as the physics, not as the generator's formula: the
/// set-point p held over the period, the velocity loop dv/dt = (p − v)/τ, ds/dt = v, integrated in 10⁴
/// small steps (second order); z integrates s − s_r(k) at the start of the period.
Eigen::Vector4d lagged_axis_period(const Eigen::Vector4d& x, double u, double ts, double tau, double s_ref) {
  double s = x(0), v = x(1);
  const double p = x(2);
  const int steps = 10000;
  const double h = ts / steps;
  for (int i = 0; i < steps; ++i) {
    const double v_mid = v + 0.5 * h * (p - v) / tau;
    s += h * v_mid;
    v += h * (p - v_mid) / tau;
  }
  return Eigen::Vector4d(s, v, p + u * ts / 2, x(3) + ts * (x(0) - s_ref));
}

/// The offset-free cost of the moves U from state x, on the window yr (2(N+1) values): Σ Q·(ŝ−s_r)²,
/// (v̂−v_r)² over i < N, P at N, I·ẑ² over i = 1..N, R·u², each prediction a lagged_axis_period.
double offset_free_cost(const MpcWeights& w, double ts, const Eigen::Vector4d& x0, const Eigen::VectorXd& u,
                        const Eigen::VectorXd& yr) {
  Eigen::Vector4d x = x0;
  double j = 0;
  for (int i = 0; i <= w.horizon; ++i) {
    const double ws = i < w.horizon ? w.q[0] : w.p[0], wv = i < w.horizon ? w.q[1] : w.p[1];
    j += ws * std::pow(x(0) - yr(2 * i), 2) + wv * std::pow(x(1) - yr(2 * i + 1), 2);
    if (i > 0) j += w.i * x(3) * x(3);
    if (i == w.horizon) break;
    j += w.r * u(i) * u(i);
    x = lagged_axis_period(x, u(i), ts, w.tau, yr(2 * i));
  }
  return j;
}

}  // namespace

TEST(MpcGains, OffsetFreeRowsMinimiseTheirCostOnTheLaggedAxis) {
  // The cost is quadratic in U: its Hessian and gradient by central differences of offset_free_cost (a
  // simulation of the physics, independent of the generator's prediction matrices) give the optimum, whose
  // first move must be Kx·[s v] + Kc·p + Ki·z + Kr·Yr.
  MpcWeights w;
  w.law = MpcLaw::OffsetFree;
  w.horizon = 5;
  w.p[0] = 300;
  w.p[1] = 2;
  w.q[0] = 50;
  w.q[1] = 0.5;
  w.r = 1e-4;
  w.i = 1e5;
  w.tau = 0.015;
  const double ts = 0.004;
  const MpcGains g = compute_mpc_gains(ts, w);
  Rng rng(7);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::Vector4d x0(rng.uniform(-0.01, 0.01), rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1),
                             rng.uniform(-1e-4, 1e-4));
    Eigen::VectorXd yr(2 * (w.horizon + 1));
    for (int k = 0; k < yr.size(); ++k) yr(k) = rng.uniform(-0.01, 0.01);
    const int n = w.horizon;
    const double d = 1e-3;
    Eigen::MatrixXd h(n, n);
    Eigen::VectorXd grad(n);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
    for (int a = 0; a < n; ++a) {
      const Eigen::VectorXd ea = Eigen::VectorXd::Unit(n, a) * d;
      grad(a) = (offset_free_cost(w, ts, x0, ea, yr) - offset_free_cost(w, ts, x0, -ea, yr)) / (2 * d);
      for (int b = 0; b < n; ++b) {
        const Eigen::VectorXd eb = Eigen::VectorXd::Unit(n, b) * d;
        h(a, b) = (offset_free_cost(w, ts, x0, ea + eb, yr) - offset_free_cost(w, ts, x0, ea - eb, yr) -
                   offset_free_cost(w, ts, x0, eb - ea, yr) + offset_free_cost(w, ts, x0, -ea - eb, yr)) /
                  (4 * d * d);
      }
    }
    const Eigen::VectorXd best = h.ldlt().solve(-grad);
    double u = g.kx[0] * x0(0) + g.kx[1] * x0(1) + g.kc * x0(2) + g.ki * x0(3);
    for (int k = 0; k < yr.size(); ++k) u += g.kr[size_t(k)] * yr(k);
    DOUBLES_EQUAL(best(0), u, 1e-5 * (1 + std::fabs(best(0))));
    CHECK_TRUE(std::fabs(u) > 1e-3);  // a move that could be wrong
  }
  // The paper's law refuses the offset-free law's parameters, the offset-free law needs them.
  MpcWeights paper = w;
  paper.law = MpcLaw::Paper;
  CHECK_THROWS(std::invalid_argument, compute_mpc_gains(ts, paper));
  w.i = 0;
  CHECK_THROWS(std::invalid_argument, compute_mpc_gains(ts, w));
  w.i = 1;
  w.horizon = 1;
  CHECK_THROWS(std::invalid_argument, compute_mpc_gains(ts, w));
}
