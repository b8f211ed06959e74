// The firmware's configuration: everything the controller needs to know about
// its platform, drives, rates and limits, as plain data in float (the control
// cycle's scalar; float holds the joints of a metre-sized platform to 0.1 µm).
// The default instance is generated from firmware/config/default.toml by
// `sixdof-configgen` into firmware/generated/firmware_config.hpp; validate()
// runs on the host (the generator refuses a bad file) and again at boot.
#pragma once

#include <cmath>
#include <cstdint>

#include "platform/geometry.hpp"

namespace sixdof {

/// m: every component of FirmwareConfig::pivot lies within ± this of the platform origin.
constexpr float kMaxPivotOffset = 0.5f;

struct FirmwareConfig {
  // Geometry (m, rad) — as in the platform file.
  float base_joints[6][3] = {};
  float platform_joints[6][3] = {};
  float leg_min = 0, leg_max = 0;
  float base_joint_min_cos = -2, platform_joint_min_cos = -2;
  float max_condition = 1000;
  float home[6] = {};
  float workspace_half_range[6] = {};  ///< commands outside home ± this are refused
  /// The pivot: the centre of rotation of the operator's moves, a point fixed to the platform, in
  /// platform-frame coordinates (m): the tool tip, the centre of a sample. Each component within
  /// ±kMaxPivotOffset; the default, the platform origin.
  float pivot[3] = {};
  // Motion limits per axis (SI) and the drives' speed limit.
  float max_velocity[6] = {}, max_acceleration[6] = {}, max_jerk[6] = {};
  float max_leg_velocity = 0;
  // Drives.
  uint8_t node_id[6] = {1, 2, 3, 4, 5, 6};
  float counts_per_metre[6] = {};
  float offset_m[6] = {};
  uint16_t drive_heartbeat_ms = 50;
  uint8_t tpdo_missing_cycles = 2;  ///< consecutive SYNCs a drive may leave unanswered, 1..100
  // Control and bus.
  float ts = 0.004f;                               ///< control period, s
  uint32_t bitrate = 1000000;                      ///< CAN bit rate, bit/s
  float bus_load_limit = 0.5f;                     ///< refuse rates whose computed load exceeds this
  uint32_t supervisor_heartbeat_timeout_ms = 200;  ///< 0: not supervised
  uint8_t telemetry_divider = 1;                   ///< pose/status telemetry every n-th cycle
  // The PI baseline (Vr = kp·e + ki·∫e per axis) and homing.
  float pi_kp[6] = {}, pi_ki[6] = {};  ///< 1/s, 1/s²
  float homing_speed = 0.2f;           ///< fraction of the motion limits that homing moves at, (0, 1]
};

enum class FirmwareConfigError : uint8_t {
  None,
  BadGeometry,  ///< leg limits, condition or joints not finite/ordered
  BadLimits,    ///< a motion limit, PI gain or the homing speed not positive and finite
  BadDrives,    ///< node-ids not 1..127 and distinct, scaling not positive, heartbeat not 1..5000 ms
  BadRate,      ///< ts not in (0, 1] s, bitrate not positive
  BusOverload,  ///< the cycle's frames exceed bus_load_limit at this rate
  BadPivot,     ///< a pivot component not finite or beyond ±kMaxPivotOffset of the platform origin
};

const char* to_string(FirmwareConfigError e);

/// Bits on the bus per control cycle: SYNC, six RPDO1 (6 bytes), six TPDO1
/// (8 bytes), and the telemetry (six 8-byte pose frames and Status every
/// telemetry_divider cycles, CycleStats once a second), averaged per cycle. The
/// event-driven statusword TPDO2, acknowledgements, reports and move results are not cyclic.
float bits_per_cycle(const FirmwareConfig& c);
/// The bus load this configuration causes, 0..1 (and above).
inline float bus_load(const FirmwareConfig& c) { return bits_per_cycle(c) / (c.ts * float(c.bitrate)); }

/// The control period in whole microseconds.
inline uint32_t period_us(const FirmwareConfig& c) { return uint32_t(std::lround(c.ts * 1e6f)); }

FirmwareConfigError validate(const FirmwareConfig& c);

/// The platform geometry the configuration describes (joints, leg and joint limits, home).
Geometry<float> geometry(const FirmwareConfig& c);

}  // namespace sixdof
