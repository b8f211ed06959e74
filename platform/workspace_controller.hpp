// The workspace controller: one control period of DESIGN §3 without the I/O.
// Measured leg lengths and velocities in, leg velocity set-points out:
//   1. FK, warm-started from the pose predicted from the last pose and pose rate; on failure retried
//      from the MPR seed
//   2. pose rates from the leg velocities through the inverse Jacobian (the FK's last Newton step's
//      factors when it took one: the prediction leaves that step micrometres from the answer)
//   3. the reference: the planned trajectory at the controller's time (under MPC the reference windows,
//      kept from period to period: one new sample per axis and period), planned in the operator's
//      coordinates and mapped to the platform's (platform/operator_frames.hpp) when frames are set
//   4. per axis: MPC on the reference window (u = Kx·X + Kr·Yr) or PI, then the
//      velocity law (eq. 15) with limits
//   5. platform velocity (linear, Euler rates) → leg velocities through the Jacobian,
//      scaled down together if any leg would exceed its speed limit.
// Each stage is a function below that step() calls (and the cycle benchmark times).
// The firmware wraps this with the drives, the protocol and the supervisor; the
// host simulator closes it around the plant model. No heap, no exceptions.
#pragma once

#include <cstdint>

#include "platform/forward_kinematics.hpp"
#include "platform/mpc.hpp"
#include "platform/mpr_seed.hpp"
#include "platform/operator_frames.hpp"
#include "platform/pi_controller.hpp"
#include "platform/trajectory.hpp"

namespace sixdof {

enum class ControllerKind : uint8_t { Mpc, Pi };

enum class CycleStatus : uint8_t {
  Ok,
  FkFailed,  ///< neither the warm start nor the MPR seed converged: zero command
  Singular,  ///< the Jacobian at the pose could not be factored: zero command
};

inline const char* to_string(ControllerKind k) { return k == ControllerKind::Mpc ? "mpc" : "pi"; }
inline const char* to_string(CycleStatus s) {
  switch (s) {
    case CycleStatus::Ok:
      return "ok";
    case CycleStatus::FkFailed:
      return "fk_failed";
    case CycleStatus::Singular:
      return "singular";
  }
  return "unknown";
}

/// Holding still on target. Once an axis's reference has stopped (past the plan's end), an axis that is
/// on target and at rest is held: its command is exactly 0 and its integrator (the offset-free law's z,
/// the PI integral) keeps its value, until its filtered error leaves `out` or a new motion starts.
/// Friction (stiction) keeps a leg commanded to zero where it is, so the legs stop and stay: no integrator
/// creeps through the break-away force into a limit cycle. On target and at rest: the filtered error
/// |ē| ≤ `in`, the error |e| ≤ `out`, and the filtered rate |v̄| ≤ `rate` (an axis still coasting
/// through the window is not held; its set-point may be anything below the break-away). ē and v̄ go through a first-order filter of
/// weight `filter` per period (it averages the encoder noise: ~1 µm, a few µm on x and y). A window of 0
/// turns holding off for that kind of axis.
template <class S>
struct HoldWindow {
  S linear_in = S(2e-6), linear_out = S(4.5e-6), linear_rate = S(5e-4);     ///< m, m/s
  S angular_in = S(6e-6), angular_out = S(1.5e-5), angular_rate = S(2.5e-3);  ///< rad (0.00034°, 0.00086°), rad/s
  S filter = S(0.125);                                                        ///< of the new value per period
  /// The offset-free law integrates the error only within this zone of the stopped reference (a stop's
  /// braking or a step to a new hold pose is no error to integrate).
  S linear_zone = S(5e-4), angular_zone = S(1.75e-3);  ///< m (0.5 mm), rad (0.1°)
};

template <class S>
struct ControllerSettings {
  S ts = S(0.01);  ///< control period, s
  ControllerKind kind = ControllerKind::Mpc;
  VelocityLaw law = VelocityLaw::Paper;
  CommandLimits<S> limits[kAxes] = {};  ///< per pose axis
  MpcGainRow<S> mpc[kAxes];             ///< per pose axis
  PiGains<S> pi[kAxes] = {};
  S max_leg_velocity = S(0.3);  ///< m/s, the drives' limit
  FkOptions<S> fk{S(1e-6), 12, S(1.2), S(2), 1};  ///< one Newton step at least (FkOptions::min_iterations)
  HoldWindow<S> hold;
};

template <class S>
struct CycleResult {
  CycleStatus status = CycleStatus::Ok;
  Vector6<S> leg_velocity = Vector6<S>::Zero();  ///< set-points for the drives, m/s
  Vector6<S> pose = Vector6<S>::Zero();          ///< estimated (FK)
  Vector6<S> pose_rate = Vector6<S>::Zero();     ///< linear velocity and Euler rates
  Vector6<S> reference = Vector6<S>::Zero();     ///< planned pose at this time
  Vector6<S> reference_rate = Vector6<S>::Zero();
  Vector6<S> acceleration = Vector6<S>::Zero();   ///< U per axis after limits
  Vector6<S> axis_velocity = Vector6<S>::Zero();  ///< Vr per axis
  uint8_t saturated = 0;                          ///< bit per axis: a limit was active
  uint8_t held = 0;  ///< bit per axis: held still on target (HoldWindow), its command 0
  bool leg_speed_limited = false;
  int fk_iterations = 0;
  bool fk_cold_start = false;  ///< the MPR seed was needed
};

// --- The stages of one period, in the order step() calls them (the cycle benchmark times each). ---

template <class S>
struct PoseEstimate {
  FkResult<S> fk;
  int iterations = 0;       ///< Newton steps of both attempts
  bool cold_start = false;  ///< the warm start failed and the MPR seed was used
};

/// 1. Forward kinematics: Newton–Raphson warm-started from `guess` (the predicted pose); on failure retried
/// from the MPR seed (when there is one). `last_step` (optional) receives the last Newton step's factors;
/// `refine` (optional) are earlier factors for a refining step (FkOptions::min_iterations).
template <class S>
PoseEstimate<S> estimate_pose(const Geometry<S>& g, const MprSeed<S>* seed, const Vector6<S>& leg_length,
                              const Vector6<S>& guess, const FkOptions<S>& options,
                              NewtonStep<S>* last_step = nullptr, const NewtonStep<S>* refine = nullptr) {
  PoseEstimate<S> e;
  e.fk = forward_kinematics(g, leg_length, guess, options, last_step, refine);
  e.iterations = e.fk.iterations;
  if (!e.fk.converged && seed != nullptr) {
    e.fk = forward_kinematics(g, leg_length, (*seed)(leg_length), options, last_step);
    e.iterations += e.fk.iterations;
    e.cold_start = true;
  }
  return e;
}

/// 2. The Jacobian at `pose` and the pose rates that explain the measured leg rates, J·q̇ = l̇; false
/// when J cannot be factored (a singular pose). With `fk_step` (the FK's last Newton step) taken within
/// kNewtonReuse of `pose`, its Jacobian and factors are used instead of new ones.
template <class S>
bool pose_rates(const Geometry<S>& g, const Vector6<S>& pose, const Vector6<S>& leg_rate, Matrix6<S>* j,
                Vector6<S>* rate, const NewtonStep<S>* fk_step = nullptr) {
  if (serves(fk_step, pose)) {
    *j = fk_step->jacobian;
    *rate = fk_step->lu.solve(leg_rate);
    return true;
  }
  const LegVectors<S> legs(g, pose);
  *j = jacobian(legs);
  LuSolver<S, 6> lu;
  if (!lu.factor(*j, min_jacobian_pivot<S>())) return false;
  *rate = lu.solve(leg_rate);
  return true;
}

/// 4 for one axis under MPC: the gain row on its reference window (u = Kx·X + Kr·Yr) and the velocity
/// law with the limits. (The PI law is PiController::step.)
template <class S>
VelocityCommand<S> mpc_command(const ControllerSettings<S>& c, int axis, const S* window, S position, S velocity,
                               S previous_command, S integral = S(0)) {
  const S u = mpc_acceleration(c.mpc[axis], position, velocity, window, previous_command, integral);
  return velocity_command(c.law, u, velocity, previous_command, c.ts, c.limits[axis]);
}

/// 3–4 for one axis under MPC, from scratch: its reference window at the controller's time t, then the above.
template <class S>
VelocityCommand<S> mpc_command(const ControllerSettings<S>& c, int axis, const Trajectory<S>& trajectory, S t,
                               S position, S velocity, S previous_command) {
  S window[kMpcMaxReference];
  trajectory.reference_window(axis, t, c.ts, c.mpc[axis].horizon, window);
  return mpc_command(c, axis, window, position, velocity, previous_command);
}

/// 3. The six reference windows (Trajectory::reference_window: position and velocity at t, t + ts, ...,
/// t + N·ts), kept from period to period: when t is one period on from the last update (within
/// kSameTime), each window moves up by one sample and only its new last sample is evaluated — one profile
/// evaluation per axis instead of N + 1. The reused samples were taken at most kSameTime·ts from their
/// nominal times (a float clock's rounding), a reference error below 1e-3·ts·v.
template <class S>
class ReferenceWindows {
 public:
  static constexpr S kSameTime = S(1e-3);  ///< of ts

  /// Forgets the windows (a new plan).
  void invalidate() { valid_ = false; }

  /// `frames` (null or identity: none): the trajectory is the operator's, each sample is mapped to the
  /// platform's pose and rates (OperatorFrames::to_platform), one mapping per distinct horizon.
  void update(const Trajectory<S>& trajectory, const OperatorFrames<S>* frames, S t, S ts,
              const MpcGainRow<S> (&rows)[kAxes]) {
    using std::abs;
    const bool next = valid_ && ts == ts_ && abs(t - (t_ + ts)) <= kSameTime * ts;
    if (frames != nullptr && !frames->identity()) {
      update_mapped(trajectory, *frames, next, t, ts, rows);
    } else {  // the platform's own trajectory: each axis on its own (the cycle's usual case, kept short)
      for (int i = 0; i < kAxes; ++i) {
        const int n = rows[i].horizon;
        Ring& r = ring_[i];
        if (next && n == horizon_[i]) {
          r.push(n, trajectory.axis_at(i, t + S(n) * ts));
        } else {
          trajectory.reference_window(i, t, ts, n, r.buf);
          r.mirror(n);
          horizon_[i] = n;
        }
      }
    }
    t_ = t;
    ts_ = ts;
    valid_ = true;
  }
  /// Axis `axis`'s window: 2(N+1) contiguous values.
  const S* window(int axis) const { return ring_[axis].buf + ring_[axis].head; }

 private:
  /// A window of length L kept twice over (buf[k] == buf[k + L]), so that the L values from any head
  /// are contiguous and moving the window on writes one sample instead of shifting the others.
  struct Ring {
    S buf[2 * kMpcMaxReference] = {};
    int head = 0;
    /// The window starts one sample later; its new last sample goes in twice.
    void push(int n, const AxisSample<S>& a) {
      const int length = 2 * (n + 1);
      head = head + 2 == length ? 0 : head + 2;
      const int p = head + length - 2;
      const int m = p >= length ? p - length : p + length;
      buf[p] = buf[m] = a.position;
      buf[p + 1] = buf[m + 1] = a.velocity;
    }
    /// A window written from buf[0]: its copy after it, head at 0.
    void mirror(int n) {
      const int length = 2 * (n + 1);
      for (int k = 0; k < length; ++k) buf[length + k] = buf[k];
      head = 0;
    }
  };
  /// update() through the operator's frames: each sample time is mapped once (all six axes), and the
  /// axes that share a horizon share it.
  void update_mapped(const Trajectory<S>& trajectory, const OperatorFrames<S>& frames, bool next, S t, S ts,
                     const MpcGainRow<S> (&rows)[kAxes]) {
    S mapped_t = S(0);
    bool have = false;
    Vector6<S> position, velocity;
    auto sample = [&](int i, S at) {
      if (!have || mapped_t != at) {
        const TrajectorySample<S> s = trajectory.at(at);
        frames.to_platform(s.position, s.velocity, &position, &velocity);
        mapped_t = at;
        have = true;
      }
      return AxisSample<S>{position(i), velocity(i), S(0)};
    };
    for (int i = 0; i < kAxes; ++i) {
      const int n = rows[i].horizon;
      Ring& r = ring_[i];
      if (next && n == horizon_[i]) {
        r.push(n, sample(i, t + S(n) * ts));
      } else {
        for (int k = 0; k <= n; ++k) {
          const AxisSample<S> a = sample(i, t + S(k) * ts);
          r.buf[2 * k] = a.position;
          r.buf[2 * k + 1] = a.velocity;
        }
        r.mirror(n);
        horizon_[i] = n;
      }
    }
  }

  Ring ring_[kAxes];
  int horizon_[kAxes] = {};
  S t_ = S(0), ts_ = S(0);
  bool valid_ = false;
};

/// 5. Platform velocity (linear, Euler rates) to leg velocities, J·Vr, scaled down together when any leg
/// would exceed the drives' limit (`limited` says so).
template <class S>
Vector6<S> leg_velocities(const Matrix6<S>& j, const Vector6<S>& axis_velocity, S max_leg_velocity, bool* limited) {
  Vector6<S> v = j * axis_velocity;
  const S fastest = v.cwiseAbs().maxCoeff();
  *limited = fastest > max_leg_velocity;
  if (*limited) v *= max_leg_velocity / fastest;
  return v;
}

template <class S>
class WorkspaceController {
 public:
  /// Starts from rest at `pose` (which must be the platform's pose), holding it.
  void reset(const Geometry<S>& geometry, const MprSeed<S>* seed, const Vector6<S>& pose) {
    geometry_ = &geometry;
    seed_ = seed;
    pose_ = pose;
    pose_rate_ = Vector6<S>::Zero();
    last_command_ = Vector6<S>::Zero();
    integral_.setZero();
    steps_[0].valid = steps_[1].valid = false;
    filtered_error_ = Vector6<S>::Zero();
    filtered_rate_ = Vector6<S>::Zero();
    held_ = 0;
    for (PiController<S>& p : pi_) p.reset();
    hold(pose);
  }

  /// The operator's frames the trajectories are expressed in (platform/operator_frames.hpp): every reference
  /// sample is mapped to the platform pose and rates the axes track. Null or identity: the trajectories are
  /// the platform frame's. The frames must outlive the controller's use of them.
  void set_frames(const OperatorFrames<S>* frames) {
    frames_ = frames;
    windows_.invalidate();
  }

  /// Follows `trajectory` from time `start` (s, the clock of step()).
  void follow(const Trajectory<S>& trajectory, S start) {
    trajectory_ = trajectory;
    start_ = start;
    windows_.invalidate();
    integral_.setZero();
  }
  /// Plans nothing; keeps the platform at `pose`. Holding the end of the current plan keeps the offset-
  /// free law's integral; holding another pose (a stream's next set-point, a stop) starts it from 0.
  void hold(const Vector6<S>& pose) {
    if (!(trajectory_.at(trajectory_.duration()).position == pose)) integral_.setZero();
    // A zero-length plan of finite poses cannot fail; its limits are never used.
    std::array<AxisLimits<S>, kAxes> unused{};
    for (auto& l : unused) l = AxisLimits<S>{S(1), S(1), S(1)};
    trajectory_.plan(pose, pose, unused, ProfileShape::Trapezoidal);
    start_ = S(0);
    windows_.invalidate();
  }

  const Trajectory<S>& trajectory() const { return trajectory_; }
  S trajectory_start() const { return start_; }

  CycleResult<S> step(const ControllerSettings<S>& c, const Vector6<S>& leg_length, const Vector6<S>& leg_rate, S now) {
    using std::abs;
    CycleResult<S> r;
    // 1. Forward kinematics from the predicted pose (one period on at the last pose rate).
    // The Newton step it takes goes into the other of the two buffers; the last one taken refines a guess
    // already within the tolerance (FkOptions::min_iterations) without a new Jacobian.
    NewtonStep<S>& fk_step = steps_[1 - current_step_];
    const NewtonStep<S>& kept = steps_[current_step_];
    fk_step.valid = false;
    const Vector6<S> guess = predicted_pose(c.ts);
    const PoseEstimate<S> e = estimate_pose(*geometry_, seed_, leg_length, guess, c.fk, &fk_step, &kept);
    if (fk_step.valid) current_step_ = 1 - current_step_;
    r.fk_iterations = e.iterations;
    r.fk_cold_start = e.cold_start;
    if (!e.fk.converged) return stop(r, CycleStatus::FkFailed);
    pose_ = e.fk.pose;
    r.pose = pose_;
    // 2. Pose rates.
    Matrix6<S> j;
    if (!pose_rates(*geometry_, pose_, leg_rate, &j, &r.pose_rate, &steps_[current_step_]))
      return stop(r, CycleStatus::Singular);
    pose_rate_ = r.pose_rate;
    // 3. The reference at the controller's time (under MPC the first sample of each window).
    const S t = now - start_;
    const bool mpc = c.kind == ControllerKind::Mpc;
    if (mpc) {
      windows_.update(trajectory_, frames_, t, c.ts, c.mpc);
      for (int i = 0; i < kAxes; ++i) {
        r.reference(i) = windows_.window(i)[0];
        r.reference_rate(i) = windows_.window(i)[1];
      }
    } else {
      windows_.invalidate();
      const TrajectorySample<S> ref = trajectory_.at(t);
      r.reference = ref.position;
      r.reference_rate = ref.velocity;
      if (frames_ != nullptr && !frames_->identity())
        frames_->to_platform(ref.position, ref.velocity, &r.reference, &r.reference_rate);
    }
    // 4. Per axis: held still on target, or MPC on the reference window, or PI; the velocity law with
    // the limits.
    const bool resting = t >= trajectory_.duration();
    update_hold(c.hold, resting, r.reference, r.pose_rate);
    r.held = held_;
    for (int i = 0; i < kAxes; ++i) {
      if ((held_ & (1u << i)) != 0) {
        r.acceleration(i) = S(0);
        r.axis_velocity(i) = S(0);
        pi_[i].hold();
        continue;
      }
      const VelocityCommand<S> v =
          mpc ? mpc_command(c, i, windows_.window(i), pose_(i), r.pose_rate(i), last_command_(i), integral_(i))
              : pi_[i].step(c.pi[i], r.reference(i), r.reference_rate(i), pose_(i), c.ts, c.limits[i]);
      r.acceleration(i) = v.acceleration;
      r.axis_velocity(i) = v.velocity;
      if (v.saturated) r.saturated |= uint8_t(1u << i);
    }
    last_command_ = r.axis_velocity;
    // 5. Leg velocities, scaled together to the drives' limit.
    r.leg_velocity = leg_velocities(j, r.axis_velocity, c.max_leg_velocity, &r.leg_speed_limited);
    // The offset-free law's integral of the error, z(k+1) = z(k) + ts·(s(k) − s_r(k)), once the reference
    // has stopped (a new motion starts it from 0: the move itself is followed by the rows' feed-forward
    // and feedback). Anti-windup by conditional integration: an axis whose command a limit changed or
    // that is held, or every axis when the legs' speed limit scaled the command down, keeps its z.
    if (mpc && resting && !r.leg_speed_limited) {
      for (int i = 0; i < kAxes; ++i) {
        const S error = pose_(i) - r.reference(i);
        const S zone = i < 3 ? c.hold.linear_zone : c.hold.angular_zone;
        if (c.mpc[i].law == MpcLaw::OffsetFree && ((r.saturated | r.held) & (1u << i)) == 0 && abs(error) <= zone)
          integral_(i) += c.ts * error;
      }
    }
    return r;
  }

  const Vector6<S>& pose() const { return pose_; }
  // What the next step() starts from, for replays of its stages (tools/bench/cycle_bench.cpp).
  Vector6<S> predicted_pose(S ts) const { return pose_ + pose_rate_ * ts; }  ///< step()'s FK guess
  const NewtonStep<S>& kept_newton_step() const { return steps_[current_step_]; }
  const ReferenceWindows<S>& reference_windows() const { return windows_; }
  const Vector6<S>& integral() const { return integral_; }
  const Vector6<S>& last_command() const { return last_command_; }

 private:
  /// HoldWindow: the filtered errors and rates, and which axes are held; `resting`: the reference has
  /// stopped.
  void update_hold(const HoldWindow<S>& w, bool resting, const Vector6<S>& reference, const Vector6<S>& rate) {
    using std::abs;
    filtered_error_ += w.filter * ((pose_ - reference) - filtered_error_);
    filtered_rate_ += w.filter * (rate - filtered_rate_);
    if (!resting) {  // nothing is held while the reference moves
      held_ = 0;
      return;
    }
    for (int i = 0; i < kAxes; ++i) {
      const bool linear = i < 3;
      const S in = linear ? w.linear_in : w.angular_in, out = linear ? w.linear_out : w.angular_out;
      const S still = linear ? w.linear_rate : w.angular_rate;
      const uint8_t bit = uint8_t(1u << i);
      const S f = abs(filtered_error_(i));
      if (!(in > S(0)) || ((held_ & bit) != 0 && !(f <= out))) {
        held_ = uint8_t(held_ & ~bit);
      } else if (f <= in && abs(pose_(i) - reference(i)) <= out && abs(filtered_rate_(i)) <= still) {
        held_ = uint8_t(held_ | bit);
      }
    }
  }

  CycleResult<S> stop(CycleResult<S>& r, CycleStatus status) {
    r.status = status;
    r.pose = pose_;
    r.leg_velocity.setZero();
    pose_rate_.setZero();
    last_command_.setZero();
    integral_.setZero();
    held_ = 0;
    return r;
  }

  const Geometry<S>* geometry_ = nullptr;
  const MprSeed<S>* seed_ = nullptr;
  const OperatorFrames<S>* frames_ = nullptr;
  Vector6<S> pose_ = Vector6<S>::Zero();
  Vector6<S> pose_rate_ = Vector6<S>::Zero();  ///< the last estimate, for the next period's FK guess
  Vector6<S> last_command_ = Vector6<S>::Zero();
  Vector6<S> integral_ = Vector6<S>::Zero();  ///< per axis z, the offset-free law's integral of the error
  NewtonStep<S> steps_[2];                    ///< the FK's last Newton step, and the buffer for the next
  int current_step_ = 0;
  Vector6<S> filtered_error_ = Vector6<S>::Zero();  ///< HoldWindow's ē
  Vector6<S> filtered_rate_ = Vector6<S>::Zero();   ///< HoldWindow's v̄
  uint8_t held_ = 0;                                ///< bit per axis: held (HoldWindow)
  PiController<S> pi_[kAxes];
  Trajectory<S> trajectory_;
  S start_ = S(0);
  ReferenceWindows<S> windows_;
};

}  // namespace sixdof
