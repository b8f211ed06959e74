// The MPR fitter (tools/common/mpr_fit.hpp): fit quality over the workspace, its JSON form, and
// that the compiled-in table (firmware/generated/mpr_table.hpp) is the one it makes.
#include <cmath>

#include "firmware/generated/mpr_table.hpp"
#include "tests/support/tool_fixtures.hpp"
#include "tools/common/mpr_fit.hpp"
#include "tools/common/workspace.hpp"

#include <CppUTest/TestHarness.h>

using namespace sixdof;

namespace {
const MprFit& default_fit() {
  static const MprFit fit = fit_mpr(test::default_config(), test::default_config().mpr);
  return fit;
}
}  // namespace

TEST_GROUP(MprSeed){};

TEST(MprSeed, FitIsCloseOverTheWorkspace) {
  const MprFitError& e = default_fit().error;
  CHECK_EQUAL(test::default_config().mpr.samples, e.samples);
  CHECK_TRUE(e.rms_position < 2e-3);  // m
  CHECK_TRUE(e.max_position < 1e-2);
  CHECK_TRUE(e.rms_angle < 0.01);  // rad
  // A higher degree fits better.
  MprSettings cubic = test::default_config().mpr;
  cubic.degree = 3;
  CHECK_TRUE(fit_mpr(test::default_config(), cubic).error.rms_position < e.rms_position / 2);
}

TEST(MprSeed, CompiledInTableIsWhatTheFitterProduces) {
  // firmware/generated/mpr_table.hpp must be regenerated whenever default.toml or
  // the fit changes: sixdof-kin fit-mpr --out firmware/generated/mpr_table.hpp
  const MprFit& fit = default_fit();
  const MprTable& table = generated::kMprTable;
  CHECK_EQUAL(fit.degree, table.degree);
  for (int j = 0; j < 6; ++j) {
    DOUBLES_EQUAL(fit.centre[size_t(j)], table.centre[j], 1e-15);
    DOUBLES_EQUAL(fit.scale[size_t(j)], table.scale[j], 1e-15);
  }
  for (size_t m = 0; m < fit.coefficients.size(); ++m)
    DOUBLES_EQUAL(fit.coefficients[m], table.coefficients[m], 1e-9 * (1 + std::fabs(fit.coefficients[m])));
}

TEST(MprSeed, JsonRoundTripAndBrokenTables) {
  const MprFit& fit = default_fit();
  const MprFit back = parse_mpr_json(mpr_json(fit), "t.json");
  CHECK_EQUAL(fit.degree, back.degree);
  for (size_t m = 0; m < fit.coefficients.size(); ++m) DOUBLES_EQUAL(fit.coefficients[m], back.coefficients[m], 0);

  auto error_of = [](const std::string& text) -> std::string {
    try {
      parse_mpr_json(text, "t.json");
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  };
  STRCMP_CONTAINS("t.json: not JSON (at byte 3)", error_of("{ broken").c_str());
  STRCMP_CONTAINS("t.json: not a JSON object", error_of("[1, 2]").c_str());
  STRCMP_CONTAINS("not a sixdof MPR table", error_of("{\"format\":\"other\"}").c_str());
  std::string text = mpr_json(fit);
  STRCMP_CONTAINS("coefficients: expected 168 numbers for degree 2, got 169",
                  error_of(test::replaced(text, "\"coefficients\": [", "\"coefficients\": [1.0,")).c_str());
  STRCMP_CONTAINS("t.json: degree: must be an integer from 1 to 4, not 9",
                  error_of(test::replaced(text, "\"degree\": 2", "\"degree\": 9")).c_str());
}

TEST(MprSeed, EveryMalformedTableNamesTheKey) {
  const std::string text = mpr_json(default_fit());
  auto error_of = [&text](const std::string& from, const std::string& to) -> std::string {
    CHECK_TRUE(text.find(from) != std::string::npos);
    try {
      parse_mpr_json(test::replaced(text, from, to), "t.json");
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  };
  struct Case {
    const char *from, *to, *message;
  };
  const Case cases[] = {
      {"\"format\": \"sixdof-mpr\"", "\"format\": 1", "t.json: format: must be the string \"sixdof-mpr\""},
      {"\"format\": \"sixdof-mpr\"", "\"format\": [\"sixdof-mpr\"]", "t.json: format: must be the string"},
      {"\"format\": \"sixdof-mpr\",", "", "t.json: format: must be the string"},
      {"\"version\": 1", "\"version\": \"1\"", "t.json: version: must be the integer 1, not \"1\""},
      {"\"version\": 1", "\"version\": 1.0", "t.json: version: must be the integer 1, not 1.0"},
      {"\"version\": 1", "\"version\": 2", "t.json: version: must be the integer 1, not 2"},
      {"\"version\": 1", "\"versoin\": 1", "t.json: version: missing"},
      {"\"degree\": 2", "\"degree\": 2.5", "t.json: degree: must be an integer from 1 to 4, not 2.5"},
      {"\"degree\": 2", "\"degree\": \"2\"", "t.json: degree: must be an integer"},
      {"\"degree\": 2", "\"degree\": 18446744073709551615", "t.json: degree: must be an integer"},
      {"\"degree\": 2,", "", "t.json: degree: missing"},
      {"\"centre\": [", "\"centre\": [0.6,", "t.json: centre: expected 6 numbers, got 7"},
      {"\"centre\": [", "\"centre\": 0.6, \"x\": [", "t.json: centre: must be an array of 6 numbers"},
      {"\"scale\": [", "\"scale\": [0.0,", "t.json: scale: expected 6 numbers, got 7"},
      {"\"scale\": [", "\"sc\": [", "t.json: scale: missing"},
      {"\"coefficients\": [", "\"coefficients\": {\"a\": 1}, \"x\": [", "t.json: coefficients: must be an array"},
      {"\"validation\": {", "\"validation\": 3, \"x\": {", "t.json: validation: must be an object"},
      {"\"rms_angle\": ", "\"rms_angle\": -1, \"x\": ", "t.json: validation.rms_angle: must be a number"},
  };
  for (const Case& c : cases) STRCMP_CONTAINS(c.message, error_of(c.from, c.to).c_str());
  // One element of an array replaced: wrong types, NaN's stand-ins, values no table has.
  auto element_error = [&text](const char* key, const std::string& value) -> std::string {
    std::string t = text;
    const size_t at = t.find(std::string("\"") + key + "\": [");
    const size_t first = t.find_first_of("-0123456789", at);
    t.replace(first, t.find_first_of(",\n", first) - first, value);
    try {
      parse_mpr_json(t, "t.json");
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  };
  STRCMP_CONTAINS("t.json: centre[0]: must be a number, not \"x\"", element_error("centre", "\"x\"").c_str());
  STRCMP_CONTAINS("t.json: not a usable JSON table: number overflow parsing '1e400'",
                  element_error("centre", "1e400").c_str());
  STRCMP_CONTAINS("t.json: centre[0]: must be from -100 to 100 m, not 1e+300",
                  element_error("centre", "1e300").c_str());
  STRCMP_CONTAINS("t.json: scale[0]: must be from 1e-06 to 100 m, not 0", element_error("scale", "0").c_str());
  STRCMP_CONTAINS("t.json: scale[0]: must be from 1e-06 to 100 m, not -0.15", element_error("scale", "-0.15").c_str());
  STRCMP_CONTAINS("t.json: coefficients[0]: must be a number, not null", element_error("coefficients", "null").c_str());
  STRCMP_CONTAINS("number overflow parsing '-1e999'", element_error("coefficients", "-1e999").c_str());
  STRCMP_CONTAINS("t.json: not JSON", element_error("coefficients", "NaN").c_str());  // JSON has no NaN
  CHECK_EQUAL(std::string(""), element_error("coefficients", "1e-5"));
}

TEST(MprSeed, FitSettingsAndSamplingAreBounded) {
  const PlatformConfig& c = test::default_config();
  auto fit_error = [](const PlatformConfig& config, MprSettings s) -> std::string {
    try {
      fit_mpr(config, s);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  };
  MprSettings s = c.mpr;
  s.samples = 400;
  s.degree = 4;  // 210 terms: 1050 samples at least
  STRCMP_CONTAINS("default.toml: [mpr] samples: a degree-4 fit needs from 1050 (5 per polynomial term) to 100000",
                  fit_error(c, s).c_str());
  s.degree = 2;
  s.samples = kMprMaxSamples + 1;
  STRCMP_CONTAINS("[mpr] samples:", fit_error(c, s).c_str());
  s.samples = 4000;
  s.degree = 5;
  STRCMP_CONTAINS("[mpr] degree: must be from 1 to 4, not 5", fit_error(c, s).c_str());

  // A box that is almost never reachable is refused after kWorkspaceProbeDraws draws, not after hours.
  PlatformConfig huge = c;
  huge.workspace.half_range << 50, 50, 50, 0.26, 0.26, 0.35;
  Rng rng(1);
  WorkspaceSampler sampler(huge, rng);
  try {
    sampler.next();
    FAIL("the box must be refused");
  } catch (const ConfigError& e) {
    STRCMP_CONTAINS("[workspace]: only 0 of 10000 poses drawn from the box", e.what());
  }
  CHECK_EQUAL(kWorkspaceProbeDraws, sampler.draws());
  STRCMP_CONTAINS("[workspace]: only", fit_error(huge, c.mpr).c_str());

  // On a usable box the bounded sampler draws exactly the core sampler's poses.
  Rng a(7), b(7);
  WorkspaceSampler bounded(c, a);
  for (int i = 0; i < 200; ++i) {
    const WorkspaceSample<double> core = sample_workspace_pose(c.geometry, c.workspace.half_range, b);
    CHECK_TRUE(core.found);
    CHECK_TRUE(bounded.next() == core.pose);
  }
  CHECK_TRUE(bounded.draws() < 10 * bounded.accepted());  // the default box is mostly usable

  try {
    evaluate_mpr(c, default_fit().table(), 0, 1);
    FAIL("no validation on 0 samples");
  } catch (const ConfigError& e) {
    STRCMP_CONTAINS("samples must be from 1 to 100000, not 0", e.what());
  }
}
