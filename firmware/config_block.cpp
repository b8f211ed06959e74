#include "firmware/config_block.hpp"

#include "platform/gain_table.hpp"
#include "platform/little_endian.hpp"

namespace sixdof {
namespace {

/// Every field of the payload, in the documented order (config_block.hpp): the one list that both
/// the writer and the reader walk. C is FirmwareConfig or const FirmwareConfig.
template <class C, class Field>
constexpr void each_field(C& c, Field& f) {
  for (auto& joint : c.base_joints) {
    for (auto& v : joint) f(v);
  }
  for (auto& joint : c.platform_joints) {
    for (auto& v : joint) f(v);
  }
  f(c.leg_min);
  f(c.leg_max);
  f(c.base_joint_min_cos);
  f(c.platform_joint_min_cos);
  f(c.max_condition);
  for (auto* row : {&c.home, &c.workspace_half_range, &c.max_velocity, &c.max_acceleration, &c.max_jerk}) {
    for (auto& v : *row) f(v);
  }
  f(c.max_leg_velocity);
  for (auto& v : c.counts_per_metre) f(v);
  for (auto& v : c.offset_m) f(v);
  f(c.ts);
  f(c.bus_load_limit);
  for (auto& v : c.pi_kp) f(v);
  for (auto& v : c.pi_ki) f(v);
  f(c.homing_speed);
  for (auto& v : c.pivot) f(v);
  f(c.bitrate);
  f(c.supervisor_heartbeat_timeout_ms);
  f(c.drive_heartbeat_ms);
  for (auto& v : c.node_id) f(v);
  f(c.tpdo_missing_cycles);
  f(c.telemetry_divider);
}

struct Count {
  size_t bytes = 0;
  constexpr void operator()(float) { bytes += 4; }
  constexpr void operator()(uint32_t) { bytes += 4; }
  constexpr void operator()(uint16_t) { bytes += 2; }
  constexpr void operator()(uint8_t) { bytes += 1; }
};

constexpr size_t payload_bytes() {
  const FirmwareConfig c{};
  Count n;
  each_field(c, n);
  return n.bytes;
}
static_assert(payload_bytes() == kConfigBlockPayloadBytes, "the field list and the documented layout disagree");
// A tripwire for a field added to FirmwareConfig but not to each_field (and the layout, and the format
// version). Both the host and the Cortex-M ABI align these types to their size.
static_assert(sizeof(FirmwareConfig) == 432, "FirmwareConfig changed: update the configuration block's format");

struct Encode {
  LeWriter w;
  void operator()(float v) { w.f32(v); }
  void operator()(uint32_t v) { w.u32(v); }
  void operator()(uint16_t v) { w.u16(v); }
  void operator()(uint8_t v) { w.u8(v); }
};

struct Decode {
  LeReader r;
  void operator()(float& v) { v = r.f32(); }
  void operator()(uint32_t& v) { v = r.u32(); }
  void operator()(uint16_t& v) { v = r.u16(); }
  void operator()(uint8_t& v) { v = r.u8(); }
};

ConfigBlockError invalid(FirmwareConfigError e) {
  switch (e) {
    case FirmwareConfigError::None:
      return ConfigBlockError::None;
    case FirmwareConfigError::BadGeometry:
      return ConfigBlockError::BadGeometry;
    case FirmwareConfigError::BadLimits:
      return ConfigBlockError::BadLimits;
    case FirmwareConfigError::BadDrives:
      return ConfigBlockError::BadDrives;
    case FirmwareConfigError::BadRate:
      return ConfigBlockError::BadRate;
    case FirmwareConfigError::BusOverload:
      return ConfigBlockError::BusOverload;
    case FirmwareConfigError::BadPivot:
      return ConfigBlockError::BadPivot;
  }
  return ConfigBlockError::BadGeometry;
}

}  // namespace

const char* to_string(ConfigBlockError e) {
  switch (e) {
    case ConfigBlockError::None:
      return "ok";
    case ConfigBlockError::BadSize:
      return "bad size";
    case ConfigBlockError::BadMagic:
      return "bad magic (not a configuration block, or erased)";
    case ConfigBlockError::BadVersion:
      return "unsupported format version";
    case ConfigBlockError::BadCrc:
      return "CRC mismatch";
    case ConfigBlockError::BadGeometry:
      return to_string(FirmwareConfigError::BadGeometry);
    case ConfigBlockError::BadLimits:
      return to_string(FirmwareConfigError::BadLimits);
    case ConfigBlockError::BadDrives:
      return to_string(FirmwareConfigError::BadDrives);
    case ConfigBlockError::BadRate:
      return to_string(FirmwareConfigError::BadRate);
    case ConfigBlockError::BusOverload:
      return to_string(FirmwareConfigError::BusOverload);
    case ConfigBlockError::BadPivot:
      return to_string(FirmwareConfigError::BadPivot);
  }
  return "unknown";
}

size_t serialize_config_block(const FirmwareConfig& c, uint8_t* out, size_t capacity) {
  if (out == nullptr || capacity < kConfigBlockBytes) return 0;
  LeWriter header{out};
  header.u32(kConfigBlockMagic);
  header.u16(kConfigBlockFormatVersion);
  header.u16(0);
  header.u32(uint32_t(kConfigBlockPayloadBytes));
  Encode payload{LeWriter{out + kConfigBlockHeaderBytes}};
  each_field(c, payload);
  header.u32(crc32(out + kConfigBlockHeaderBytes, kConfigBlockPayloadBytes));
  return kConfigBlockBytes;
}

ConfigBlockError parse_config_block(const uint8_t* data, size_t size, FirmwareConfig* out) {
  if (data == nullptr || size < kConfigBlockHeaderBytes) return ConfigBlockError::BadSize;
  LeReader header{data};
  if (header.u32() != kConfigBlockMagic) return ConfigBlockError::BadMagic;
  if (header.u16() != kConfigBlockFormatVersion) return ConfigBlockError::BadVersion;
  header.u16();
  if (header.u32() != kConfigBlockPayloadBytes || size != kConfigBlockBytes) return ConfigBlockError::BadSize;
  if (header.u32() != crc32(data + kConfigBlockHeaderBytes, kConfigBlockPayloadBytes)) return ConfigBlockError::BadCrc;
  FirmwareConfig c;
  Decode payload{LeReader{data + kConfigBlockHeaderBytes}};
  each_field(c, payload);
  const ConfigBlockError e = invalid(validate(c));
  if (e == ConfigBlockError::None) *out = c;
  return e;
}

}  // namespace sixdof
