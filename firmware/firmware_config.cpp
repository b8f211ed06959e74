#include "firmware/firmware_config.hpp"

#include "hal/can_bus.hpp"

namespace sixdof {

const char* to_string(FirmwareConfigError e) {
  switch (e) {
    case FirmwareConfigError::None:
      return "ok";
    case FirmwareConfigError::BadGeometry:
      return "bad geometry";
    case FirmwareConfigError::BadLimits:
      return "bad motion limits";
    case FirmwareConfigError::BadDrives:
      return "bad drive configuration";
    case FirmwareConfigError::BadRate:
      return "bad control rate or bit rate";
    case FirmwareConfigError::BusOverload:
      return "bus load above the limit";
    case FirmwareConfigError::BadPivot:
      return "pivot not finite or more than 0.5 m from the platform origin";
  }
  return "unknown";
}

float bits_per_cycle(const FirmwareConfig& c) {
  using hal::can_frame_bits;
  const uint32_t control = can_frame_bits(0) + 6 * (can_frame_bits(6) + can_frame_bits(8));
  const uint32_t telemetry = 6 * can_frame_bits(8) + can_frame_bits(6);  // the poses and Status
  const float stats = float(can_frame_bits(7)) * c.ts;                    // CycleStats once a second
  return float(control) + float(telemetry) / float(c.telemetry_divider > 0 ? c.telemetry_divider : 1) + stats;
}

FirmwareConfigError validate(const FirmwareConfig& c) {
  auto finite = [](float v) { return std::isfinite(v); };
  if (!(c.leg_min > 0) || !(c.leg_max > c.leg_min) || !finite(c.leg_max) || !(c.max_condition > 1))
    return FirmwareConfigError::BadGeometry;
  for (int i = 0; i < 6; ++i) {
    for (int k = 0; k < 3; ++k) {
      if (!finite(c.base_joints[i][k]) || !finite(c.platform_joints[i][k])) return FirmwareConfigError::BadGeometry;
    }
    if (!finite(c.home[i]) || !(c.workspace_half_range[i] >= 0)) return FirmwareConfigError::BadGeometry;
    if (!(c.max_velocity[i] > 0) || !(c.max_acceleration[i] > 0) || !(c.max_jerk[i] > 0) ||
        !finite(c.max_velocity[i] + c.max_acceleration[i] + c.max_jerk[i]))
      return FirmwareConfigError::BadLimits;
    if (!(c.pi_kp[i] > 0) || !(c.pi_ki[i] >= 0) || !finite(c.pi_kp[i] + c.pi_ki[i]))
      return FirmwareConfigError::BadLimits;
    if (c.node_id[i] < 1 || c.node_id[i] > 127 || !(c.counts_per_metre[i] > 0) || !finite(c.offset_m[i]))
      return FirmwareConfigError::BadDrives;
    for (int j = 0; j < i; ++j) {
      if (c.node_id[j] == c.node_id[i]) return FirmwareConfigError::BadDrives;
    }
  }
  if (!(c.max_leg_velocity > 0) || !finite(c.max_leg_velocity)) return FirmwareConfigError::BadLimits;
  if (!(c.homing_speed > 0) || !(c.homing_speed <= 1)) return FirmwareConfigError::BadLimits;
  for (const float v : c.pivot) {
    if (!(std::fabs(v) <= kMaxPivotOffset)) return FirmwareConfigError::BadPivot;  // also NaN
  }
  if (c.drive_heartbeat_ms == 0 || c.drive_heartbeat_ms > 5000) return FirmwareConfigError::BadDrives;
  if (c.tpdo_missing_cycles == 0 || c.tpdo_missing_cycles > 100) return FirmwareConfigError::BadDrives;
  if (!(c.ts > 0) || c.ts > 1 || c.bitrate == 0 || c.telemetry_divider == 0) return FirmwareConfigError::BadRate;
  if (!(bus_load(c) <= c.bus_load_limit)) return FirmwareConfigError::BusOverload;
  return FirmwareConfigError::None;
}

Geometry<float> geometry(const FirmwareConfig& c) {
  Geometry<float> g;
  for (int i = 0; i < kLegs; ++i) {
    g.base_joints[size_t(i)] = Vector3<float>(c.base_joints[i][0], c.base_joints[i][1], c.base_joints[i][2]);
    g.platform_joints[size_t(i)] =
        Vector3<float>(c.platform_joints[i][0], c.platform_joints[i][1], c.platform_joints[i][2]);
    g.home(i) = c.home[i];
  }
  g.leg_min = c.leg_min;
  g.leg_max = c.leg_max;
  g.base_joint_min_cos = c.base_joint_min_cos;
  g.platform_joint_min_cos = c.platform_joint_min_cos;
  g.max_condition = c.max_condition;
  return g;
}

}  // namespace sixdof
