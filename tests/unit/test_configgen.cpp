// The firmware configuration generator (tools/configgen): the generated header is what it makes of
// default.toml, and broken drive and control sections of a platform file are refused.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "firmware/app.hpp"
#include "firmware/config_block.hpp"
#include "firmware/generated/firmware_config.hpp"
#include "tests/support/tool_fixtures.hpp"
#include "tools/common/byte_files.hpp"
#include "tools/configgen/firmware_config_io.hpp"

#include <CppUTest/TestHarness.h>

using namespace sixdof;

TEST_GROUP(FirmwareConfig){};

TEST(FirmwareConfig, GeneratedHeaderIsWhatTheGeneratorProduces) {
  // Regenerate after changing default.toml:
  //   build/host/tools/sixdof-configgen --out firmware/generated/firmware_config.hpp
  const FirmwareConfig expected = firmware_config(test::default_config());
  const FirmwareConfig compiled = generated::default_firmware_config();
  for (int i = 0; i < 6; ++i) {
    for (int k = 0; k < 3; ++k) {
      DOUBLES_EQUAL(expected.base_joints[i][k], compiled.base_joints[i][k], 0);
      DOUBLES_EQUAL(expected.platform_joints[i][k], compiled.platform_joints[i][k], 0);
    }
    DOUBLES_EQUAL(expected.home[i], compiled.home[i], 0);
    DOUBLES_EQUAL(expected.workspace_half_range[i], compiled.workspace_half_range[i], 0);
    DOUBLES_EQUAL(expected.max_velocity[i], compiled.max_velocity[i], 0);
    DOUBLES_EQUAL(expected.max_acceleration[i], compiled.max_acceleration[i], 0);
    DOUBLES_EQUAL(expected.max_jerk[i], compiled.max_jerk[i], 0);
    CHECK_EQUAL(expected.node_id[i], compiled.node_id[i]);
    DOUBLES_EQUAL(expected.counts_per_metre[i], compiled.counts_per_metre[i], 0);
    DOUBLES_EQUAL(expected.offset_m[i], compiled.offset_m[i], 0);
  }
  for (int k = 0; k < 3; ++k) DOUBLES_EQUAL(expected.pivot[k], compiled.pivot[k], 0);
  DOUBLES_EQUAL(expected.leg_min, compiled.leg_min, 0);
  DOUBLES_EQUAL(expected.leg_max, compiled.leg_max, 0);
  DOUBLES_EQUAL(expected.base_joint_min_cos, compiled.base_joint_min_cos, 0);
  DOUBLES_EQUAL(expected.max_condition, compiled.max_condition, 0);
  DOUBLES_EQUAL(expected.max_leg_velocity, compiled.max_leg_velocity, 0);
  DOUBLES_EQUAL(expected.ts, compiled.ts, 0);
  CHECK_EQUAL(expected.bitrate, compiled.bitrate);
  CHECK_EQUAL(expected.drive_heartbeat_ms, compiled.drive_heartbeat_ms);
  CHECK_EQUAL(expected.tpdo_missing_cycles, compiled.tpdo_missing_cycles);
  CHECK_EQUAL(expected.supervisor_heartbeat_timeout_ms, compiled.supervisor_heartbeat_timeout_ms);
  CHECK_EQUAL(expected.telemetry_divider, compiled.telemetry_divider);
  CHECK_TRUE(validate(compiled) == FirmwareConfigError::None);
  CHECK_EQUAL(0.45f, compiled.offset_m[0]);  // the firmware's values are floats
  CHECK_EQUAL(0.004f, compiled.ts);
}

TEST(FirmwareConfig, CheckedInBlockIsWhatTheGeneratorProduces) {
  // firmware/generated/config_block.bin (what a board's configuration sector holds by default) and the
  // header's copy of it; regenerate both with the header:
  //   build/host/tools/sixdof-configgen --out firmware/generated/firmware_config.hpp
  //       --block firmware/generated/config_block.bin
  const std::vector<uint8_t> produced = config_block(firmware_config(test::default_config()));
  const std::string file =
      read_input_file(std::string(SIXDOF_SOURCE_DIR) + "/firmware/generated/config_block.bin", 1 << 16, "a block");
  const std::vector<uint8_t> stored(file.begin(), file.end());
  CHECK_EQUAL(kConfigBlockBytes, produced.size());
  CHECK_EQUAL(produced.size(), stored.size());
  CHECK_TRUE(stored == produced);
  CHECK_EQUAL(produced.size(), sizeof generated::kConfigBlockBlob);
  CHECK_TRUE(std::equal(produced.begin(), produced.end(), generated::kConfigBlockBlob));
  FirmwareConfig c;
  CHECK_TRUE(parse_config_block(stored.data(), stored.size(), &c) == ConfigBlockError::None);
}

TEST(FirmwareConfig, BrokenDriveAndControlSectionsAreRefused) {
  auto error_of = [](const std::string& text) -> std::string {
    const test::ScratchFile f(text);
    try {
      load_platform_config(f.path());
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  };
  const std::string ok = test::default_config_text();
  STRCMP_CONTAINS(
      "[drives] node_ids: must be distinct",
      error_of(test::replaced(ok, "node_ids = [1, 2, 3, 4, 5, 6]", "node_ids = [1, 2, 3, 4, 5, 1]")).c_str());
  STRCMP_CONTAINS("[drives] node_ids[0]: must be an integer (write 3, not 3.0), not 1.5",
                  error_of(test::replaced(ok, "node_ids = [1, 2,", "node_ids = [1.5, 2,")).c_str());
  STRCMP_CONTAINS("[drives] node_ids[0]: must be an integer (write 3, not 3.0), not 1",
                  error_of(test::replaced(ok, "node_ids = [1, 2,", "node_ids = [1.0, 2,")).c_str());
  STRCMP_CONTAINS("[control] bitrate: must be from 10000 to 1000000, not 5000000",
                  error_of(test::replaced(ok, "bitrate = 1000000", "bitrate = 5000000")).c_str());
  STRCMP_CONTAINS("[control] ts: must be from 0.0001 to 1 s, not 0",
                  error_of(test::replaced(ok, "ts = 0.004", "ts = 0")).c_str());
  STRCMP_CONTAINS("[drives] tpdo_missing_cycles: must be from 1 to 100, not 0",
                  error_of(test::replaced(ok, "tpdo_missing_cycles = 2", "tpdo_missing_cycles = 0")).c_str());
  STRCMP_CONTAINS("[drives] tpdo_missing_cycles: must be from 1 to 100, not 101",
                  error_of(test::replaced(ok, "tpdo_missing_cycles = 2", "tpdo_missing_cycles = 101")).c_str());
  STRCMP_CONTAINS("[drives] tpdo_missing_cycles: must be an integer (write 3, not 3.0), not 2",
                  error_of(test::replaced(ok, "tpdo_missing_cycles = 2", "tpdo_missing_cycles = 2.0")).c_str());
  // A bus-load limit above the whole bus admitted 343 % once.
  STRCMP_CONTAINS("[control] bus_load_limit: must be from 0.01 to 1 (1 = the whole bus), not 10",
                  error_of(test::replaced(ok, "bus_load_limit = 0.5", "bus_load_limit = 10")).c_str());
  // A value in range reaches the firmware's configuration and the drive master's.
  const test::ScratchFile loose(test::replaced(ok, "tpdo_missing_cycles = 2", "tpdo_missing_cycles = 40"));
  const FirmwareConfig c = firmware_config(load_platform_config(loose.path()));
  CHECK_EQUAL(40, c.tpdo_missing_cycles);
  CHECK_EQUAL(40, drive_master_config(c).tpdo_missing_cycles);
}

TEST(FirmwareConfig, ThePivotReachesTheConfigurationAndItsBlock) {
  const std::string ok = test::default_config_text();
  const std::string from = "pivot = [0.0, 0.0, 0.0]";
  CHECK_TRUE(ok.find(from) != std::string::npos);
  const test::ScratchFile f(test::replaced(ok, from, "pivot = [0.01, -0.02, 0.125]"));
  const FirmwareConfig c = firmware_config(load_platform_config(f.path()));
  CHECK_EQUAL(0.01f, c.pivot[0]);
  CHECK_EQUAL(-0.02f, c.pivot[1]);
  CHECK_EQUAL(0.125f, c.pivot[2]);
  CHECK_TRUE(validate(c) == FirmwareConfigError::None);
  const std::vector<uint8_t> block = config_block(c);
  FirmwareConfig back;
  CHECK_TRUE(parse_config_block(block.data(), block.size(), &back) == ConfigBlockError::None);
  for (int k = 0; k < 3; ++k) CHECK_EQUAL(c.pivot[k], back.pivot[k]);
  const std::string header = firmware_config_header(c, "p.toml");
  STRCMP_CONTAINS("  c.pivot[0] = 0.01f;\n  c.pivot[1] = -0.02f;\n  c.pivot[2] = 0.125f;\n", header.c_str());
  // Without the key: the platform origin.
  const test::ScratchFile none(test::replaced(ok, from, ""));
  const FirmwareConfig origin = firmware_config(load_platform_config(none.path()));
  for (int k = 0; k < 3; ++k) CHECK_EQUAL(0.0f, origin.pivot[k]);
}

TEST(FirmwareConfig, EveryValueAtTheEndOfItsRangeIsAFiniteFloat) {
  // The firmware stores these as float: 1e308 would be inf there. At the ends of their documented ranges
  // the platform file's values still convert to finite floats that the firmware accepts.
  std::string top = test::default_config_text();
  for (const auto& [from, to] :
       std::vector<std::pair<std::string, std::string>>{{"max_velocity = [0.30,", "max_velocity = [100,"},
                                                        {"max_acceleration = [2.0,", "max_acceleration = [1e4,"},
                                                        {"max_jerk = [20.0,", "max_jerk = [1e6,"},
                                                        {"max_leg_velocity = 0.35", "max_leg_velocity = 100"},
                                                        {"counts_per_metre = [1e6,", "counts_per_metre = [1e9,"},
                                                        {"pi_kp = [70.0,", "pi_kp = [1e4,"},
                                                        {"pi_ki = [5.0,", "pi_ki = [1e6,"},
                                                        {"max_condition = 200", "max_condition = 1e7"},
                                                        {"bus_load_limit = 0.5", "bus_load_limit = 1"},
                                                        {"homing_speed = 0.2", "homing_speed = 1"},
                                                        {"pivot = [0.0, 0.0, 0.0]", "pivot = [0.5, -0.5, 0.5]"}}) {
    CHECK_TRUE(top.find(from) != std::string::npos);
    top = test::replaced(top, from, to);
  }
  const test::ScratchFile f(top);
  const FirmwareConfig c = firmware_config(load_platform_config(f.path()));
  CHECK_TRUE(validate(c) == FirmwareConfigError::None);
  const float* values[] = {c.max_velocity, c.max_acceleration, c.max_jerk, c.counts_per_metre, c.pi_kp, c.pi_ki};
  for (const float* v : values) {
    for (int i = 0; i < 6; ++i) CHECK_TRUE(std::isfinite(v[i]) && v[i] > 0);
  }
  DOUBLES_EQUAL(1e6, c.max_jerk[0], 0);
  DOUBLES_EQUAL(1e7, c.max_condition, 0);
  DOUBLES_EQUAL(1e9, c.counts_per_metre[0], 0);
  CHECK_EQUAL(-0.5f, c.pivot[1]);  // the pivot's ends are the firmware's (validate() accepts them)
  CHECK_TRUE(std::isfinite(c.max_leg_velocity) && std::isfinite(bus_load(c)));
}
