// Inverse kinematics: leg vectors and lengths for a pose, and whether the pose
// is reachable (every configured limit, with the legs that violate it named).
#pragma once

#include <cmath>
#include <cstdint>

#include "platform/geometry.hpp"
#include "platform/scalar.hpp"

namespace sixdof {

/// Everything the pose determines about the legs; shared by IK, the Jacobian and FK.
template <class S>
struct LegVectors {
  EulerTrig<S> trig;
  Matrix3<S> rotation;
  std::array<Vector3<S>, kLegs> arm;   ///< R·p_i: platform joint relative to the platform origin, base frame
  std::array<Vector3<S>, kLegs> unit;  ///< unit vector along leg i, base joint → platform joint
  Vector6<S> lengths;                  ///< m

  LegVectors(const Geometry<S>& g, const Vector6<S>& pose) : trig(pose), rotation(sixdof::rotation(trig)) {
    legs(g, pose);
  }
  /// The same for another pose, in place (FK's iterations: no copy of the whole struct).
  void set(const Geometry<S>& g, const Vector6<S>& pose) {
    trig = EulerTrig<S>(pose);
    rotation = sixdof::rotation(trig);
    legs(g, pose);
  }

 private:
  void legs(const Geometry<S>& g, const Vector6<S>& pose) {
    using std::sqrt;
    const Vector3<S> p = position_of(pose);
    for (int i = 0; i < kLegs; ++i) {
      arm[i] = rotation * g.platform_joints[i];
      const Vector3<S> leg = p + arm[i] - g.base_joints[i];
      const S length = sqrt(leg.dot(leg));
      lengths(i) = length;
      unit[i] = length > S(0) ? Vector3<S>(leg / length) : Vector3<S>::Zero();
    }
  }
};

/// The limits a pose can violate (a bit per leg in IkResult::violations).
enum class LegLimit : uint8_t { LegMin = 0, LegMax, BaseJointAngle, PlatformJointAngle, Count };

inline const char* to_string(LegLimit l) {
  switch (l) {
    case LegLimit::LegMin:
      return "leg_min";
    case LegLimit::LegMax:
      return "leg_max";
    case LegLimit::BaseJointAngle:
      return "base_joint_angle";
    case LegLimit::PlatformJointAngle:
      return "platform_joint_angle";
    case LegLimit::Count:
      break;
  }
  return "unknown";
}

template <class S>
struct IkResult {
  Vector6<S> lengths;
  /// violations[limit] has bit i set when leg i violates that limit.
  std::array<uint8_t, static_cast<int>(LegLimit::Count)> violations{};

  bool reachable() const {
    for (uint8_t mask : violations) {
      if (mask != 0) return false;
    }
    return true;
  }
  bool violates(LegLimit limit, int leg) const { return (violations[static_cast<int>(limit)] >> leg) & 1u; }
};

/// Reachability verdict for poses whose leg vectors are already known.
template <class S>
IkResult<S> check_limits(const Geometry<S>& g, const LegVectors<S>& legs) {
  IkResult<S> r;
  r.lengths = legs.lengths;
  const Vector3<S> platform_normal = legs.rotation.col(2);
  auto flag = [&r](LegLimit limit, int leg) { r.violations[static_cast<int>(limit)] |= uint8_t(1u << leg); };
  for (int i = 0; i < kLegs; ++i) {
    if (legs.lengths(i) < g.leg_min) flag(LegLimit::LegMin, i);
    if (legs.lengths(i) > g.leg_max) flag(LegLimit::LegMax, i);
    // The leg leaves the base joint along +unit and enters the platform joint
    // along +unit too, so both cones are measured against their frame's +z.
    if (legs.unit[i](2) < g.base_joint_min_cos) flag(LegLimit::BaseJointAngle, i);
    if (legs.unit[i].dot(platform_normal) < g.platform_joint_min_cos) flag(LegLimit::PlatformJointAngle, i);
  }
  return r;
}

template <class S>
IkResult<S> inverse_kinematics(const Geometry<S>& g, const non_deduced_t<Vector6<S>>& pose) {
  return check_limits(g, LegVectors<S>(g, pose));
}

}  // namespace sixdof
