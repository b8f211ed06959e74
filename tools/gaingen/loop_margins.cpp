#include "tools/gaingen/loop_margins.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <limits>
#include <stdexcept>

namespace sixdof {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// The open loop broken at the drive's input w: x(k+1) = A·x + B·w, the controller's set-point c = C·x
/// (the closed loop is w = c). x = [s v q1 … qL | controller states], q_i = the set-point of i periods ago.
struct OpenLoop {
  Eigen::MatrixXd a;
  Eigen::VectorXd b;
  Eigen::RowVectorXd c;
};

/// The controller's part: `states` of its own after the plant's, filled in by `fill(loop, first)`.
struct ControllerModel {
  int states = 0;
  std::function<void(OpenLoop&, int)> fill;
};

/// The loop with the delay raised by `extra` periods (a fraction: the older set-point acts for that
/// fraction of the period, the newer for the rest) and the plant's gain multiplied by `gain`.
OpenLoop build(const LinearAxis& ax, const ControllerModel& ctl, double extra, double gain) {
  if (!(ax.ts > 0) || !(ax.tau > 0) || !(ax.viscous >= 0) || ax.delay < 0 || ax.delay > 64)
    throw std::invalid_argument("loop margins: ts and tau must be positive, viscous >= 0, delay 0..64");
  const double total = ax.delay + extra;
  const int whole = int(std::floor(total));
  const double fraction = total - whole;
  const int line = whole + (fraction > 0 ? 1 : 0);  // q1..q_line
  const int n = 2 + line + ctl.states;
  OpenLoop l{Eigen::MatrixXd::Zero(n, n), Eigen::VectorXd::Zero(n), Eigen::RowVectorXd::Zero(n)};
  const double lambda = 1 / ax.tau + ax.viscous;
  auto phi = [&](double t) {  // the state's own motion over t
    Eigen::Matrix2d m;
    m << 1, (1 - std::exp(-lambda * t)) / lambda, 0, std::exp(-lambda * t);
    return m;
  };
  auto gamma = [&](double t) {  // [s v] per unit of set-point held over t
    const double r = (1 - std::exp(-lambda * t)) / lambda;
    return Eigen::Vector2d((t - r) / (lambda * ax.tau), r / ax.tau);
  };
  l.a.topLeftCorner<2, 2>() = phi(ax.ts);
  const double late = fraction * ax.ts;
  const Eigen::Vector2d newer = gain * gamma(ax.ts - late), older = gain * phi(ax.ts - late) * gamma(late);
  // The set-point of i periods ago is w (i = 0) or q_i.
  auto add = [&](int ago, const Eigen::Vector2d& effect) {
    if (ago == 0) {
      l.b.head<2>() += effect;
    } else {
      l.a.block<2, 1>(0, 1 + ago) += effect;
    }
  };
  add(whole, newer);
  if (fraction > 0) add(whole + 1, older);
  if (line > 0) l.b(2) = 1;  // q1(k+1) = w(k)
  for (int i = 2; i <= line; ++i) l.a(1 + i, i) = 1;
  ctl.fill(l, 2 + line);
  return l;
}

double spectral_radius(const OpenLoop& l) {
  const Eigen::MatrixXd closed = l.a + l.b * l.c;
  return closed.eigenvalues().cwiseAbs().maxCoeff();
}

bool stable(const LinearAxis& ax, const ControllerModel& ctl, double extra, double gain) {
  return spectral_radius(build(ax, ctl, extra, gain)) < 1;
}

std::complex<double> return_ratio(const OpenLoop& l, double theta) {
  using C = std::complex<double>;
  const int n = int(l.a.rows());
  const Eigen::MatrixXcd m = Eigen::MatrixXcd::Identity(n, n) * std::polar(1.0, theta) - l.a.cast<C>();
  const Eigen::VectorXcd x = m.partialPivLu().solve(l.b.cast<C>());
  return -(l.c.cast<C>() * x)(0);  // G = −C(zI − A)⁻¹B: the closed loop w = c fails where G = −1
}

/// The largest x in (from, limit] up to which `stable_at(x)` holds: the first failure on a grid of 1/8
/// from `from`, refined by bisection; ∞ when none fails up to `limit`.
template <class F>
double first_unstable(double from, double limit, F stable_at) {
  constexpr double kStep = 0.125;
  for (double x = from + kStep; x <= limit + 1e-9; x += kStep) {
    if (stable_at(x)) continue;
    double a = x - kStep, b = x;
    for (int k = 0; k < 30; ++k) (stable_at(0.5 * (a + b)) ? a : b) = 0.5 * (a + b);
    return a;
  }
  return kInf;
}

LoopMargins margins(const LinearAxis& ax, const ControllerModel& ctl) {
  LoopMargins m;
  const OpenLoop l = build(ax, ctl, 0, 1);
  m.spectral_radius = spectral_radius(l);
  m.stable = m.spectral_radius < 1;
  if (!m.stable) return m;
  // Gain margin and the lowest crossover: θ on a logarithmic grid up to the Nyquist frequency, each sign
  // change refined by bisection.
  m.gain = kInf;
  constexpr int kPoints = 2000;
  const double lo = std::log(1e-6 * M_PI), hi = std::log(M_PI);
  auto theta_at = [&](int i) { return i == kPoints ? M_PI : std::exp(lo + (hi - lo) * i / kPoints); };
  auto refine = [&](double a, double b, auto f) {
    const bool fa = f(a) > 0;
    for (int k = 0; k < 50; ++k) {
      const double mid = 0.5 * (a + b);
      ((f(mid) > 0) == fa ? a : b) = mid;
    }
    return 0.5 * (a + b);
  };
  auto phase_crossing = [&](double t) {
    const std::complex<double> g = return_ratio(l, t);
    if (g.real() < 0 && std::abs(g) < 1) m.gain = std::min(m.gain, 1 / std::abs(g));
  };
  double t0 = theta_at(0);
  std::complex<double> g0 = return_ratio(l, t0);
  for (int i = 1; i <= kPoints; ++i) {
    const double t1 = theta_at(i);
    const std::complex<double> g1 = return_ratio(l, t1);
    if (m.crossover_hz == 0 && (std::abs(g0) > 1) != (std::abs(g1) > 1))
      m.crossover_hz = refine(t0, t1, [&](double t) { return std::abs(return_ratio(l, t)) - 1; }) / (2 * M_PI * ax.ts);
    if ((g0.imag() > 0) != (g1.imag() > 0))
      phase_crossing(refine(t0, t1, [&](double t) { return return_ratio(l, t).imag(); }));
    t0 = t1;
    g0 = g1;
  }
  phase_crossing(M_PI);  // G(e^jπ) is real
  m.lag = first_unstable(1, kMaxLagMargin, [&](double k) {
    LinearAxis slow = ax;
    slow.tau *= k;
    return stable(slow, ctl, 0, 1);
  });
  m.delay_periods = first_unstable(0, kMaxDelayMargin, [&](double e) { return stable(ax, ctl, e, 1); });
  return m;
}

double shortfall(const LinearAxis& ax, const ControllerModel& ctl, const RequiredMargins& r) {
  const double rho = spectral_radius(build(ax, ctl, 0, 1));
  if (!(rho < 1)) return 2 + (std::isfinite(rho) ? rho - 1 : 1e6);
  int failed = 0, checks = 0;
  if (r.gain > 1) {
    for (int j = 1; j <= 8; ++j, ++checks) failed += !stable(ax, ctl, 0, 1 + (r.gain - 1) * j / 8);
  }
  if (r.lag > 1) {
    for (int j = 1; j <= 8; ++j, ++checks) {
      LinearAxis slow = ax;
      slow.tau *= 1 + (r.lag - 1) * j / 8;
      failed += !stable(slow, ctl, 0, 1);
    }
  }
  // Every eighth of a period, whole periods included: between them the loop is at its weakest on the
  // whole periods (there the set-point is held a full period late, not blended with the next).
  const int steps = int(std::ceil(r.delay_periods * 8 - 1e-9));
  for (int j = 1; j <= steps; ++j, ++checks) failed += !stable(ax, ctl, std::min(j / 8.0, r.delay_periods), 1);
  return checks == 0 ? 0 : double(failed) / checks;
}

/// The MPC's loop: controller states p (its last set-point) and, with `integral`, z (∫ s dt).
ControllerModel mpc_model(const MpcGainRow<float>& row, VelocityLaw law, double ts, bool integral) {
  return {integral ? 2 : 1, [row, law, ts, integral](OpenLoop& l, int p) {
            // U = kx0·s + kx1·v + kc·p + ki·z (the reference window is 0 on the regulation problem);
            // c = p + U·ts/2 (paper) or v + U·ts/2 (exact).
            const double h = ts / 2;
            l.c(0) = h * row.kx[0];
            l.c(1) = h * row.kx[1] + (law == VelocityLaw::Exact ? 1 : 0);
            l.c(p) = h * row.kc + (law == VelocityLaw::Paper ? 1 : 0);
            if (integral) {
              l.c(p + 1) = h * row.ki;
              l.a(p + 1, p + 1) = 1;
              l.a(p + 1, 0) = ts;
            }
            l.a.row(p) = l.c;  // p(k+1) = c(k)
          }};
}

ControllerModel pi_model(const PiGains<double>& g, double ts) {
  // c = kp·e + ki·(I + e·ts), I(k+1) = I + e·ts, e = −s. Without ki the integral is no state of the loop
  // (it would be a pole at 1 that nothing sees).
  const bool integral = g.ki != 0;
  return {integral ? 1 : 0, [g, ts, integral](OpenLoop& l, int i) {
            l.c(0) = -(g.kp + g.ki * ts);
            if (!integral) return;
            l.c(i) = g.ki;
            l.a(i, i) = 1;
            l.a(i, 0) = -ts;
          }};
}

bool integrates(const MpcGainRow<float>& row) { return row.law == MpcLaw::OffsetFree && row.ki != 0; }

LoopMargins worse(const LoopMargins& a, const LoopMargins& b) {
  LoopMargins m = a.delay_periods <= b.delay_periods ? a : b;
  m.stable = a.stable && b.stable;
  m.spectral_radius = std::max(a.spectral_radius, b.spectral_radius);
  m.gain = std::min(a.gain, b.gain);
  m.lag = std::min(a.lag, b.lag);
  return m;
}

}  // namespace

LoopMargins mpc_loop_margins(const MpcGainRow<float>& row, VelocityLaw law, const LinearAxis& ax) {
  const LoopMargins moving = margins(ax, mpc_model(row, law, ax.ts, false));
  return integrates(row) ? worse(moving, margins(ax, mpc_model(row, law, ax.ts, true))) : moving;
}

LoopMargins pi_loop_margins(const PiGains<double>& g, const LinearAxis& ax) { return margins(ax, pi_model(g, ax.ts)); }

double mpc_margin_shortfall(const MpcGainRow<float>& row, VelocityLaw law, const LinearAxis& ax,
                            const RequiredMargins& r) {
  const double moving = shortfall(ax, mpc_model(row, law, ax.ts, false), r);
  return integrates(row) ? std::max(moving, shortfall(ax, mpc_model(row, law, ax.ts, true), r)) : moving;
}

double pi_margin_shortfall(const PiGains<double>& g, const LinearAxis& ax, const RequiredMargins& r) {
  return shortfall(ax, pi_model(g, ax.ts), r);
}

}  // namespace sixdof
