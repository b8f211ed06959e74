// The loop margins of tools/gaingen/loop_margins.hpp: against a loop solved by hand, and the frequency-
// domain margins against the closed loop's poles (an independent computation) with the delay or the
// gain changed by the margin.
#include <cmath>

#include "tools/gaingen/loop_margins.hpp"
#include "tools/gaingen/mpc_gains.hpp"

#include <CppUTest/TestHarness.h>

using namespace sixdof;

namespace {

MpcGainRow<float> row_of(const MpcGains& g, MpcLaw law, int horizon) {
  MpcGainRow<float> r;
  r.law = law;
  r.horizon = horizon;
  r.kx[0] = float(g.kx[0]);
  r.kx[1] = float(g.kx[1]);
  r.kc = float(g.kc);
  r.ki = float(g.ki);
  for (size_t i = 0; i < g.kr.size(); ++i) r.kr[i] = float(g.kr[i]);
  return r;
}

}  // namespace

TEST_GROUP(LoopMargins){};

// c = −kp·s on s(k+1) = s(k) + ts·c(k−1) (no lag to speak of): G = K/(z(z − 1)), K = kp·ts. The poles
// z² − z + K = 0 reach the unit circle at K = 1 (z = e^(±jπ/3)), so the gain margin is 1/K, and |G| = 1
// at θc = 2·asin(K/2). With δ of a period more delay, s(k+1) = s(k) + ts·((1 − δ)·c(k−1) + δ·c(k−2)):
// z³ − z² + K(1 − δ)z + Kδ = 0, whose Jury conditions hold while 1 − K²δ² > K, i.e. δ < √(1 − K)/K.
// For K = 0.8: gain margin 1.25, delay margin √0.2/0.8 = 0.5590 periods, crossover 2·asin(0.4) rad.
TEST(LoopMargins, AProportionalLoopOnADelayedIntegratorAsSolvedByHand) {
  const LinearAxis axis{0.1, 1e-9, 0, 1};
  const LoopMargins m = pi_loop_margins({8.0, 0.0}, axis);
  CHECK(m.stable);
  DOUBLES_EQUAL(0.8, m.spectral_radius * m.spectral_radius, 1e-6);  // |z|² = K for the complex pair
  DOUBLES_EQUAL(1.25, m.gain, 1e-6);
  DOUBLES_EQUAL(std::sqrt(0.2) / 0.8, m.delay_periods, 1e-6);
  DOUBLES_EQUAL(2 * std::asin(0.4) / (2 * M_PI * 0.1), m.crossover_hz, 1e-6);
  // 1.25 times the gain is the edge.
  CHECK_FALSE(pi_loop_margins({8.0 * 1.26, 0.0}, axis).stable);
  CHECK(pi_loop_margins({8.0 * 1.24, 0.0}, axis).stable);
  // The tuner's test of a requirement: met, half met, not met.
  DOUBLES_EQUAL(0.0, pi_margin_shortfall({8.0, 0.0}, axis, {1.2, 0.5}), 0);
  DOUBLES_EQUAL(0.0, pi_margin_shortfall({8.0, 0.0}, axis, {0, 0.55}), 0);
  CHECK(pi_margin_shortfall({8.0, 0.0}, axis, {0, 1.0}) > 0.3);
  CHECK(pi_margin_shortfall({8.0, 0.0}, axis, {0, 1.0}) < 0.6);
  CHECK(pi_margin_shortfall({8.0, 0.0}, axis, {2.0, 1.0}) > 0.5);
  CHECK(pi_margin_shortfall({12.0, 0.0}, axis, {2.0, 1.0}) > 2);  // unstable as it is
}

// A PI on the default drive at the firmware's 4 ms: scaling kp and ki together scales the loop, so the
// closed loop's poles (eigenvalues, not the frequency response) turn unstable just past the gain margin.
TEST(LoopMargins, APiLoopTurnsUnstableJustPastItsGainMargin) {
  const LinearAxis axis{0.004, 0.015, 0.5, 1};
  const PiGains<double> g{20.0, 40.0};
  const LoopMargins m = pi_loop_margins(g, axis);
  CHECK(m.stable);
  CHECK(m.gain > 2 && m.gain < 20);
  CHECK(pi_loop_margins({g.kp * m.gain * 0.99, g.ki * m.gain * 0.99}, axis).stable);
  CHECK_FALSE(pi_loop_margins({g.kp * m.gain * 1.01, g.ki * m.gain * 1.01}, axis).stable);
  // A slower drive only lowers this loop's gain where its phase is short: no lag margin up to 8×.
  CHECK(std::isinf(m.lag));
}

// The delay margin in periods: the loop with floor(margin) more periods of delay is still stable, one
// more period is not (adding delay leaves |G| and so the crossover as they are). For the paper's MPC at
// 100 ms and the offset-free MPC (with its integral) at 4 ms.
TEST(LoopMargins, TheDelayAndLagMarginsSayHowMuchMoreTheLoopTakes) {
  struct Case {
    double ts;
    MpcWeights w;
    VelocityLaw law;
  };
  MpcWeights paper;
  paper.p[0] = 10;
  paper.q[0] = 1;
  paper.q[1] = 0.1;
  paper.r = 0.1;
  paper.horizon = 5;
  MpcWeights of;  // near the firmware's tuned translation weights
  of.p[0] = 8;
  of.p[1] = 7e3;
  of.q[0] = 0.44;
  of.q[1] = 9e3;
  of.r = 1.4e-4;
  of.horizon = 6;
  of.law = MpcLaw::OffsetFree;
  of.i = 2.5e11;
  of.tau = 0.015;
  int finite_lags = 0;
  for (const Case& c : {Case{0.1, paper, VelocityLaw::Paper}, Case{0.1, paper, VelocityLaw::Exact},
                        Case{0.004, of, VelocityLaw::Paper}}) {
    const MpcGainRow<float> row = row_of(compute_mpc_gains(c.ts, c.w), c.w.law, c.w.horizon);
    const LinearAxis axis{c.ts, 0.015, 0.5, 1};
    const LoopMargins m = mpc_loop_margins(row, c.law, axis);
    CHECK(m.stable);
    CHECK(m.delay_periods > 0.2 && m.delay_periods < 20);
    if (std::isfinite(m.lag)) {  // the drives' lag: stable just below its margin, unstable just above
      LinearAxis slow = axis;
      slow.tau = axis.tau * m.lag * 0.99;
      CHECK(mpc_loop_margins(row, c.law, slow).stable);
      slow.tau = axis.tau * m.lag * 1.01;
      CHECK_FALSE(mpc_loop_margins(row, c.law, slow).stable);
      DOUBLES_EQUAL(0.0, mpc_margin_shortfall(row, c.law, axis, {0, 0, m.lag * 0.95}), 0);
      CHECK(mpc_margin_shortfall(row, c.law, axis, {0, 0, m.lag * 1.2}) > 0);
      ++finite_lags;
    }
    LinearAxis more = axis;
    more.delay = 1 + int(std::floor(m.delay_periods));
    CHECK(mpc_loop_margins(row, c.law, more).stable);
    more.delay += 1;
    CHECK_FALSE(mpc_loop_margins(row, c.law, more).stable);
  }
  CHECK(finite_lags >= 1);
}

