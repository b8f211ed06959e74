// Gain tables made on the host (tools/gaingen/gain_table_io.hpp): serialised and read back by the
// firmware's parser, with the generator's version and rows; their rows recomputed from their weights
// (gain_rows_mismatch). (The parser's refusals: test_gain_table.cpp.)
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "firmware/generated/gain_table.hpp"
#include "firmware/generated/paper/gain_table.hpp"
#include "platform/gain_table.hpp"
#include "tools/gaingen/gain_table_io.hpp"

#include <CppUTest/TestHarness.h>

using namespace sixdof;

namespace {

std::vector<uint8_t> sample_bytes() {
  std::array<MpcWeights, 6> w;
  for (int i = 0; i < 6; ++i) {
    w[size_t(i)].horizon = 1 + 3 * i;
    w[size_t(i)].q[0] = 1.0 + i;
  }
  return serialize(make_gain_table(0.01, w, {1, 2, 3, 4, 5, 6}));
}

GainTable parsed(const uint8_t* data, size_t size) {
  GainTable t;
  int axis = 99;
  CHECK_TRUE(parse_gain_table(data, size, &t, &axis) == GainTableError::None);
  CHECK_EQUAL(-1, axis);
  return t;
}
GainTable parsed(const std::vector<uint8_t>& b) { return parsed(b.data(), b.size()); }
GainTable firmware_table() { return parsed(generated::kGainTableBlob, sizeof generated::kGainTableBlob); }
GainTable paper_table() { return parsed(generated::paper::kGainTableBlob, sizeof generated::paper::kGainTableBlob); }

/// What the firmware's parser says of `table` once serialised, and for which axis.
std::pair<GainTableError, int> firmware_verdict(const GainTable& table) {
  const std::vector<uint8_t> b = serialize(table);
  GainTable t;
  int axis = 99;
  const GainTableError e = parse_gain_table(b.data(), b.size(), &t, &axis);
  return {e, axis};
}

}  // namespace

TEST_GROUP(GainTable){};

TEST(GainTable, RoundTrip) {
  const std::vector<uint8_t> b = sample_bytes();
  CHECK_EQUAL(kGainTableBytes, b.size());
  GainTable t;
  CHECK_TRUE(parse_gain_table(b.data(), b.size(), &t) == GainTableError::None);
  CHECK_EQUAL(generator_version(), t.generator_version);
  for (int i = 0; i < 6; ++i) {
    CHECK_EQUAL(1 + 3 * i, t.axis[i].row.horizon);
    DOUBLES_EQUAL(0.01, t.axis[i].ts, 1e-9);
    DOUBLES_EQUAL(1.0 + i, t.axis[i].q[0], 0);
    DOUBLES_EQUAL(i + 1, t.axis[i].cost, 0);
    MpcWeights w;
    w.horizon = 1 + 3 * i;
    w.q[0] = 1.0 + i;
    const MpcGains g = compute_mpc_gains(0.01, w);
    DOUBLES_EQUAL(g.kx[0], t.axis[i].row.kx[0], 1e-6 * std::fabs(g.kx[0]));
    for (size_t k = 0; k < g.kr.size(); ++k) DOUBLES_EQUAL(g.kr[k], t.axis[i].row.kr[k], 1e-6);
    for (int k = int(g.kr.size()); k < kMpcMaxReference; ++k) DOUBLES_EQUAL(0, t.axis[i].row.kr[k], 0);
  }
}

TEST(GainTable, TheCheckedInAndTheGeneratedTablesAreTheRowsOfTheirWeights) {
  STRCMP_EQUAL("", gain_rows_mismatch(firmware_table()).c_str());
  STRCMP_EQUAL("", gain_rows_mismatch(paper_table()).c_str());
  STRCMP_EQUAL("", gain_rows_mismatch(parsed(sample_bytes())).c_str());
  // Offset-free rows, τ = 0 included, and the largest horizon.
  std::array<MpcWeights, 6> w;
  for (int i = 0; i < 6; ++i) {
    w[size_t(i)].law = MpcLaw::OffsetFree;
    w[size_t(i)].horizon = i == 5 ? kMpcMaxHorizon : 2 + i;
    w[size_t(i)].r = 1e-4;
    w[size_t(i)].i = std::pow(10.0, 2 * i);
    w[size_t(i)].tau = i == 0 ? 0.0 : 0.015;
  }
  const GainTable t = parsed(serialize(make_gain_table(0.004, w, {})));
  STRCMP_EQUAL("", gain_rows_mismatch(t).c_str());
}

TEST(GainTable, RowsNotMadeFromTheirStoredWeightsAreNamedWithTheirAxisOnTheHost) {
  // The z record's weight Q1 changed after its rows were computed: the rows are still a valid MPC row
  // (the firmware's checks pass: it cannot tell without recomputing), the host's recomputation says so.
  GainTable t = parsed(sample_bytes());
  t.axis[2].q[0] *= 3;
  const std::pair<GainTableError, int> verdict = firmware_verdict(t);
  CHECK_TRUE(verdict.first == GainTableError::None);
  const std::string m = gain_rows_mismatch(t);
  STRCMP_CONTAINS("z: K", m.c_str());
  STRCMP_CONTAINS("its weights give", m.c_str());
  STRCMP_CONTAINS("not made from the stored weights", m.c_str());
  CHECK_EQUAL(0u, m.find("z: "));
  // Rows computed for another period than the one stored (pitch), and another horizon's (yaw).
  t = firmware_table();
  t.axis[4].ts = 0.005f;
  CHECK_EQUAL(0u, gain_rows_mismatch(t).find("pitch: "));
  t = paper_table();
  GainTable longer = remake_gain_table(t, 0.1, 3);
  t.axis[5].row = longer.axis[5].row;
  t.axis[5].row.horizon = 1;  // N stored as 1, rows of N = 3 (the firmware refuses the unused gains)
  CHECK_EQUAL(0u, gain_rows_mismatch(t).find("yaw: "));
  CHECK_TRUE(firmware_verdict(t) == std::make_pair(GainTableError::UnusedGain, 5));
}

TEST(GainTable, TheRecomputationToleranceIsOneInAHundredThousandOfTheLargestGainOfItsKind) {
  GainTable t = firmware_table();
  double velocity_scale = std::max(std::fabs(t.axis[4].row.kx[1]), std::fabs(t.axis[4].row.kc));
  for (int k = 1; k < kMpcMaxReference; k += 2)
    velocity_scale = std::max(velocity_scale, double(std::fabs(t.axis[4].row.kr[k])));
  const float kr1 = t.axis[4].row.kr[1];
  t.axis[4].row.kr[1] = float(kr1 + 0.5 * kRowRecomputeTolerance * velocity_scale);
  STRCMP_EQUAL("", gain_rows_mismatch(t).c_str());
  t.axis[4].row.kr[1] = float(kr1 + 2 * kRowRecomputeTolerance * velocity_scale);
  STRCMP_CONTAINS("pitch: Kr[1] is", gain_rows_mismatch(t).c_str());
  // Ki on its own scale: 1e-4 off is a mismatch.
  t = firmware_table();
  t.axis[0].row.ki *= 1.0001f;
  STRCMP_CONTAINS("x: Ki is", gain_rows_mismatch(t).c_str());
}

TEST(GainTable, WeightsThatGiveNoRowsAreNamedWithTheirAxis) {
  GainTable t = firmware_table();
  t.axis[3].row.horizon = 1;  // the offset-free law needs N >= 2
  const std::string m = gain_rows_mismatch(t);
  CHECK_EQUAL(0u, m.find("roll: its weights give no gain rows: "));
  STRCMP_CONTAINS("N >= 2", m.c_str());
}

TEST(GainTable, RemadeTablesLoadWhereTheirWeightsStabiliseTheAxisAndNamesTheAxisWhereNot) {
  // sixdof-host recomputes the firmware's table for its own period (remake_gain_table). At the rates a
  // bus carries (2 to 5 ms) every axis passes, and the rows are those of the weights.
  for (double ts : {0.002, 0.0025, 0.003, 0.005}) {
    const GainTable t = remake_gain_table(firmware_table(), ts);
    CHECK_TRUE(firmware_verdict(t) == std::make_pair(GainTableError::None, -1));
    STRCMP_EQUAL("", gain_rows_mismatch(t).c_str());
  }
  // At 10 ms the rotation weights (tuned for 4 ms) no longer stabilise the lagged model: ρ = 1.033.
  const GainTable slow = remake_gain_table(firmware_table(), 0.01);
  CHECK_TRUE(firmware_verdict(slow) == std::make_pair(GainTableError::UnstableLoop, 3));
  CHECK_FALSE(design_loop_poles_within(slow.axis[3], 0.0f));
  CHECK_TRUE(design_loop_poles_within(slow.axis[0], 0.0f));  // x, y, z still do
  // The paper's table at 4 ms: its x rows' position mode has a 3-hour time constant, refused; at 10 ms
  // (14 min) it loads.
  CHECK_TRUE(firmware_verdict(remake_gain_table(paper_table(), 0.004)) ==
             std::make_pair(GainTableError::UnstableLoop, 0));
  CHECK_TRUE(firmware_verdict(remake_gain_table(paper_table(), 0.01)) == std::make_pair(GainTableError::None, -1));
}
