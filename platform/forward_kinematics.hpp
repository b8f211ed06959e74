// Forward kinematics: the pose whose leg lengths equal the measured ones, by
// Newton–Raphson with the exact Jacobian, damped where a full step fails: a step
// that does not reduce the residual (or leaves the plausible region) is halved, up
// to max_backtracks times, before it is taken (backtracking line search on the
// max-norm residual). Bounded: at most max_iterations linear solves, each O(6³),
// and at most (max_backtracks + 1)·max_iterations leg-length evaluations; no
// allocation. The guess is either the pose predicted from the last one (warm
// start, one control period away) or the MPR seed (cold start). A full step that
// reduces the residual, the usual case near the answer, costs what plain
// Newton–Raphson costs.
#pragma once

#include <cstdint>

#include "platform/jacobian.hpp"

namespace sixdof {

enum class FkReason : uint8_t {
  Converged,      ///< max |l(pose) − l_measured| ≤ tolerance
  MaxIterations,  ///< still above tolerance after max_iterations steps
  Singular,       ///< the Jacobian at an iterate had a vanishing pivot
  InvalidInput,   ///< a measured length not finite or not positive
  Diverged,       ///< an iterate became non-finite, left the plausible region (every halving of the step
                  ///< too), or overflowed (fixed point)
};

inline const char* to_string(FkReason r) {
  switch (r) {
    case FkReason::Converged:
      return "converged";
    case FkReason::MaxIterations:
      return "max_iterations";
    case FkReason::Singular:
      return "singular";
    case FkReason::InvalidInput:
      return "invalid_input";
    case FkReason::Diverged:
      return "diverged";
  }
  return "unknown";
}

template <class S>
struct FkOptions {
  S tolerance = S(1e-6);  ///< on the leg-length residual, m
  int max_iterations = 12;
  /// An iterate with |roll|, |pitch| or |yaw| above this (rad), or a position
  /// farther than max_offset from the guess, is no platform pose: diverged.
  S max_angle = S(1.2);
  S max_offset = S(2);
  /// Newton steps taken even when the guess already meets the tolerance. The control cycle takes one: a
  /// guess accepted as it is would leave the pose wherever it lies inside the tolerance (a leg residual
  /// up to 1 µm, a few µm of pose), an offset that a controller holding µm at rest would act on. With a
  /// `refine` step that serves the guess (forward_kinematics), that step is its factors' solve only.
  int min_iterations = 0;
  /// Halvings of a Newton step that did not reduce the residual before giving up (Diverged); 0 is plain
  /// Newton–Raphson, every full step taken as it comes.
  int max_backtracks = 8;
};

template <class S>
struct FkResult {
  Vector6<S> pose = Vector6<S>::Zero();
  bool converged = false;
  int iterations = 0;  ///< Newton steps taken (0 when the guess already fits)
  int backtracks = 0;  ///< halvings of those steps (damping)
  S residual = S(0);   ///< max |l(pose) − l_measured| at `pose`, m
  FkReason reason = FkReason::InvalidInput;
};

/// The last Newton step's Jacobian and its LU factors: at the iterate before the answer, which a warm
/// start from a predicted pose leaves micrometres from it. The control cycle reuses them for the pose rates
/// and the leg velocities instead of building and factoring the Jacobian again (valid: a step was taken),
/// and for the next cycles' refining steps while the pose stays within kNewtonReuse of `at`.
template <class S>
struct NewtonStep {
  Matrix6<S> jacobian;
  LuSolver<S, 6> lu;
  bool valid = false;
  Vector6<S> at = Vector6<S>::Zero();  ///< the pose J was taken at
};

/// How far (m, rad; each coordinate) from where a Jacobian was taken it still serves: its entries change
/// by a relative ~distance / leg length, 2e-4 at most, well below what the measured leg rates resolve, and
/// a Newton step with it still converges (at a rate of about that relative error per step).
template <class S>
constexpr S kNewtonReuse = S(1e-4);

template <class S>
bool serves(const NewtonStep<S>* step, const Vector6<S>& pose) {
  return step != nullptr && step->valid && (pose - step->at).cwiseAbs().maxCoeff() <= kNewtonReuse<S>;
}

/// An iterate outside the plausible region of FkOptions (max_angle, max_offset from the guess): no
/// platform pose.
template <class S>
bool implausible(const Vector6<S>& pose, const Vector6<S>& guess, const FkOptions<S>& options) {
  return euler_of(pose).cwiseAbs().maxCoeff() > options.max_angle ||
         (position_of(pose) - position_of(guess)).cwiseAbs().maxCoeff() > options.max_offset;
}

template <class S>
FkResult<S> forward_kinematics(const Geometry<S>& g, const non_deduced_t<Vector6<S>>& measured,
                               const non_deduced_t<Vector6<S>>& guess, const FkOptions<S>& options = FkOptions<S>(),
                               NewtonStep<S>* last_step = nullptr, const NewtonStep<S>* refine = nullptr) {
  using std::abs;
  FkResult<S> r;
  r.pose = guess;
  for (int i = 0; i < kLegs; ++i) {
    if (!is_finite(measured(i)) || !(measured(i) > S(0))) return r;
  }
  begin_overflow_check<S>();
  NewtonStep<S> local;
  NewtonStep<S>& step = last_step != nullptr ? *last_step : local;
  step.valid = false;
  LegVectors<S> legs(g, r.pose);
  Vector6<S> error = legs.lengths - measured;
  r.residual = error.cwiseAbs().maxCoeff();
  for (;;) {
    if (!is_finite(r.residual) || overflowed<S>()) {
      r.reason = FkReason::Diverged;
      return r;
    }
    if (r.residual <= options.tolerance) {
      // Within the tolerance already; a refining step left to take uses `refine`'s factors when they serve.
      const bool refined = r.iterations < options.min_iterations && serves(refine, r.pose);
      if (refined) {
        r.pose -= refine->lu.solve(error);
        ++r.iterations;
      }
      if (refined || r.iterations >= options.min_iterations) {
        r.converged = true;
        r.reason = FkReason::Converged;
        return r;
      }
    }
    if (r.iterations == options.max_iterations) {
      r.reason = FkReason::MaxIterations;
      return r;
    }
    step.jacobian = jacobian(legs);
    if (!step.lu.factor(step.jacobian, min_jacobian_pivot<S>())) {
      step.valid = false;
      r.reason = FkReason::Singular;
      return r;
    }
    step.valid = true;
    step.at = r.pose;
    const Vector6<S> correction = step.lu.solve(error);
    ++r.iterations;
    // The step, halved while it lands outside the plausible region or (damped) does not reduce the residual.
    S share = S(1);
    for (int halvings = 0;; ++halvings) {
      const Vector6<S> trial = r.pose - share * correction;
      const bool wild = implausible(trial, guess, options);
      if (!wild) {
        legs.set(g, trial);
        const Vector6<S> trial_error = legs.lengths - measured;
        const S residual = trial_error.cwiseAbs().maxCoeff();
        if (options.max_backtracks == 0 || (is_finite(residual) && residual < r.residual)) {
          r.pose = trial;
          error = trial_error;
          r.residual = residual;
          break;
        }
      }
      if (halvings == options.max_backtracks) {
        // No halving helped (the residual at the float's floor, say): the full step, as plain Newton takes
        // it, unless it leaves the region.
        const Vector6<S> full = r.pose - correction;
        if (options.max_backtracks == 0 || implausible(full, guess, options)) {
          r.pose = wild ? trial : full;
          r.reason = FkReason::Diverged;
          return r;
        }
        r.pose = full;
        legs.set(g, full);
        error = legs.lengths - measured;
        r.residual = error.cwiseAbs().maxCoeff();
        break;
      }
      share = share * S(0.5);
      ++r.backtracks;
    }
  }
}

}  // namespace sixdof
