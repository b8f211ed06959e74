// Pose = (x, y, z, roll, pitch, yaw) in metres and radians, the platform frame
// relative to the base frame. Rotation R = Rz(yaw)·Ry(pitch)·Rx(roll).
#pragma once

#include <cmath>

#include "platform/types.hpp"

namespace sixdof {

enum PoseAxis : int { kX = 0, kY, kZ, kRoll, kPitch, kYaw };

template <class S>
inline Vector3<S> position_of(const Vector6<S>& pose) {
  return pose.template head<3>();
}
template <class S>
inline Vector3<S> euler_of(const Vector6<S>& pose) {
  return pose.template tail<3>();
}

/// Sines and cosines of roll, pitch and yaw, computed once and shared by the
/// rotation matrix and the Euler-rate map.
template <class S>
struct EulerTrig {
  S sr, cr, sp, cp, sy, cy;
  explicit EulerTrig(const Vector6<S>& pose)
      : sr(sin_of(pose(kRoll))), cr(cos_of(pose(kRoll))), sp(sin_of(pose(kPitch))), cp(cos_of(pose(kPitch))),
        sy(sin_of(pose(kYaw))), cy(cos_of(pose(kYaw))) {}

 private:
  static S sin_of(S a) {
    using std::sin;
    return sin(a);
  }
  static S cos_of(S a) {
    using std::cos;
    return cos(a);
  }
};

/// R = Rz(yaw)·Ry(pitch)·Rx(roll): platform-frame vectors to base-frame vectors.
template <class S>
inline Matrix3<S> rotation(const EulerTrig<S>& t) {
  Matrix3<S> r;
  r << t.cy * t.cp, t.cy * t.sp * t.sr - t.sy * t.cr, t.cy * t.sp * t.cr + t.sy * t.sr,  //
      t.sy * t.cp, t.sy * t.sp * t.sr + t.cy * t.cr, t.sy * t.sp * t.cr - t.cy * t.sr,   //
      -t.sp, t.cp * t.sr, t.cp * t.cr;
  return r;
}
template <class S>
inline Matrix3<S> rotation(const Vector6<S>& pose) {
  return rotation(EulerTrig<S>(pose));
}

/// E with ω = E·(roll rate, pitch rate, yaw rate): the angular velocity of the
/// platform in the base frame. ω = ψ̇·ez + θ̇·Rz·ey + φ̇·Rz·Ry·ex.
/// Singular at pitch = ±90°, which is far outside any platform workspace.
template <class S>
inline Matrix3<S> euler_rate_map(const EulerTrig<S>& t) {
  Matrix3<S> e;
  e << t.cy * t.cp, -t.sy, S(0),  //
      t.sy * t.cp, t.cy, S(0),    //
      -t.sp, S(0), S(1);
  return e;
}
template <class S>
inline Matrix3<S> euler_rate_map(const Vector6<S>& pose) {
  return euler_rate_map(EulerTrig<S>(pose));
}

/// Converts every coefficient of a fixed-size matrix to another scalar.
template <class T, class S, int R, int C>
inline Eigen::Matrix<T, R, C> convert(const Eigen::Matrix<S, R, C>& m) {
  Eigen::Matrix<T, R, C> out;
  for (int i = 0; i < m.size(); ++i) out(i) = T(static_cast<double>(m(i)));
  return out;
}

}  // namespace sixdof
