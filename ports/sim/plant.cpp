#include "ports/sim/plant.hpp"

#include <cmath>

namespace sixdof::sim {
namespace {

constexpr double kMinSubstep = 1e-5;

/// φ1(z) = (1 − e^−z)/z and φ2(z) = (z − 1 + e^−z)/z², by series near 0 where
/// the closed forms cancel.
void phi(double z, double& phi1, double& phi2) {
  if (z < 0.5) {
    // φ1 = Σ (−z)^n/(n+1)!, φ2 = Σ (−z)^n/(n+2)!; 16 terms leave < 1e-17.
    double term1 = 1.0, term2 = 0.5;  // n = 0
    phi1 = 0;
    phi2 = 0;
    for (int n = 0; n < 16; ++n) {
      phi1 += term1;
      phi2 += term2;
      term1 *= -z / double(n + 2);
      term2 *= -z / double(n + 3);
    }
    return;
  }
  const double e = std::exp(-z);
  phi1 = (1.0 - e) / z;
  phi2 = (z - 1.0 + e) / (z * z);
}

double sign(double x) { return x > 0 ? 1.0 : (x < 0 ? -1.0 : 0.0); }

}  // namespace

PlantParams default_plant_params() {
  PlantParams p{};
  // Velocity loop closed at about 10 Hz on the load side (1/(2π·15 ms) = 10.6 Hz):
  // a ball-screw cylinder carrying its share of the payload, with the drive's
  // setpoint and velocity filters; the motor-side loop alone would be faster.
  p.leg.tau_s = 0.015;
  // 4800 rpm of a 5 mm lead screw, below the ~5000 rpm maximum of a 400–750 W
  // servo motor, with margin over the ~0.3 m/s the planner asks of a leg.
  p.leg.max_velocity = 0.4;
  // The drive's torque limit as an acceleration (0.4 g), twice the planner's
  // 2 m/s² so the controller keeps authority for corrections.
  p.leg.max_acceleration = 4.0;
  // Uncompensated screw, bearing and seal friction: break-away command
  // tau·coulomb = 0.75 mm/s; 3 % velocity error at 25 mm/s, 0.2 % at 0.3 m/s.
  p.leg.coulomb = 0.05;
  // Adds tau·viscous = 0.75 % proportional velocity error at any speed.
  p.leg.viscous = 0.5;
  // 5 mm lead over 5000 counts/rev (1250-line incremental encoder, ×4).
  p.leg.encoder_resolution = 1e-6;
  // About one count of jitter (electrical noise, mechanical vibration).
  p.leg.position_noise = 1e-6;
  // A drive's filtered velocity estimate from a 1 µm encoder: ~0.2 mm/s rms.
  p.leg.velocity_noise = 2e-4;
  // CiA 402 cyclic synchronous velocity: a target received after SYNC k is
  // applied at SYNC k + 1.
  p.leg.transport_delay_cycles = 1;
  // The motion is solved exactly at any substep; this resolves stroke-stop
  // contact to 1 ms, half the shortest control period.
  p.leg.substep_s = 1e-3;
  p.seed = 1;
  return p;
}

ParamCheck check_params(const PlantParams& p) {
  const LegServoParams& l = p.leg;
  struct Rule {
    const char* field;
    double value;
    bool positive;  // else: not negative
  };
  const Rule rules[] = {
      {"tau_s", l.tau_s, true},
      {"max_velocity", l.max_velocity, true},
      {"max_acceleration", l.max_acceleration, true},
      {"coulomb", l.coulomb, false},
      {"viscous", l.viscous, false},
      {"encoder_resolution", l.encoder_resolution, false},
      {"position_noise", l.position_noise, false},
      {"velocity_noise", l.velocity_noise, false},
      {"substep_s", l.substep_s, true},
  };
  for (const Rule& r : rules) {
    if (!std::isfinite(r.value)) return {r.field, "must be finite"};
    if (r.positive && !(r.value > 0)) return {r.field, "must be positive"};
    if (!r.positive && r.value < 0) return {r.field, "must not be negative"};
  }
  if (!(l.coulomb < l.max_acceleration)) {
    return {"coulomb", "must be below max_acceleration (the drive could never break away)"};
  }
  if (l.transport_delay_cycles < 0 || l.transport_delay_cycles > kMaxTransportDelay) {
    return {"transport_delay_cycles", "must be an integer from 0 to 4"};
  }
  if (l.substep_s < kMinSubstep || l.substep_s > kMaxSubstep) {
    return {"substep_s", "must be from 1e-5 to 0.01 s"};
  }
  return {};
}

const char* to_string(ResetStatus s) {
  switch (s) {
    case ResetStatus::Ok:
      return "ok";
    case ResetStatus::InvalidParams:
      return "invalid_params";
    case ResetStatus::InvalidPose:
      return "invalid_pose";
  }
  return "unknown";
}

ResetStatus Plant::reset(const Geometry<double>& geometry, const Vector6<double>& pose, const PlantParams& params) {
  ready_ = false;
  if (!check_params(params).ok()) return ResetStatus::InvalidParams;
  for (int i = 0; i < kAxes; ++i) {
    if (!std::isfinite(pose(i))) return ResetStatus::InvalidPose;
  }
  const Vector6<double> leg_lengths = LegVectors<double>(geometry, pose).lengths;
  for (int i = 0; i < kLegs; ++i) {
    if (!(leg_lengths(i) >= geometry.leg_min && leg_lengths(i) <= geometry.leg_max)) return ResetStatus::InvalidPose;
  }
  geometry_ = geometry;
  params_ = params;
  rng_ = Rng(params.seed);
  full_ = factors(params.leg, params.leg.substep_s);
  pose_ = pose;
  length_ = leg_lengths;
  velocity_.setZero();
  latest_.setZero();
  applied_.setZero();
  for (Vector6<double>& c : ring_) c.setZero();
  head_ = 0;
  flags_ = PlantFlags{};
  time_ = 0;
  cycles_ = 0;
  ready_ = true;
  return ResetStatus::Ok;
}

bool Plant::command(const Vector6<double>& leg_velocity) {
  for (int i = 0; i < kLegs; ++i) {
    if (!std::isfinite(leg_velocity(i))) return false;
  }
  latest_ = leg_velocity;
  return true;
}

Plant::StepFactors Plant::factors(const LegServoParams& leg, double h) {
  StepFactors f;
  f.h = h;
  double p1 = 0, p2 = 0;
  phi((1.0 / leg.tau_s + leg.viscous) * h, p1, p2);
  f.k_linear = h * p1;
  f.m_linear = h * h * p2;
  phi(leg.viscous * h, p1, p2);
  f.k_limited = h * p1;
  f.m_limited = h * h * p2;
  return f;
}

void Plant::substep(const StepFactors& f) {
  const LegServoParams& p = params_.leg;
  for (int i = 0; i < kLegs; ++i) {
    const double u = applied_(i);
    double v = velocity_(i);
    double l = length_(i);
    // The substep is cut at the events that change the regime: the velocity
    // reaching zero (the leg stops; it then sticks or breaks away) and leaving
    // the acceleration limit. Each piece is solved exactly and ends at one
    // event at most; a substep holds three at most (braking at the limit to
    // zero, breaking away the other way at the limit, leaving the limit).
    double left = f.h;
    StepFactors part;
    const StepFactors* now = &f;
    bool force_linear = false;  // just left the acceleration limit
    for (int piece = 0; piece < 6 && left > 1e-9 * f.h; ++piece) {
      if (piece > 0) {
        part = factors(p, left);
        now = &part;
      }
      double demand = (u - v) / p.tau_s;
      const bool limited = !force_linear && std::fabs(demand) > p.max_acceleration;
      force_linear = false;
      if (limited) demand = std::copysign(p.max_acceleration, demand);
      if (v == 0 && std::fabs(demand) <= p.coulomb) break;  // sticking
      // Friction opposes the motion, or at rest the direction the drive pushes.
      const double s = v != 0 ? sign(v) : sign(demand);
      const double a0 = demand - p.coulomb * s - p.viscous * v;
      const double v1 = v + a0 * (limited ? now->k_limited : now->k_linear);
      // The velocity moves monotonically from v to v1: the first event on the way.
      auto on_the_way = [&](double x) { return x != v && (x - v) * (v1 - x) >= 0; };
      const double boundary = u - demand * p.tau_s;  // |u − v| = tau·max_acceleration
      double target = v1;
      bool event = false;
      if (on_the_way(0.0)) {
        target = 0.0;
        event = true;
      }
      if (limited && on_the_way(boundary) && std::fabs(boundary - v) < std::fabs(target - v)) {
        target = boundary;
        event = true;
      }
      if (!event) {
        l += v * left + a0 * (limited ? now->m_limited : now->m_linear);
        v = v1;
        break;
      }
      // When v + a0·(1 − e^(−λt))/λ reaches the target.
      const double lambda = limited ? p.viscous : 1.0 / p.tau_s + p.viscous;
      const double dv = target - v;
      double t = lambda > 0 ? -std::log1p(-std::fmin(dv * lambda / a0, 1.0)) / lambda : dv / a0;
      t = std::fmin(std::fmax(t, 0.0), left);
      double p1 = 0, p2 = 0;
      phi(lambda * t, p1, p2);
      l += v * t + a0 * t * t * p2;
      v = target;
      force_linear = target != 0.0;
      left -= t;
    }
    if (l >= geometry_.leg_max) {
      l = geometry_.leg_max;
      if (v > 0) v = 0;
      flags_.at_max |= uint8_t(1u << i);
    } else if (l <= geometry_.leg_min) {
      l = geometry_.leg_min;
      if (v < 0) v = 0;
      flags_.at_min |= uint8_t(1u << i);
    }
    velocity_(i) = v;
    length_(i) = l;
  }
}

bool Plant::advance(double dt) {
  if (!ready_ || !std::isfinite(dt) || !(dt > 0) || dt > kMaxAdvance) return false;
  const LegServoParams& p = params_.leg;

  // The transport delay: this advance acts on the command of `delay` cycles ago.
  ring_[head_] = latest_;
  const int ring = kMaxTransportDelay + 1;
  const Vector6<double>& delayed = ring_[(head_ - p.transport_delay_cycles + ring) % ring];
  head_ = (head_ + 1) % ring;

  flags_.at_min = flags_.at_max = flags_.velocity_limited = 0;
  for (int i = 0; i < kLegs; ++i) {
    applied_(i) = delayed(i);
    if (std::fabs(applied_(i)) > p.max_velocity) {
      applied_(i) = std::copysign(p.max_velocity, applied_(i));
      flags_.velocity_limited |= uint8_t(1u << i);
    }
  }

  // Whole substeps, then the remainder (if it is more than rounding).
  const double h = p.substep_s;
  const int whole = int(dt / h + 1e-9);
  for (int n = 0; n < whole; ++n) substep(full_);
  const double rest = dt - whole * h;
  if (rest > 1e-9 * h) substep(factors(p, rest));
  time_ += dt;
  ++cycles_;

  FkOptions<double> options;
  options.tolerance = 1e-10;
  options.max_iterations = 20;
  const FkResult<double> fk = forward_kinematics(geometry_, length_, pose_, options);
  flags_.fk_failed = !fk.converged;
  flags_.fk_reason = fk.reason;
  if (fk.converged) pose_ = fk.pose;
  return true;
}

LegMeasurement Plant::measure() {
  const LegServoParams& p = params_.leg;
  LegMeasurement m;
  for (int i = 0; i < kLegs; ++i) {
    const double noisy = length_(i) + p.position_noise * rng_.normal();
    const double q = p.encoder_resolution;
    m.position(i) = q > 0 ? q * std::floor(noisy / q + 0.5) : noisy;
    m.velocity(i) = velocity_(i) + p.velocity_noise * rng_.normal();
  }
  return m;
}

}  // namespace sixdof::sim
