// The firmware configuration as a binary block: what a port flashes apart from the program (the
// STM32F4's sector 10, ports/stm32f4/README.md) so that a platform's configuration changes without a
// rebuild. sixdof-configgen writes it (--block); the port parses it at boot and the App refuses to run
// the platform on any error. Little-endian, every field written one by one (never the struct's bytes,
// whose padding and order belong to the compiler), floats as IEEE 754 single precision.
//
// Layout (offsets in bytes):
//   header, 16 bytes
//     0  u32 magic           0x46433653 ("S6CF")
//     4  u16 format version  kConfigBlockFormatVersion
//     6  u16 reserved        0
//     8  u32 payload bytes   kConfigBlockPayloadBytes
//    12  u32 CRC-32          of the payload (crc32() of platform/gain_table.hpp)
//   payload, 426 bytes: the FirmwareConfig fields, floats first, then the integers, so that every
//   field lies at a multiple of its size; arrays element by element, joints [i][x, y, z]
//    16  f32 base_joints[6][3]                       m
//    88  f32 platform_joints[6][3]                   m
//   160  f32 leg_min, leg_max, base_joint_min_cos, platform_joint_min_cos, max_condition
//   180  f32 home[6]                                 m, rad
//   204  f32 workspace_half_range[6]
//   228  f32 max_velocity[6], max_acceleration[6], max_jerk[6]   (24 bytes each)
//   300  f32 max_leg_velocity                        m/s
//   304  f32 counts_per_metre[6]
//   328  f32 offset_m[6]
//   352  f32 ts                                      s
//   356  f32 bus_load_limit
//   360  f32 pi_kp[6], pi_ki[6]                      (24 bytes each)
//   408  f32 homing_speed
//   412  f32 pivot[3]                                m, platform frame [x, y, z]   (format version 2)
//   424  u32 bitrate                                 bit/s
//   428  u32 supervisor_heartbeat_timeout_ms
//   432  u16 drive_heartbeat_ms
//   434  u8  node_id[6]
//   440  u8  tpdo_missing_cycles
//   441  u8  telemetry_divider
//   442  end
// A change of FirmwareConfig's fields is a new format version. Version 2 added pivot[3] (12 bytes at
// 412, the integers after it 12 bytes on); a version 1 block (414-byte payload) is refused (BadVersion).
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/firmware_config.hpp"

namespace sixdof {

constexpr uint32_t kConfigBlockMagic = 0x46433653u;
constexpr uint16_t kConfigBlockFormatVersion = 2;
constexpr size_t kConfigBlockHeaderBytes = 16;
constexpr size_t kConfigBlockPayloadBytes = 426;
constexpr size_t kConfigBlockBytes = kConfigBlockHeaderBytes + kConfigBlockPayloadBytes;

enum class ConfigBlockError : uint8_t {
  None,
  BadSize,     ///< not header + payload, or the payload size field is not this format's
  BadMagic,    ///< not a configuration block (erased flash reads 0xFF…)
  BadVersion,  ///< a format version this firmware does not read
  BadCrc,
  // The block decodes, but validate() refuses its values (FirmwareConfigError's reasons):
  BadGeometry,
  BadLimits,
  BadDrives,
  BadRate,
  BusOverload,
  BadPivot,
};

const char* to_string(ConfigBlockError e);

/// Validates and decodes a block (exactly kConfigBlockBytes), then validate()s the values. On any
/// error *out is left untouched.
ConfigBlockError parse_config_block(const uint8_t* data, size_t size, FirmwareConfig* out);

/// Writes c into out (kConfigBlockBytes), computing the CRC; the values are not validated. Returns
/// the number of bytes written, 0 if capacity is too small.
size_t serialize_config_block(const FirmwareConfig& c, uint8_t* out, size_t capacity);

}  // namespace sixdof
