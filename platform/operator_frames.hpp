// The operator's coordinate systems: a work frame, a tool frame and a pivot point, and the maps
// between the operator pose (what the operator commands) and the platform pose (what the kinematics
// take). Pure math: no state beyond the three frames and what set() derives from them.
//
// Convention (poses are Vector6 = (x, y, z, roll, pitch, yaw), R = Rz(yaw)·Ry(pitch)·Rx(roll) as in
// platform/pose.hpp; m, rad, s):
//   work frame W   T_bw = (R_w, p_w): the pose of the work frame in the base frame.
//   tool frame T   T_pt = (R_t, p_t): the pose of the tool frame in the platform frame.
//   pivot c        a point fixed to the platform, in platform-frame coordinates.
//                  k = R_tᵀ·(c − p_t) is the pivot in tool-frame coordinates.
//   operator pose  O = (q, φ): R(φ) is the orientation of the tool frame in the work frame, and the
//                  tool frame's origin, in work coordinates, is
//                      o = q + (I − R(φ))·k.
//                  So q is the tool origin's position at zero rotation, φ turns about the pivot, and the
//                  pivot's work-frame position q + k does not depend on φ. With the pivot at the tool
//                  origin, k = 0 and q is the tool origin's position at every orientation.
//   platform pose  P = (x_p, φ_p):  R_p = R_w·R(φ)·R_tᵀ,   x_p = p_w + R_w·o − R_p·p_t,
//                  φ_p from R_p: roll = atan2(r32, r33), pitch = −asin(r31) (argument clamped to
//                  [−1, 1]), yaw = atan2(r21, r11); pitch is in [−90°, 90°], roll and yaw in (−180°, 180°].
// With all three frames zero (identity) P = O exactly: identity() is then true and the maps return their
// input unchanged, bit for bit.
//
// Rates: O's time derivative is (q̇, φ̇) (Euler rates), P's is (ẋ_p, φ̇_p). The Euler-rate inverse is
// singular at pitch = ±90° (of φ or of φ_p): near it the Euler rates grow without bound, and they come out
// non-finite where cos(pitch) rounds to 0 (check with finite()).
//
// Embedded: header-only, no heap, fixed-size Eigen, and no double inside for S = float.
#pragma once

#include <Eigen/Geometry>  // cross()
#include <cmath>

#include "platform/pose.hpp"
#include "platform/types.hpp"

namespace sixdof {

template <class S>
class OperatorFrames {
 public:
  /// All frames identity, pivot at the platform origin: P = O.
  OperatorFrames() { set(Vector6<S>::Zero(), Vector6<S>::Zero(), Vector3<S>::Zero()); }

  /// work: T_bw as a pose in the base frame; tool: T_pt as a pose in the platform frame; pivot: c in
  /// platform coordinates (m).
  void set(const Vector6<S>& work, const Vector6<S>& tool, const Vector3<S>& pivot) {
    work_ = work;
    tool_ = tool;
    pivot_ = pivot;
    rw_ = rotation(work);
    pw_ = position_of(work);
    rt_ = rotation(tool);
    pt_ = position_of(tool);
    k_ = rt_.transpose() * (pivot - pt_);  // the pivot in tool coordinates
    identity_ = (work.array() == S(0)).all() && (tool.array() == S(0)).all() && (pivot.array() == S(0)).all();
  }

  const Vector6<S>& work() const { return work_; }
  const Vector6<S>& tool() const { return tool_; }
  const Vector3<S>& pivot() const { return pivot_; }
  /// k = R_tᵀ (c − p_t): the pivot in tool-frame coordinates.
  const Vector3<S>& pivot_in_tool() const { return k_; }
  /// True when every frame is exactly zero: the maps are the identity and return their input.
  bool identity() const { return identity_; }

  /// The platform pose P for the operator pose O.
  Vector6<S> to_platform(const Vector6<S>& op) const {
    if (identity_) return op;
    const Matrix3<S> r = rotation(op);  // R(φ): tool → work
    Matrix3<S> rp;
    Vector6<S> pose;
    platform_from(op, r, &rp, &pose);
    return pose;
  }

  /// The operator pose O for the platform pose P: the exact inverse of to_platform().
  Vector6<S> to_operator(const Vector6<S>& platform) const {
    if (identity_) return platform;
    const Matrix3<S> rp = rotation(platform);
    const Matrix3<S> r = rw_.transpose() * rp * rt_;  // R(φ) = R_wᵀ R_p R_t
    // o = R_wᵀ (x_p + R_p p_t − p_w): the tool origin in work coordinates.
    const Vector3<S> o = rw_.transpose() * (position_of(platform) + rp * pt_ - pw_);
    Vector6<S> op;
    op.template head<3>() = o - k_ + r * k_;  // q = o − (I − R) k
    op.template tail<3>() = euler_angles(r);
    return op;
  }

  /// The platform pose and its time derivative (ẋ_p, Euler rates of φ_p) from the operator pose and its
  /// rates (q̇, φ̇), by the exact chain rule. The outputs may alias the inputs.
  void to_platform(const Vector6<S>& op, const Vector6<S>& op_rate, Vector6<S>* pose, Vector6<S>* rate) const {
    if (identity_) {
      // A copy: `pose` may alias `op_rate` (and `rate` alias `op`), so neither order of the two stores is safe.
      const Vector6<S> d = op_rate;  // NOLINT(performance-unnecessary-copy-initialization): see above
      *pose = op;
      *rate = d;
      return;
    }
    const EulerTrig<S> trig(op);
    const Matrix3<S> r = rotation(trig);
    Matrix3<S> rp;
    Vector6<S> p, d;
    platform_from(op, r, &rp, &p);
    const Vector3<S> w_work = euler_rate_map(trig) * euler_of(op_rate);     // ω_w = E(φ) φ̇: the tool's, work axes
    const Vector3<S> w_base = rw_ * w_work;                                 // ω_b = R_w ω_w
    const Vector3<S> o_rate = position_of(op_rate) - w_work.cross(r * k_);  // ȯ = q̇ − ω_w × (R k)
    d.template head<3>() = rw_ * o_rate - w_base.cross(rp * pt_);           // ẋ_p = R_w ȯ − ω_b × (R_p p_t)
    d.template tail<3>() = euler_rates_of(rp, w_base);                      // φ̇_p = E(φ_p)⁻¹ ω_b
    *pose = p;
    *rate = d;
  }

  /// The pivot's position in the base frame for the platform pose P: x_p + R_p c.
  Vector3<S> pivot_in_base(const Vector6<S>& platform) const {
    return position_of(platform) + rotation(platform) * pivot_;
  }

  /// Operator rates (q̇, φ̇) at the operator pose op for a velocity in tool-frame axes: tool_velocity =
  /// (v, ω), v the linear velocity of the pivot and ω the angular velocity, both along the tool axes.
  /// q̇ = R(φ) v (the pivot moves with q), φ̇ = E(φ)⁻¹ R(φ) ω.
  Vector6<S> velocity_to_work(const Vector6<S>& op, const Vector6<S>& tool_velocity) const {
    const EulerTrig<S> t(op);
    const Matrix3<S> r = rotation(t);
    Vector6<S> rate;
    rate.template head<3>() = r * position_of(tool_velocity);
    rate.template tail<3>() = inverse_euler_rate_map(t.sp, t.cp, t.sy, t.cy, r * euler_of(tool_velocity));
    return rate;
  }

  /// True when every component is finite (no NaN, no infinity).
  static bool finite(const Vector6<S>& v) {
    using std::isfinite;
    for (int i = 0; i < 6; ++i) {
      if (!isfinite(v(i))) return false;
    }
    return true;
  }

 private:
  /// R_p and P from O and R(φ) (shared by both to_platform()s).
  void platform_from(const Vector6<S>& op, const Matrix3<S>& r, Matrix3<S>* rp, Vector6<S>* pose) const {
    const Vector3<S> o = position_of(op) + k_ - r * k_;    // o = q + (I − R) k: tool origin, work axes
    *rp = rw_ * r * rt_.transpose();                       // R_p = R_w R R_tᵀ
    pose->template head<3>() = pw_ + rw_ * o - *rp * pt_;  // x_p = p_w + R_w o − R_p p_t
    pose->template tail<3>() = euler_angles(*rp);
  }

  /// (roll, pitch, yaw) of R = Rz(yaw)·Ry(pitch)·Rx(roll).
  static Vector3<S> euler_angles(const Matrix3<S>& m) {
    using std::asin;
    using std::atan2;
    const S r31 = m(2, 0) > S(1) ? S(1) : (m(2, 0) < S(-1) ? S(-1) : m(2, 0));
    return Vector3<S>(atan2(m(2, 1), m(2, 2)), -asin(r31), atan2(m(1, 0), m(0, 0)));
  }

  /// E⁻¹ ω in closed form, E = euler_rate_map: rotating ω by −yaw gives (cos(pitch)·roll rate, pitch rate),
  /// and the yaw rate is ω_z + sin(pitch)·roll rate.
  static Vector3<S> inverse_euler_rate_map(S sp, S cp, S sy, S cy, const Vector3<S>& w) {
    const S roll_rate = (cy * w(0) + sy * w(1)) / cp;
    return Vector3<S>(roll_rate, cy * w(1) - sy * w(0), w(2) + sp * roll_rate);
  }

  /// E(φ_p)⁻¹ ω for the angles euler_angles(rp) would give, from rp itself (no trigonometric call):
  /// cos(pitch) = √(r11² + r21²), sin(pitch) = −r31, (cos, sin)(yaw) = (r11, r21) / cos(pitch).
  static Vector3<S> euler_rates_of(const Matrix3<S>& rp, const Vector3<S>& w) {
    using std::sqrt;
    const S cp = sqrt(rp(0, 0) * rp(0, 0) + rp(1, 0) * rp(1, 0));
    return inverse_euler_rate_map(-rp(2, 0), cp, rp(1, 0) / cp, rp(0, 0) / cp, w);
  }

  Vector6<S> work_, tool_;
  Vector3<S> pivot_;
  Matrix3<S> rw_, rt_;  // R_w, R_t
  Vector3<S> pw_, pt_;  // p_w, p_t
  Vector3<S> k_;        // R_tᵀ (c − p_t)
  bool identity_ = true;
};

}  // namespace sixdof
