// The firmware's configuration: everything the controller needs to know about
// its platform, drives, rates and limits, as plain data. The default instance
// is generated from firmware/config/default.toml by `sixdof-configgen` into
// firmware/generated/firmware_config.hpp; validate() runs on the host (the
// generator refuses a bad file) and again at boot.
#pragma once

#include <cmath>
#include <cstdint>

#include "platform/geometry.hpp"

namespace sixdof {

struct FirmwareConfig {
  // Geometry (m, rad) — as in the platform file.
  double base_joints[6][3] = {};
  double platform_joints[6][3] = {};
  double leg_min = 0, leg_max = 0;
  double base_joint_min_cos = -2, platform_joint_min_cos = -2;
  double max_condition = 1000;
  double home[6] = {};
  double workspace_half_range[6] = {};  ///< commands outside home ± this are refused
  // Motion limits per axis (SI) and the drives' speed limit.
  double max_velocity[6] = {}, max_acceleration[6] = {}, max_jerk[6] = {};
  double max_leg_velocity = 0;
  // Drives.
  uint8_t node_id[6] = {1, 2, 3, 4, 5, 6};
  double counts_per_metre[6] = {};
  double offset_m[6] = {};
  uint16_t drive_heartbeat_ms = 50;
  // Control and bus.
  double ts = 0.004;                               ///< control period, s
  uint32_t bitrate = 1000000;                      ///< CAN bit rate, bit/s
  double bus_load_limit = 0.5;                     ///< refuse rates whose computed load exceeds this
  uint32_t supervisor_heartbeat_timeout_ms = 200;  ///< 0: not supervised
  uint8_t telemetry_divider = 1;                   ///< pose/status telemetry every n-th cycle
  // The PI baseline (Vr = kp·e + ki·∫e per axis) and homing.
  double pi_kp[6] = {}, pi_ki[6] = {};  ///< 1/s, 1/s²
  double homing_speed = 0.2;            ///< fraction of the motion limits that homing moves at, (0, 1]
};

enum class FirmwareConfigError : uint8_t {
  None,
  BadGeometry,  ///< leg limits, condition or joints not finite/ordered
  BadLimits,    ///< a motion limit, PI gain or the homing speed not positive and finite
  BadDrives,    ///< node-ids not 1..127 and distinct, scaling not positive, heartbeat not 1..5000 ms
  BadRate,      ///< ts not in (0, 1] s, bitrate not positive
  BusOverload,  ///< the cycle's frames exceed bus_load_limit at this rate
};

const char* to_string(FirmwareConfigError e);

/// Worst-case bits of a classic CAN data frame with 11-bit id: 47 + 8·dlc
/// plus the maximum number of stuff bits, ⌊(34 + 8·dlc − 1) / 4⌋.
constexpr uint32_t can_frame_bits(int dlc) { return uint32_t(47 + 8 * dlc + (34 + 8 * dlc - 1) / 4); }

/// Bits on the bus per control cycle: SYNC, six RPDO1 (6 bytes), six TPDO1
/// (8 bytes), and the telemetry (six 8-byte frames every telemetry_divider
/// cycles), averaged per cycle. The event-driven statusword TPDO2 is not cyclic.
double bits_per_cycle(const FirmwareConfig& c);
/// The bus load this configuration causes, 0..1 (and above).
inline double bus_load(const FirmwareConfig& c) { return bits_per_cycle(c) / (c.ts * double(c.bitrate)); }

FirmwareConfigError validate(const FirmwareConfig& c);

/// The platform geometry the configuration describes (joints, leg and joint limits, home).
Geometry<double> geometry(const FirmwareConfig& c);

}  // namespace sixdof
