// Reading platform files: the default one, and every way a file can be broken.
#include <cmath>

#include "tests/support/tool_fixtures.hpp"

#include <CppUTest/TestHarness.h>

using namespace sixdof;
using test::replaced;

namespace {
/// The ConfigError message for a file with this text, or "" if it loads.
std::string load_error(const std::string& text) {
  const test::ScratchFile f(text);
  try {
    load_platform_config(f.path());
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_GROUP(PlatformConfig){};

TEST(PlatformConfig, DefaultFileIsARealisticPlatform) {
  const PlatformConfig& c = test::default_config();
  DOUBLES_EQUAL(0.45, c.geometry.leg_min, 0);
  DOUBLES_EQUAL(0.75, c.geometry.leg_max, 0);
  DOUBLES_EQUAL(0.540, c.geometry.home(2), 0);
  DOUBLES_EQUAL(-0.030, c.geometry.platform_joints[3].z(), 0);
  DOUBLES_EQUAL(std::cos(0.8727), c.geometry.base_joint_min_cos, 1e-15);
  DOUBLES_EQUAL(0.35, c.workspace.half_range(5), 0);
  DOUBLES_EQUAL(0.25, c.motion.velocity[2], 0);
  CHECK_EQUAL(2, c.mpr.degree);
  CHECK_TRUE(c.pivot == Vector3<double>::Zero());  // the platform origin
}

TEST(PlatformConfig, ThePivotIsAPlatformPointWithinHalfAMetre) {
  const std::string ok = test::default_config_text();
  const std::string from = "pivot = [0.0, 0.0, 0.0]";
  CHECK_TRUE(ok.find(from) != std::string::npos);
  {
    const test::ScratchFile f(replaced(ok, from, "pivot = [0.5, -0.5, 0.12]"));  // integers are numbers too
    const PlatformConfig c = load_platform_config(f.path());
    CHECK_TRUE(c.pivot == Vector3<double>(0.5, -0.5, 0.12));
  }
  {
    const test::ScratchFile f(replaced(ok, from, ""));  // optional
    CHECK_TRUE(load_platform_config(f.path()).pivot == Vector3<double>::Zero());
  }
  {  // beside [geometry.symmetric]
    const size_t begin = ok.find("[geometry]"), end = ok.find("[limits]");
    const test::ScratchFile f(ok.substr(0, begin) +
                              "[geometry]\npivot = [0, 0.01, 0.2]\n\n[geometry.symmetric]\nbase_radius = 0.5\n"
                              "base_half_angle = 0.20944\nplatform_radius = 0.3\nplatform_half_angle = 0.20944\n\n" +
                              ok.substr(end));
    CHECK_TRUE(load_platform_config(f.path()).pivot == Vector3<double>(0, 0.01, 0.2));
  }
  STRCMP_CONTAINS("[geometry] pivot[2]: each component must be within ±0.5 m of the platform origin, not 0.6",
                  load_error(replaced(ok, from, "pivot = [0.0, 0.0, 0.6]")).c_str());
  STRCMP_CONTAINS("[geometry] pivot[0]: each component must be within ±0.5 m of the platform origin, not -0.5001",
                  load_error(replaced(ok, from, "pivot = [-0.5001, 0.0, 0.0]")).c_str());
  STRCMP_CONTAINS("[geometry] pivot[1]: must be finite",
                  load_error(replaced(ok, from, "pivot = [0.0, nan, 0.0]")).c_str());
  STRCMP_CONTAINS("[geometry] pivot[0]: each component must be within ±0.5 m of the platform origin, not 120",
                  load_error(replaced(ok, from, "pivot = [120.0, 0.0, 0.0]")).c_str());  // mm for m
  STRCMP_CONTAINS("[geometry] pivot: must have 3 numbers, has 2",
                  load_error(replaced(ok, from, "pivot = [0.0, 0.0]")).c_str());
  STRCMP_CONTAINS("[geometry] pivot", load_error(replaced(ok, from, "pivot = \"tip\"")).c_str());
}

TEST(PlatformConfig, SymmetricLayoutTable) {
  const std::string clean = test::default_config_text();
  const size_t begin = clean.find("[geometry]"), end = clean.find("[limits]");
  const test::ScratchFile f(clean.substr(0, begin) +
                            "[geometry.symmetric]\nbase_radius = 0.5\nbase_half_angle = 0.20944\n"
                            "platform_radius = 0.3\nplatform_half_angle = 0.20944\nplatform_joint_z = -0.03\n\n" +
                            clean.substr(end));
  const PlatformConfig c = load_platform_config(f.path());
  for (int i = 0; i < 6; ++i) {
    CHECK_TRUE((c.geometry.base_joints[i] - test::default_config().geometry.base_joints[i]).norm() < 1e-4);
    CHECK_TRUE((c.geometry.platform_joints[i] - test::default_config().geometry.platform_joints[i]).norm() < 1e-4);
  }
}

TEST(PlatformConfig, BrokenFilesAreRefusedWithFileKeyAndReason) {
  const std::string ok = test::default_config_text();
  CHECK_EQUAL(std::string(""), load_error(ok));

  std::string e = load_error("[geometry\nbase_joints = 1");
  STRCMP_CONTAINS(".toml:1:", e.c_str());  // parse errors carry line and column

  e = load_error(replaced(ok, "leg_min = 0.45", "leg_min = \"short\""));
  STRCMP_CONTAINS("[limits] leg_min: must be a number", e.c_str());

  e = load_error(replaced(ok, "leg_max = 0.75", "leg_max = 0.40"));
  STRCMP_CONTAINS("leg_max must be greater than leg_min", e.c_str());

  e = load_error(replaced(ok, "pose = [0.0, 0.0, 0.540, 0.0, 0.0, 0.0]", "pose = [0.0, 0.0, 0.540, 0.0, 0.0]"));
  STRCMP_CONTAINS("[home] pose: must have 6 numbers, has 5", e.c_str());

  e = load_error(replaced(ok, "pose = [0.0, 0.0, 0.540,", "pose = [0.0, 0.0, 0.9,"));
  STRCMP_CONTAINS("[home] pose: is not reachable: leg 1 violates leg_max", e.c_str());

  e = load_error(replaced(ok, "[ 0.4891, -0.1040, 0.0],", "[ 0.4891, -0.1040],"));
  STRCMP_CONTAINS("[geometry] base_joints[0]: must have 3 numbers, has 2", e.c_str());

  e = load_error(replaced(ok, "  [-0.1545, -0.4755, 0.0],\n]", "]"));
  STRCMP_CONTAINS("[geometry] base_joints: must be an array of 6 points", e.c_str());

  e = load_error(replaced(ok, "max_condition = 200", "max_conditoin = 200"));
  STRCMP_CONTAINS("[limits]: unknown key 'max_conditoin'", e.c_str());

  e = load_error(replaced(ok, "max_jerk = [20.0,", "max_jerk = [-20.0,"));
  STRCMP_CONTAINS("[motion] max_jerk[0]: must be from 1e-06 to 1e+06 (m/s^3, rad/s^3), not -20", e.c_str());

  e = load_error(replaced(ok, "degree = 2", "degree = 7"));
  STRCMP_CONTAINS("[mpr] degree: must be from 1 to 4, not 7", e.c_str());

  e = load_error(replaced(ok, "leg_min = 0.45", "leg_min = nan"));
  STRCMP_CONTAINS("[limits] leg_min: must be finite", e.c_str());

  const size_t at = ok.find("[workspace]");
  e = load_error(ok.substr(0, at));
  STRCMP_CONTAINS("[workspace]: missing table", e.c_str());

  try {
    load_platform_config("/nonexistent/platform.toml");
    FAIL("a missing file must be refused");
  } catch (const ConfigError& err) {
    STRCMP_CONTAINS("/nonexistent/platform.toml: cannot open: No such file or directory", err.what());
  }
}

namespace {
std::string file_error(const std::string& path) {
  try {
    load_platform_config(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(PlatformConfig, WhatIsNoTomlFileIsSaidSo) {
  // parse_toml_file serves every TOML reader: a folder is not "[limits]: missing table".
  STRCMP_EQUAL("/tmp: is a directory, not a TOML file", file_error("/tmp").c_str());
  const test::ScratchFile big(std::string(5 << 20, '#'));
  STRCMP_CONTAINS(": is larger than 4 MiB", file_error(big.path()).c_str());
  STRCMP_CONTAINS("/dev/null: [limits]: missing table", file_error("/dev/null").c_str());  // empty, but a file
  // A number beyond double's range is out of range, not "not a number"; the key is named from its line.
  const std::string ok = test::default_config_text();
  std::string e = load_error(replaced(ok, "leg_min = 0.45", "leg_min = 1e400"));
  STRCMP_CONTAINS("[limits] leg_min: the number '1e400' is out of range", e.c_str());
  e = load_error(replaced(ok, "ts = 0.004", "ts = 1e-400"));  // rounds to 0: in the syntax, out of the range
  STRCMP_CONTAINS("[control] ts: must be from 0.0001 to 1 s, not 0", e.c_str());
}

TEST(PlatformConfig, EveryNumberHasAFiniteRange) {
  const std::string ok = test::default_config_text();
  struct Case {
    const char *from, *to, *message;
  };
  const Case cases[] = {
      {"leg_max = 0.75", "leg_max = 1e308", "[limits] leg_max: must be from 0.001 to 100 m, not 1e+308"},
      {"max_condition = 200", "max_condition = 1", "[limits] max_condition: must be from 2 to 1e+07, not 1"},
      {"base_joint_max_angle = 0.8727", "base_joint_max_angle = 4",
       "[limits] base_joint_max_angle: must be from 0.001 to 3.14 rad"},
      {"[ 0.4891, -0.1040, 0.0],", "[ 0.4891, -0.1040, 1e30],",
       "[geometry] base_joints[0][2]: must be from -100 to 100 m, not 1e+30"},
      {"pose = [0.0, 0.0, 0.540, 0.0, 0.0, 0.0]", "pose = [0.0, 0.0, 0.540, 0.0, 0.0, 2.0]",
       "[home] pose[5]: yaw must be from -1.2 to 1.2 rad, not 2"},
      {"translation = [0.10,", "translation = [-0.10,",
       "[workspace] translation[0]: must be from 0 to 100 m, not -0.1"},
      {"rotation = [0.26,", "rotation = [1.2,",
       "[workspace] rotation[0]: roll: home ± rotation must stay below 1.2 rad"},
      {"max_velocity = [0.30,", "max_velocity = [1e308,",
       "[motion] max_velocity[0]: must be from 1e-06 to 100 (m/s, rad/s), not 1e+308"},
      {"max_acceleration = [2.0,", "max_acceleration = [0.0,",
       "[motion] max_acceleration[0]: must be from 1e-06 to 10000"},
      {"max_leg_velocity = 0.35", "max_leg_velocity = 1e39",
       "[motion] max_leg_velocity: must be from 1e-06 to 100 m/s, not 1e+39"},
      {"counts_per_metre = [1e6,", "counts_per_metre = [1e39,",
       "[drives] counts_per_metre[0]: must be from 1 to 1e+09 counts/m, not 1e+39"},
      {"offset = [0.45,", "offset = [-1e300,", "[drives] offset[0]: must be from -100 to 100 m, not -1e+300"},
      {"ts = 0.004", "ts = 1e-9", "[control] ts: must be from 0.0001 to 1 s, not 1e-09"},
      {"bus_load_limit = 0.5", "bus_load_limit = 10",
       "[control] bus_load_limit: must be from 0.01 to 1 (1 = the whole bus), not 10"},
      {"pi_kp = [70.0,", "pi_kp = [1e300,", "[control] pi_kp[0]: must be from 1e-06 to 10000 1/s, not 1e+300"},
      {"pi_ki = [5.0,", "pi_ki = [-5.0,", "[control] pi_ki[0]: must be from 0 to 1e+06 1/s^2, not -5"},
      {"homing_speed = 0.2", "homing_speed = 2",
       "[control] homing_speed: must be from 0.001 to 1 (a fraction of the [motion] limits), not 2"},
      {"samples = 4000", "samples = 1000000", "[mpr] samples: must be from 100 to 100000, not 1000000"},
      {"seed = 1 ", "seed = -1 ", "[mpr] seed: must be from 0 to 9223372036854775807, not -1"},
      {"heartbeat_ms = 50", "heartbeat_ms = 0", "[drives] heartbeat_ms: must be from 1 to 5000, not 0"},
      {"supervisor_heartbeat_timeout_ms = 200", "supervisor_heartbeat_timeout_ms = 100000",
       "[control] supervisor_heartbeat_timeout_ms: must be from 0 to 60000, not 100000"},
      {"telemetry_divider = 5", "telemetry_divider = 256",
       "[control] telemetry_divider: must be from 1 to 255, not 256"},
      {"node_ids = [1, 2, 3, 4, 5, 6]", "node_ids = [1, 2, 3, 4, 5, 128]",
       "[drives] node_ids[5]: must be from 1 to 127, not 128"},
  };
  for (const Case& c : cases) {
    CHECK_TRUE(ok.find(c.from) != std::string::npos);  // the variant really changes the file
    STRCMP_CONTAINS(c.message, load_error(replaced(ok, c.from, c.to)).c_str());
  }
  // The drives count positions in 32 bits: the stroke at this scale must fit.
  STRCMP_CONTAINS("[drives] counts_per_metre[0]: leg 1 between leg_min and leg_max is up to 2.75e+09 counts",
                  load_error(replaced(replaced(ok, "counts_per_metre = [1e6,", "counts_per_metre = [1e9,"),
                                      "offset = [0.45,", "offset = [-2.0,"))
                      .c_str());
  CHECK_EQUAL(std::string(""), load_error(replaced(ok, "counts_per_metre = [1e6,", "counts_per_metre = [1e9,")));
  // A degree needs samples in proportion to its terms.
  STRCMP_CONTAINS(
      "[mpr] samples: degree 4 needs at least 1050 (5 per polynomial term), not 400",
      load_error(replaced(replaced(ok, "degree = 2", "degree = 4"), "samples = 4000", "samples = 400")).c_str());
  CHECK_EQUAL(std::string(""), load_error(replaced(ok, "degree = 2", "degree = 4")));
}

TEST(PlatformConfig, EveryIntegerKeyRefusesFloats) {
  const std::string ok = test::default_config_text();
  const char* const keys[][2] = {{"degree = 2", "degree = 2.0"},
                                 {"samples = 4000", "samples = 4000.0"},
                                 {"seed = 1 ", "seed = 1.0 "},
                                 {"heartbeat_ms = 50", "heartbeat_ms = 50.0"},
                                 {"tpdo_missing_cycles = 2", "tpdo_missing_cycles = 2.0"},
                                 {"bitrate = 1000000", "bitrate = 1e6"},
                                 {"supervisor_heartbeat_timeout_ms = 200", "supervisor_heartbeat_timeout_ms = 200.0"},
                                 {"telemetry_divider = 5", "telemetry_divider = 5.0"},
                                 {"node_ids = [1, 2,", "node_ids = [1.0, 2,"}};
  for (const auto& k : keys) {
    CHECK_TRUE(ok.find(k[0]) != std::string::npos);
    const std::string e = load_error(replaced(ok, k[0], k[1]));
    STRCMP_CONTAINS("must be an integer (write 3, not 3.0)", e.c_str());
  }
  STRCMP_CONTAINS("[drives] heartbeat_ms: must be an integer from 1 to 5000",
                  load_error(replaced(ok, "heartbeat_ms = 50", "heartbeat_ms = \"50\"")).c_str());
}

TEST(PlatformConfig, DegenerateGeometryIsRefusedWithAdviceForItsCause) {
  const std::string ok = test::default_config_text();
  // Two base joints at one point.
  std::string e = load_error(replaced(ok, "[ 0.4891,  0.1040, 0.0],", "[ 0.4891, -0.1040, 0.0],"));
  STRCMP_CONTAINS("[geometry] base_joints: joints 1 and 2 coincide (0 m apart): each leg needs its own joint centre",
                  e.c_str());
  // Six platform joints on one line.
  const size_t begin = ok.find("platform_joints = ["), end = ok.find("[limits]");
  const std::string line =
      "platform_joints = [[-0.25, 0, -0.03], [-0.15, 0, -0.03], [-0.05, 0, -0.03], "
      "[0.05, 0, -0.03], [0.15, 0, -0.03], [0.25, 0, -0.03]]\n\n";
  e = load_error(ok.substr(0, begin) + line + ok.substr(end));
  STRCMP_CONTAINS("[geometry] platform_joints: the six joints lie on one line", e.c_str());
  // The platform's joints right above the base's: vertical legs, free to shift and twist.
  const std::string above =
      "platform_joints = [[0.4891, -0.1040, 0], [0.4891, 0.1040, 0], [-0.1545, 0.4755, 0], "
      "[-0.3346, 0.3716, 0], [-0.3346, -0.3716, 0], [-0.1545, -0.4755, 0]]\n\n";
  e = load_error(ok.substr(0, begin) + above + ok.substr(end));
  STRCMP_CONTAINS("[home] pose: the Jacobian is singular there: the legs cannot resist a motion in x, y and yaw",
                  e.c_str());
  // Well conditioned only by a looser limit than the file's.
  e = load_error(replaced(ok, "max_condition = 200", "max_condition = 10"));
  STRCMP_CONTAINS("[home] pose: near-singular: the Jacobian's condition number is 21.", e.c_str());
  STRCMP_CONTAINS("above [limits] max_condition = 10", e.c_str());
  STRCMP_CONTAINS("raise max_condition", e.c_str());
  // Home below the base (reachable once the joint-angle limits are gone): the mirror assembly.
  std::string below = replaced(ok, "pose = [0.0, 0.0, 0.540,", "pose = [0.0, 0.0, -0.540,");
  below = replaced(below, "base_joint_max_angle = 0.8727", "");
  below = replaced(below, "platform_joint_max_angle = 0.8727", "");
  STRCMP_CONTAINS("[home] pose: leg 1 does not point up from its base joint", load_error(below).c_str());
  // A symmetric layout whose half angle puts two joints on one point.
  const size_t g0 = ok.find("[geometry]");
  const std::string sym = ok.substr(0, g0) +
                          "[geometry.symmetric]\nbase_radius = 0.5\nbase_half_angle = 0.0\n"
                          "platform_radius = 0.3\nplatform_half_angle = 0.20944\n\n" +
                          ok.substr(end);
  e = load_error(sym);
  STRCMP_CONTAINS("[geometry.symmetric] base_radius, base_half_angle: joints 1 and 2 coincide", e.c_str());
  STRCMP_CONTAINS("choose a half angle strictly between 0 and 1.0472 rad", e.c_str());
}
