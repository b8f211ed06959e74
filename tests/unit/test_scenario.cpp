// Scenario, tuning and gain-table files: what they give, and every broken file
// refused with the file, the key and the reason.
#include <string>

#include "tests/support/tool_fixtures.hpp"
#include "tools/gaingen/tune.hpp"

#include <CppUTest/TestHarness.h>

using namespace sixdof;
using test::replaced;

namespace {

const std::string kRoot = SIXDOF_SOURCE_DIR;

std::string read(const std::string& path) {
  std::ifstream f(path);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

/// The paper scenario with absolute paths, so variants can live in /tmp.
std::string paper_text() {
  std::string t = read(kRoot + "/tools/scenarios/paper.toml");
  t = replaced(t, "\"../../firmware/config/default.toml\"", "\"" + kRoot + "/firmware/config/default.toml\"");
  t = replaced(t, "\"../../ports/sim/plant.toml\"", "\"" + kRoot + "/ports/sim/plant.toml\"");
  return replaced(t, "\"../../firmware/generated/paper/gain_table.bin\"",
                  "\"" + kRoot + "/firmware/generated/paper/gain_table.bin\"");
}

std::string scenario_error(const std::string& text) {
  const test::ScratchFile f(text);
  try {
    load_scenario(f.path());
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_GROUP(Scenario){};

TEST(Scenario, PaperScenario) {
  const Scenario s = load_scenario(kRoot + "/tools/scenarios/paper.toml");
  DOUBLES_EQUAL(0.1, s.ts, 0);
  CHECK_TRUE(s.controller == ControllerKind::Mpc);
  CHECK_TRUE(s.law == VelocityLaw::Paper);
  CHECK_EQUAL(1u, s.moves.size());
  DOUBLES_EQUAL(0.540 + 0.040, s.moves[0].target(2), 1e-15);  // offset from home
  DOUBLES_EQUAL(0.05, s.planning.velocity[0], 0);             // the scenario's own planning limits
  DOUBLES_EQUAL(0.30, s.platform.motion.velocity[0], 0);      // the platform's command limits
  DOUBLES_EQUAL(8.0, s.pi[0].kp, 0);
  const GainTable t = load_gain_table(s.gains_path);
  DOUBLES_EQUAL(0.1, t.axis[0].ts, 1e-7);
}

TEST(Scenario, FirmwareScenarioRunsAtTheFirmwaresPeriod) {
  const Scenario s = load_scenario(kRoot + "/tools/scenarios/firmware.toml");
  DOUBLES_EQUAL(0.004, s.ts, 0);
  DOUBLES_EQUAL(s.platform.control.ts, s.ts, 0);
  CHECK_TRUE(s.controller == ControllerKind::Mpc);
  CHECK_TRUE(s.law == VelocityLaw::Paper);
  CHECK_EQUAL(2u, s.moves.size());
  const GainTable t = load_gain_table(s.gains_path);
  for (const AxisGains& a : t.axis) DOUBLES_EQUAL(0.004, a.ts, 1e-9);
}

TEST(Scenario, BrokenScenariosAreRefused) {
  const std::string ok = paper_text();
  CHECK_EQUAL(std::string(""), scenario_error(ok));
  STRCMP_CONTAINS("[scenario] controller: must be one of mpc, pi, not 'lqr'",
                  scenario_error(replaced(ok, "controller = \"mpc\"", "controller = \"lqr\"")).c_str());
  STRCMP_CONTAINS("[scenario] ts: must be from 0.0001 to 1 s, not -0.1", scenario_error(replaced(ok, "ts = 0.1 ", "ts = -0.1 ")).c_str());
  STRCMP_CONTAINS("[[move]] 1: the target pose is not reachable",
                  scenario_error(replaced(ok, "offset = [0.060,", "offset = [0.600,")).c_str());
  STRCMP_CONTAINS("[[move]] 1 offset: must have 6 numbers, has 5",
                  scenario_error(replaced(ok, "0.10, -0.08, 0.12]", "0.10, -0.08]")).c_str());
  STRCMP_CONTAINS("[pi]: kp must be from 0 to 10000 1/s (not 0)", scenario_error(replaced(ok, "kp = [8.0,", "kp = [0.0,")).c_str());
  STRCMP_CONTAINS("[scenario]: unknown key 'tss'", scenario_error(replaced(ok, "ts = 0.1 ", "tss = 0.1 ")).c_str());
  const size_t move = ok.find("[[move]]");
  STRCMP_CONTAINS("at least one move is needed", scenario_error(ok.substr(0, move)).c_str());
  STRCMP_CONTAINS("[scenario] platform: " SIXDOF_SOURCE_DIR "/firmware/config/missing.toml: cannot open",
                  scenario_error(replaced(ok, "default.toml\"", "missing.toml\"")).c_str());
}

TEST(Scenario, BrokenGainTableFilesAreRefused) {
  const test::ScratchFile empty("", ".bin");
  try {
    load_gain_table(empty.path());
    FAIL("an empty table must be refused");
  } catch (const ConfigError& e) {
    STRCMP_CONTAINS("invalid gain table: bad size", e.what());
  }
  std::string bytes = read(kRoot + "/firmware/generated/gain_table.bin");
  bytes[100] = char(bytes[100] ^ 0x10);
  const test::ScratchFile flipped(bytes, ".bin");
  try {
    load_gain_table(flipped.path());
    FAIL("a corrupt table must be refused");
  } catch (const ConfigError& e) {
    STRCMP_CONTAINS("invalid gain table: CRC mismatch", e.what());
  }
}

TEST(Scenario, BrokenTuningFilesAreRefused) {
  std::string ok = read(kRoot + "/firmware/config/tuning.toml");
  ok = replaced(ok, "\"../../tools/scenarios/firmware.toml\"", "\"" + kRoot + "/tools/scenarios/firmware.toml\"");
  auto error_of = [](const std::string& text) -> std::string {
    const test::ScratchFile f(text);
    try {
      load_tune_config(f.path());
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  };
  CHECK_EQUAL(std::string(""), error_of(ok));
  STRCMP_CONTAINS("[tuning] strategy: must be one of paper, lshade",
                  error_of(replaced(ok, "strategy = \"lshade\"", "strategy = \"cmaes\"")).c_str());
  STRCMP_CONTAINS("[tuning.bounds] R: must be [low, high] with 1e-12 <= low <= high <= 1e+18, not [0, 100]",
                  error_of(replaced(ok, "R  = [1e-4, 1e2]", "R  = [0, 1e2]")).c_str());
  STRCMP_CONTAINS("[tuning.bounds] N: must be integers",
                  error_of(replaced(ok, "N  = [2, 6]", "N  = [2, 40]")).c_str());
  STRCMP_CONTAINS("[tuning.bounds] N: must start at 2 or more for the offset-free law",
                  error_of(replaced(ok, "N  = [2, 6]", "N  = [1, 6]")).c_str());
  STRCMP_CONTAINS("[tuning.bounds] I: missing",
                  error_of(replaced(ok, "I  = [1e3, 1e13]", "")).c_str());
  STRCMP_CONTAINS("[tuning.bounds] I: must be [low, high] with 1e-12 <= low <= high",
                  error_of(replaced(ok, "I  = [1e3, 1e13]", "I  = [1e3, 1e2]")).c_str());
  // The paper's law ignores I (the demo's comparison tunes the offset-free law from the same file).
  CHECK_EQUAL(std::string(""), error_of(replaced(ok, "law = \"offset_free\"", "law = \"paper\"")));
  STRCMP_CONTAINS("[tuning.bounds] kp: must be [low, high] with 1e-12 <= low <= high",
                  error_of(replaced(ok, "kp = [1e-1, 1e3]", "kp = [10, 1]")).c_str());
  STRCMP_CONTAINS("[tuning] law: must be one of paper, offset_free",
                  error_of(replaced(ok, "law = \"offset_free\"", "law = \"pid\"")).c_str());
  STRCMP_CONTAINS("[tuning] evaluations: must be an integer",
                  error_of(replaced(ok, "evaluations = 6000", "evaluations = 2.5")).c_str());
  STRCMP_CONTAINS("[tuning] population: must be 0 or at least 4",
                  error_of(replaced(ok, "population = 0", "population = 2")).c_str());
  const std::string named =
      replaced(ok, "threads = 0 ", "header_namespace = \"sixdof::generated::paper\"\nthreads = 0 ");
  CHECK_EQUAL(std::string(""), error_of(named));
  CHECK_TRUE(load_tune_config(test::ScratchFile(named).path()).header_namespace == "sixdof::generated::paper");
  for (const char* bad : {"generated:paper", "generated::2", "generated::class", "generated::__x", "_Generated"}) {
    STRCMP_CONTAINS("[tuning] header_namespace: must be C++ identifiers (not keywords or reserved names)",
                    error_of(replaced(named, "generated::paper", bad)).c_str());
  }
}
