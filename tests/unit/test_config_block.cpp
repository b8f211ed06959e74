// The configuration block (firmware/config_block.hpp): every field survives the round trip, each
// kind of damage is refused with its reason (and leaves the output alone), a block that decodes but
// fails validate() is refused, and the byte order and offsets are the documented ones. (That the
// checked-in config_block.bin is what sixdof-configgen makes of default.toml: test_configgen.cpp.)
#include <cmath>
#include <cstring>

#include "firmware/config_block.hpp"
#include "firmware/generated/firmware_config.hpp"
#include "platform/gain_table.hpp"
#include "platform/little_endian.hpp"

#include <CppUTest/TestHarness.h>

using namespace sixdof;

namespace {

/// The default configuration with every field moved off FirmwareConfig's own defaults (still valid),
/// so that a field the block forgot cannot come back as the struct's default.
FirmwareConfig distinct_config() {
  FirmwareConfig c = generated::default_firmware_config();
  for (int i = 0; i < 6; ++i) c.node_id[i] = uint8_t(11 + i);
  c.drive_heartbeat_ms = 60;
  c.tpdo_missing_cycles = 3;
  c.ts = 0.005f;
  c.bitrate = 500000;
  c.bus_load_limit = 0.9f;
  c.supervisor_heartbeat_timeout_ms = 250;
  c.telemetry_divider = 2;
  c.homing_speed = 0.3f;
  c.pivot[0] = 0.01f;
  c.pivot[1] = -0.02f;
  c.pivot[2] = 0.15f;
  c.base_joint_min_cos = 0.1f;
  c.platform_joint_min_cos = 0.2f;
  return c;
}

void check_same(const FirmwareConfig& a, const FirmwareConfig& b) {
  for (int i = 0; i < 6; ++i) {
    for (int k = 0; k < 3; ++k) {
      CHECK_EQUAL(a.base_joints[i][k], b.base_joints[i][k]);
      CHECK_EQUAL(a.platform_joints[i][k], b.platform_joints[i][k]);
    }
    CHECK_EQUAL(a.home[i], b.home[i]);
    CHECK_EQUAL(a.workspace_half_range[i], b.workspace_half_range[i]);
    CHECK_EQUAL(a.max_velocity[i], b.max_velocity[i]);
    CHECK_EQUAL(a.max_acceleration[i], b.max_acceleration[i]);
    CHECK_EQUAL(a.max_jerk[i], b.max_jerk[i]);
    CHECK_EQUAL(a.node_id[i], b.node_id[i]);
    CHECK_EQUAL(a.counts_per_metre[i], b.counts_per_metre[i]);
    CHECK_EQUAL(a.offset_m[i], b.offset_m[i]);
    CHECK_EQUAL(a.pi_kp[i], b.pi_kp[i]);
    CHECK_EQUAL(a.pi_ki[i], b.pi_ki[i]);
  }
  CHECK_EQUAL(a.leg_min, b.leg_min);
  CHECK_EQUAL(a.leg_max, b.leg_max);
  CHECK_EQUAL(a.base_joint_min_cos, b.base_joint_min_cos);
  CHECK_EQUAL(a.platform_joint_min_cos, b.platform_joint_min_cos);
  CHECK_EQUAL(a.max_condition, b.max_condition);
  CHECK_EQUAL(a.max_leg_velocity, b.max_leg_velocity);
  CHECK_EQUAL(a.drive_heartbeat_ms, b.drive_heartbeat_ms);
  CHECK_EQUAL(a.tpdo_missing_cycles, b.tpdo_missing_cycles);
  CHECK_EQUAL(a.ts, b.ts);
  CHECK_EQUAL(a.bitrate, b.bitrate);
  CHECK_EQUAL(a.bus_load_limit, b.bus_load_limit);
  CHECK_EQUAL(a.supervisor_heartbeat_timeout_ms, b.supervisor_heartbeat_timeout_ms);
  CHECK_EQUAL(a.telemetry_divider, b.telemetry_divider);
  CHECK_EQUAL(a.homing_speed, b.homing_speed);
  for (int k = 0; k < 3; ++k) CHECK_EQUAL(a.pivot[k], b.pivot[k]);
}

struct Block {
  uint8_t bytes[kConfigBlockBytes + 1] = {};  // one spare byte for the too-long case
  explicit Block(const FirmwareConfig& c) {
    CHECK_EQUAL(kConfigBlockBytes, serialize_config_block(c, bytes, sizeof bytes));
  }
  ConfigBlockError parse(FirmwareConfig* out, size_t size = kConfigBlockBytes) const {
    return parse_config_block(bytes, size, out);
  }
  /// Puts a correct CRC back after the payload was edited.
  void reseal() { put_u32(bytes + 12, crc32(bytes + kConfigBlockHeaderBytes, kConfigBlockPayloadBytes)); }
};

/// parse must fail with `expected` and leave the output as it was.
void check_refused(const Block& b, ConfigBlockError expected, size_t size = kConfigBlockBytes) {
  FirmwareConfig out;
  out.ts = 0.123f;
  const ConfigBlockError e = b.parse(&out, size);
  STRCMP_EQUAL(to_string(expected), to_string(e));
  CHECK_EQUAL(0.123f, out.ts);
}

}  // namespace

TEST_GROUP(ConfigBlock){};

TEST(ConfigBlock, DefaultAndDistinctConfigurationsRoundTrip) {
  for (const FirmwareConfig& c : {generated::default_firmware_config(), distinct_config()}) {
    CHECK_TRUE(validate(c) == FirmwareConfigError::None);
    const Block b(c);
    FirmwareConfig back;
    CHECK_TRUE(b.parse(&back) == ConfigBlockError::None);
    check_same(c, back);
  }
  // The generated header's block is the default configuration's.
  FirmwareConfig compiled;
  CHECK_TRUE(parse_config_block(generated::kConfigBlockBlob, sizeof generated::kConfigBlockBlob, &compiled) ==
             ConfigBlockError::None);
  check_same(generated::default_firmware_config(), compiled);
}

TEST(ConfigBlock, ByteOrderAndOffsetsAreTheDocumentedOnes) {
  const Block b(distinct_config());
  // Format version 2, 426 payload bytes.
  const uint8_t magic[] = {'S', '6', 'C', 'F', 0x02, 0x00, 0x00, 0x00, 0xAA, 0x01, 0x00, 0x00};
  MEMCMP_EQUAL(magic, b.bytes, sizeof magic);
  const uint32_t crc = crc32(b.bytes + 16, 426);
  const uint8_t crc_bytes[] = {uint8_t(crc), uint8_t(crc >> 8), uint8_t(crc >> 16), uint8_t(crc >> 24)};
  MEMCMP_EQUAL(crc_bytes, b.bytes + 12, 4);
  // base_joints[0][0] first; ts = 0.005f = 0x3BA3D70A at 352; pivot at 412 (0.15f = 0x3E19999A last);
  // bitrate 500000 = 0x0007A120 at 424; drive_heartbeat_ms 60 at 432; node_id 11..16 at 434;
  // tpdo_missing_cycles, telemetry_divider last.
  const FirmwareConfig c = distinct_config();
  CHECK_EQUAL(c.base_joints[0][0], get_f32(b.bytes + 16));
  CHECK_EQUAL(c.base_joints[0][1], get_f32(b.bytes + 20));
  CHECK_EQUAL(c.homing_speed, get_f32(b.bytes + 408));
  CHECK_EQUAL(c.pivot[0], get_f32(b.bytes + 412));
  CHECK_EQUAL(c.pivot[1], get_f32(b.bytes + 416));
  CHECK_EQUAL(c.pivot[2], get_f32(b.bytes + 420));
  const uint8_t pivot_z[] = {0x9A, 0x99, 0x19, 0x3E};
  MEMCMP_EQUAL(pivot_z, b.bytes + 420, 4);
  const uint8_t ts[] = {0x0A, 0xD7, 0xA3, 0x3B};
  MEMCMP_EQUAL(ts, b.bytes + 352, 4);
  const uint8_t bitrate[] = {0x20, 0xA1, 0x07, 0x00};
  MEMCMP_EQUAL(bitrate, b.bytes + 424, 4);
  const uint8_t tail[] = {60, 0, 11, 12, 13, 14, 15, 16, 3, 2};
  MEMCMP_EQUAL(tail, b.bytes + 432, sizeof tail);
  CHECK_EQUAL(442u, kConfigBlockBytes);
}

TEST(ConfigBlock, EachKindOfDamageIsRefused) {
  const FirmwareConfig c = generated::default_firmware_config();
  {
    Block b(c);
    b.bytes[0] ^= 0x01;
    check_refused(b, ConfigBlockError::BadMagic);
  }
  {
    Block b(c);
    std::memset(b.bytes, 0xFF, kConfigBlockBytes);  // erased flash
    check_refused(b, ConfigBlockError::BadMagic);
  }
  {
    Block b(c);
    b.bytes[4] = 3;  // format version 3
    check_refused(b, ConfigBlockError::BadVersion);
  }
  {
    Block b(c);
    b.bytes[4] = 1;     // format version 1: a block from before the pivot, 12 bytes shorter
    b.bytes[8] = 0x9E;  // its 414 payload bytes
    check_refused(b, ConfigBlockError::BadVersion, kConfigBlockBytes - 12);
  }
  {
    const Block b(c);
    check_refused(b, ConfigBlockError::BadSize, kConfigBlockBytes - 1);  // short
    check_refused(b, ConfigBlockError::BadSize, kConfigBlockBytes + 1);  // long
    check_refused(b, ConfigBlockError::BadSize, kConfigBlockHeaderBytes - 1);
    FirmwareConfig out;
    CHECK_TRUE(parse_config_block(nullptr, kConfigBlockBytes, &out) == ConfigBlockError::BadSize);
  }
  {
    Block b(c);
    b.bytes[8] = 0xAB;  // the header claims 427 payload bytes
    check_refused(b, ConfigBlockError::BadSize, kConfigBlockBytes + 1);
  }
  {
    Block b(c);
    b.bytes[200] ^= 0x10;  // one bit of workspace_half_range
    check_refused(b, ConfigBlockError::BadCrc);
    b.bytes[200] ^= 0x10;
    b.bytes[13] ^= 0x80;  // one bit of the stored CRC
    check_refused(b, ConfigBlockError::BadCrc);
  }
  uint8_t small[kConfigBlockBytes - 1];
  CHECK_EQUAL(0u, serialize_config_block(c, small, sizeof small));
}

TEST(ConfigBlock, ABlockThatDecodesButIsInvalidIsRefused) {
  const FirmwareConfig good = generated::default_firmware_config();
  {
    Block b(good);
    std::memset(b.bytes + 352, 0, 4);  // ts = 0, with a correct CRC
    b.reseal();
    check_refused(b, ConfigBlockError::BadRate);
  }
  {
    FirmwareConfig c = good;
    c.node_id[5] = c.node_id[0];
    check_refused(Block(c), ConfigBlockError::BadDrives);
    c = good;
    c.leg_max = c.leg_min;
    check_refused(Block(c), ConfigBlockError::BadGeometry);
    c = good;
    c.max_jerk[2] = -1;
    check_refused(Block(c), ConfigBlockError::BadLimits);
    c = good;
    c.ts = 0.002f;
    check_refused(Block(c), ConfigBlockError::BusOverload);
    c = good;
    c.pivot[2] = 0.6f;
    check_refused(Block(c), ConfigBlockError::BadPivot);
    c = good;
    c.pivot[0] = NAN;
    check_refused(Block(c), ConfigBlockError::BadPivot);
  }
  {
    Block b(good);
    put_f32(b.bytes + 416, -0.75f);  // pivot y, with a correct CRC
    b.reseal();
    check_refused(b, ConfigBlockError::BadPivot);
  }
  STRCMP_EQUAL("bad control rate or bit rate", to_string(ConfigBlockError::BadRate));
  STRCMP_EQUAL("CRC mismatch", to_string(ConfigBlockError::BadCrc));
  STRCMP_EQUAL("pivot not finite or more than 0.5 m from the platform origin", to_string(ConfigBlockError::BadPivot));
}
