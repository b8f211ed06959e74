// Stability margins of one axis's loop on the linear model of the nominal plant (README "Control",
// robustness). The axis as the simulator makes it move, per period ts: the velocity set-point c(k)
// reaches the drive d periods later (transport delay), whose velocity loop follows it with the lag τ
// against viscous friction ν (dv/dt = (u − v)/τ − ν·v, solved exactly over the period); the position s
// and velocity v are measured at each period's start. The controller is the gain row with its velocity law
// (eq. 15), or the PI.
//   gain margin   the factor the loop gain may grow by before the loop oscillates: 1/|G| where the
//                 return ratio G(e^jθ), the loop broken at the drive's input, crosses the negative real
//                 axis inside the unit circle;
//   delay margin  the transport delay the loop tolerates on top of its own, in periods: the smallest
//                 extra delay (fractions of a period included: the set-point then changes within the
//                 period) that puts a closed-loop pole on the unit circle. It is found from the poles,
//                 not from a phase margin: a sampled loop whose gain near the Nyquist frequency is above
//                 1 loses stability to one more period whatever its phase margin says;
//   lag margin    the factor the drives' lag τ may grow by (a heavier load, a softer-tuned drive)
//                 before a closed-loop pole reaches the unit circle, likewise from the poles.
// Coulomb friction, stiction and the limits are not in the model; the simulated mismatched plants
// (comparison.cpp) check what the margins promise.
#pragma once

#include "platform/mpc.hpp"
#include "platform/pi_controller.hpp"
#include "platform/velocity_command.hpp"

namespace sixdof {

/// The nominal plant of one axis, as the linear model has it.
struct LinearAxis {
  double ts = 0.01;      ///< control period, s
  double tau = 0.015;    ///< velocity-loop lag, s (> 0)
  double viscous = 0;    ///< 1/s
  int delay = 1;         ///< transport delay, periods (0..64)
};

struct LoopMargins {
  bool stable = false;         ///< every closed-loop pole inside the unit circle
  double spectral_radius = 0;  ///< the largest closed-loop pole's magnitude
  double gain = 0;             ///< factor (∞ when G never crosses the negative real axis inside |G| < 1)
  double delay_periods = 0;    ///< periods (∞ when above kMaxDelayMargin)
  double lag = 0;              ///< the factor the drives' lag τ may grow by (∞ when above kMaxLagMargin)
  double crossover_hz = 0;     ///< the lowest gain crossover |G| = 1, Hz (the loop's bandwidth)
};

/// Delay margins are searched up to this many periods, lag margins up to this factor.
constexpr double kMaxDelayMargin = 16;
constexpr double kMaxLagMargin = 8;

/// The MPC gain row `row` with velocity law `law`. Under the offset-free law the integral of the error acts
/// only at rest: the margins are the worse of the loop with it and without it.
LoopMargins mpc_loop_margins(const MpcGainRow<float>& row, VelocityLaw law, const LinearAxis& axis);
/// The PI (its feed-forward acts on the reference only and does not change the loop).
LoopMargins pi_loop_margins(const PiGains<double>& gains, const LinearAxis& axis);

/// What a tuning requires of every group's loop (0: nothing).
struct RequiredMargins {
  double gain = 0;           ///< factor
  double delay_periods = 0;  ///< periods
  double lag = 0;            ///< factor on τ
  bool any() const { return gain > 0 || delay_periods > 0 || lag > 0; }
};

/// 0 when the loop is stable with its gain raised by every factor up to `required.gain`, its delay by
/// every eighth of a period up to `required.delay_periods` and its lag τ by every factor up to
/// `required.lag` (checked on the closed-loop poles: eight gains and lags, and the delays on a grid that
/// holds the whole periods, where a sampled loop is weakest); otherwise the share of the points that fail, plus 1 + (ρ − 1) when the
/// nominal loop is unstable: how far a candidate is from the requirement, for the tuner.
double mpc_margin_shortfall(const MpcGainRow<float>& row, VelocityLaw law, const LinearAxis& axis,
                            const RequiredMargins& required);
double pi_margin_shortfall(const PiGains<double>& gains, const LinearAxis& axis, const RequiredMargins& required);

}  // namespace sixdof
