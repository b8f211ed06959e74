// The firmware configuration: validation refuses each kind of bad value, and the bus load is
// computed. (That the generated header is what the generator makes of the default platform file, and
// the generator's refusals: test_configgen.cpp.)
#include "firmware/generated/firmware_config.hpp"
#include "hal/can_bus.hpp"

#include <CppUTest/TestHarness.h>

using namespace sixdof;

TEST_GROUP(FirmwareConfig){};

TEST(FirmwareConfig, BusLoad) {
  // Worst-case frame lengths: 55 bits (SYNC), 115 (6 bytes), 135 (8 bytes).
  CHECK_EQUAL(55u, hal::can_frame_bits(0));
  CHECK_EQUAL(115u, hal::can_frame_bits(6));
  CHECK_EQUAL(135u, hal::can_frame_bits(8));
  FirmwareConfig c = generated::default_firmware_config();
  c.telemetry_divider = 255;
  // SYNC + 6 RPDO + 6 TPDO = 1555 bits (+ a trace of telemetry: six 8-byte poses and Status (6 bytes), 925
  // bits, every 255th cycle, and CycleStats, 125 bits, once a second): 39 % at 250 Hz, 78 % at 500 Hz.
  c.ts = 0.004f;
  DOUBLES_EQUAL(1555 + 925.0 / 255 + 125 * 0.004, bits_per_cycle(c), 2e-4);  // float: 1.2e-4 resolution at 1559
  DOUBLES_EQUAL((1555 + 925.0 / 255 + 125 * 0.004) * 250 / 1e6, bus_load(c), 1e-5);
  c.ts = 0.002f;
  DOUBLES_EQUAL((1555 + 925.0 / 255 + 125 * 0.002) * 500 / 1e6, bus_load(c), 1e-5);
  CHECK_TRUE(validate(c) == FirmwareConfigError::BusOverload);
  c.bus_load_limit = 0.8;
  CHECK_TRUE(validate(c) == FirmwareConfigError::None);
}

TEST(FirmwareConfig, EachBadValueIsRefused) {
  const FirmwareConfig good = generated::default_firmware_config();
  FirmwareConfig c = good;
  c.leg_max = c.leg_min;
  CHECK_TRUE(validate(c) == FirmwareConfigError::BadGeometry);
  c = good;
  c.platform_joints[3][1] = NAN;
  CHECK_TRUE(validate(c) == FirmwareConfigError::BadGeometry);
  c = good;
  c.max_jerk[4] = 0;
  CHECK_TRUE(validate(c) == FirmwareConfigError::BadLimits);
  c = good;
  c.node_id[5] = c.node_id[0];
  CHECK_TRUE(validate(c) == FirmwareConfigError::BadDrives);
  c = good;
  c.node_id[2] = 0;
  CHECK_TRUE(validate(c) == FirmwareConfigError::BadDrives);
  c = good;
  c.counts_per_metre[1] = -1;
  CHECK_TRUE(validate(c) == FirmwareConfigError::BadDrives);
  c = good;
  c.tpdo_missing_cycles = 0;
  CHECK_TRUE(validate(c) == FirmwareConfigError::BadDrives);
  c = good;
  c.tpdo_missing_cycles = 101;
  CHECK_TRUE(validate(c) == FirmwareConfigError::BadDrives);
  c = good;
  c.ts = 0;
  CHECK_TRUE(validate(c) == FirmwareConfigError::BadRate);
  STRCMP_EQUAL("bus load above the limit", to_string(FirmwareConfigError::BusOverload));
}

TEST(FirmwareConfig, APivotBeyondHalfAMetreOrNotFiniteIsRefused) {
  const FirmwareConfig good = generated::default_firmware_config();
  for (int k = 0; k < 3; ++k) CHECK_EQUAL(0.0f, good.pivot[k]);  // default.toml: the platform origin
  FirmwareConfig c = good;
  c.pivot[0] = 0.5f;
  c.pivot[1] = -0.5f;
  c.pivot[2] = 0.12f;  // a tool tip 120 mm above the top plate
  CHECK_TRUE(validate(c) == FirmwareConfigError::None);
  for (const float bad : {0.6f, -0.5001f, NAN, INFINITY, -INFINITY}) {
    for (int k = 0; k < 3; ++k) {
      c = good;
      c.pivot[k] = bad;
      CHECK_TRUE(validate(c) == FirmwareConfigError::BadPivot);
    }
  }
  STRCMP_EQUAL("pivot not finite or more than 0.5 m from the platform origin",
               to_string(FirmwareConfigError::BadPivot));
}
