// The gain-table format as the firmware reads it: the CRC, every corruption refused with its code, and
// the checks of meaning (platform/gain_table.hpp) that refuse rows with a correct CRC, each with its axis.
// (Writing tables on the host, reading them back and recomputing them: test_gain_table_io.cpp.)
#include <cmath>
#include <cstring>
#include <iterator>
#include <vector>

#include "firmware/generated/gain_table.hpp"
#include "firmware/generated/paper/gain_table.hpp"
#include "platform/gain_table.hpp"

#include <CppUTest/TestHarness.h>

using namespace sixdof;

namespace {

/// Writes a little-endian value at an offset and fixes the CRC, so that a test
/// reaches the check after the CRC.
template <class T>
void poke(std::vector<uint8_t>& b, size_t at, T v, bool fix_crc) {
  std::memcpy(b.data() + at, &v, sizeof v);  // the host is little-endian (x86-64, Cortex-M)
  if (fix_crc) {
    std::memset(b.data() + 20, 0, 4);
    const uint32_t crc = crc32(b.data(), b.size());
    std::memcpy(b.data() + 20, &crc, 4);
  }
}

GainTableError parse(const std::vector<uint8_t>& b) {
  GainTable t;
  return parse_gain_table(b.data(), b.size(), &t);
}

std::vector<uint8_t> firmware_bytes() {
  return {std::begin(generated::kGainTableBlob), std::end(generated::kGainTableBlob)};
}
std::vector<uint8_t> paper_bytes() {
  return {std::begin(generated::paper::kGainTableBlob), std::end(generated::paper::kGainTableBlob)};
}

// Offsets of an axis record's fields (platform/gain_table.hpp).
size_t field(int axis, size_t offset) { return kGainHeaderBytes + size_t(axis) * kGainAxisBytes + offset; }
constexpr size_t kTs = 4, kP1 = 8, kQ2 = 20, kR = 24, kKx0 = 40, kKx1 = 44, kKc = 48, kKi = 52;
size_t kr(int k) { return 56 + 4 * size_t(k); }

float peek(const std::vector<uint8_t>& b, size_t at) {
  float v;
  std::memcpy(&v, b.data() + at, 4);
  return v;
}

/// The error and the axis parse_gain_table reports.
struct Refusal {
  GainTableError error;
  int axis;
};
Refusal refusal(const std::vector<uint8_t>& b) {
  GainTable t;
  int axis = 99;
  const GainTableError e = parse_gain_table(b.data(), b.size(), &t, &axis);
  return {e, axis};
}
void check_refused(const std::vector<uint8_t>& b, GainTableError expected, int axis) {
  const Refusal r = refusal(b);
  STRCMP_EQUAL(to_string(expected), to_string(r.error));
  CHECK_EQUAL(axis, r.axis);
}

/// The decoded axis `axis` of the firmware's table.
AxisGains firmware_axis(int axis) {
  GainTable t;
  const std::vector<uint8_t> b = firmware_bytes();
  CHECK_TRUE(parse_gain_table(b.data(), b.size(), &t) == GainTableError::None);
  return t.axis[axis];
}

/// A paper-law axis at ts whose loop A + B·Kx has the poles z1 and z2 (real) or z1 ± j·z2 (complex) and
/// whose Kr (N = 1) satisfies both reference identities: characteristic z² − (2 + trE)z + 1 + trE + detE
/// with trE = ts²/2·Kx[0] + ts·Kx[1], detE = −ts²·Kx[0] (E = A + B·Kx − I).
AxisGains paper_axis_with_poles(double ts, double z1, double z2, bool complex = false) {
  const double trace = complex ? 2 * z1 : z1 + z2, det = complex ? z1 * z1 + z2 * z2 : z1 * z2;
  const double tr_e = trace - 2, det_e = det - 1 - tr_e;
  const double k0 = -det_e / (ts * ts), k1 = (tr_e - ts * ts / 2 * k0) / ts;
  AxisGains a;
  a.ts = float(ts);
  a.p[0] = a.p[1] = a.q[0] = a.q[1] = a.r = 1;
  a.row.law = MpcLaw::Paper;
  a.row.horizon = 1;
  a.row.kx[0] = float(k0);
  a.row.kx[1] = float(k1);
  a.row.kr[0] = float(-k0);  // Σ Kr[2i] = −Kx[0]
  a.row.kr[1] = float(-k1);  // ts·(0·Kr[0] + 1·Kr[2]) + Kr[1] + Kr[3] = −Kx[1]
  return a;
}

}  // namespace

TEST_GROUP(GainTable){};

TEST(GainTable, Crc32CheckValue) {
  const char* text = "123456789";
  CHECK_EQUAL(0xCBF43926u, crc32(reinterpret_cast<const uint8_t*>(text), 9));
}

TEST(GainTable, EveryCorruptionHasItsCode) {
  // The table the firmware compiles in; every corruption below is refused whatever its gains.
  const std::vector<uint8_t> good(std::begin(generated::kGainTableBlob), std::end(generated::kGainTableBlob));
  CHECK_TRUE(parse(good) == GainTableError::None);
  std::vector<uint8_t> b = good;
  b.pop_back();
  CHECK_TRUE(parse(b) == GainTableError::BadSize);
  CHECK_TRUE(parse_gain_table(nullptr, 0, nullptr) == GainTableError::BadSize);

  b = good;
  poke<uint32_t>(b, 0, 0x12345678u, false);
  CHECK_TRUE(parse(b) == GainTableError::BadMagic);

  b = good;
  poke<uint16_t>(b, 4, 3, false);
  CHECK_TRUE(parse(b) == GainTableError::BadVersion);
  // A table of version 1 (no law, no offset-free rows) is refused with a reason that says so, even with a
  // CRC that fits: its bytes would be misread as version 2's.
  b = good;
  poke<uint16_t>(b, 4, 1, true);
  CHECK_TRUE(parse(b) == GainTableError::OldVersion);
  STRCMP_CONTAINS("format version 1", to_string(GainTableError::OldVersion));
  STRCMP_CONTAINS("regenerate", to_string(GainTableError::OldVersion));

  b = good;
  poke<uint16_t>(b, 6, 5, false);  // axis count
  CHECK_TRUE(parse(b) == GainTableError::BadLayout);
  b = good;
  poke<uint16_t>(b, 12, 16, false);  // the generator's horizon capacity
  CHECK_TRUE(parse(b) == GainTableError::BadLayout);

  b = good;
  poke<uint32_t>(b, 16, 100, false);  // payload size
  CHECK_TRUE(parse(b) == GainTableError::BadSize);

  b = good;
  b[kGainHeaderBytes + 50] ^= 0x01;  // one flipped bit in a gain
  CHECK_TRUE(parse(b) == GainTableError::BadCrc);
  b = good;
  b[20] ^= 0x80;  // in the CRC itself
  CHECK_TRUE(parse(b) == GainTableError::BadCrc);

  b = good;
  poke<uint16_t>(b, kGainHeaderBytes + 2 * kGainAxisBytes, 0, true);  // axis 2: N = 0
  CHECK_TRUE(parse(b) == GainTableError::HorizonOutOfRange);
  b = good;
  poke<uint16_t>(b, kGainHeaderBytes, uint16_t(kMpcMaxHorizon + 1), true);
  CHECK_TRUE(parse(b) == GainTableError::HorizonOutOfRange);

  b = good;
  poke<float>(b, kGainHeaderBytes + 5 * kGainAxisBytes + 56 + 4 * 3, NAN, true);  // yaw Kr[3]
  CHECK_TRUE(parse(b) == GainTableError::NonFiniteGain);
  b = good;
  poke<float>(b, kGainHeaderBytes + 40, INFINITY, true);  // x Kx[0]
  CHECK_TRUE(parse(b) == GainTableError::NonFiniteGain);
  b = good;
  poke<float>(b, kGainHeaderBytes + 52, NAN, true);  // x Ki
  CHECK_TRUE(parse(b) == GainTableError::NonFiniteGain);

  // The law: known, and a paper row carries none of the offset-free law's weight, lag or gains.
  CHECK_TRUE(good[kGainHeaderBytes + 2] == uint8_t(MpcLaw::OffsetFree));
  b = good;
  poke<uint8_t>(b, kGainHeaderBytes + 2, 2, true);
  CHECK_TRUE(parse(b) == GainTableError::BadLaw);
  b = good;
  poke<uint8_t>(b, kGainHeaderBytes + 2, uint8_t(MpcLaw::Paper), true);  // offset-free rows read as the paper's
  CHECK_TRUE(parse(b) == GainTableError::BadLaw);
  b = good;
  poke<float>(b, kGainHeaderBytes + 28, 0.0f, true);  // x I = 0 under the offset-free law
  CHECK_TRUE(parse(b) == GainTableError::BadLaw);
  b = good;
  poke<float>(b, kGainHeaderBytes + 32, -0.01f, true);  // x tau < 0
  CHECK_TRUE(parse(b) == GainTableError::BadLaw);

  // Reserved fields and the gains past 2(N+1) are 0.
  b = good;
  poke<uint16_t>(b, 14, 1, true);
  CHECK_TRUE(parse(b) == GainTableError::BadReserved);
  b = good;
  poke<uint8_t>(b, kGainHeaderBytes + 3, 1, true);
  CHECK_TRUE(parse(b) == GainTableError::BadReserved);
  b = good;
  const int n = good[kGainHeaderBytes] | good[kGainHeaderBytes + 1] << 8;
  poke<float>(b, kGainHeaderBytes + 56 + 4 * size_t(2 * (n + 1)), 1.0f, true);  // x Kr[2(N+1)]
  CHECK_TRUE(parse(b) == GainTableError::UnusedGain);
  b = good;
  poke<float>(b, kGainHeaderBytes + 4, 0.0f, true);  // x ts
  CHECK_TRUE(parse(b) == GainTableError::NonFiniteGain);

  // A refused table leaves the destination untouched.
  GainTable t;
  t.generator_version = 77;
  parse_gain_table(b.data(), b.size(), &t);
  CHECK_EQUAL(77u, t.generator_version);
  STRCMP_EQUAL("CRC mismatch", to_string(GainTableError::BadCrc));
}

// ---- the checks of meaning (a correct CRC, rows that must not run) --------------------------------

TEST(GainTable, BothCheckedInTablesPassWithTheirMeasuredSpectralRadii) {
  for (const std::vector<uint8_t>& b : {firmware_bytes(), paper_bytes()}) {
    const Refusal r = refusal(b);
    STRCMP_EQUAL("ok", to_string(r.error));
    CHECK_EQUAL(-1, r.axis);
  }
  // The spectral radius of each design loop, bracketed (numbers in platform/gain_table.hpp): the firmware's
  // table (offset-free, 4 ms, the lagged model without the integral) 0.7301 on x, y, z and 0.8364 on roll,
  // pitch, yaw; the paper's (0.1 s, A + B·Kx) 0.9791 and 0.9889.
  GainTable fw, paper;
  const std::vector<uint8_t> f = firmware_bytes(), p = paper_bytes();
  CHECK_TRUE(parse_gain_table(f.data(), f.size(), &fw) == GainTableError::None);
  CHECK_TRUE(parse_gain_table(p.data(), p.size(), &paper) == GainTableError::None);
  const double radius[2][2] = {{0.7301, 0.8364}, {0.9791, 0.9889}};
  for (int i = 0; i < 6; ++i) {
    const double rho_fw = radius[0][i / 3], rho_paper = radius[1][i / 3];
    CHECK_TRUE(design_loop_poles_within(fw.axis[i], float(1 - rho_fw - 1e-4)));
    CHECK_FALSE(design_loop_poles_within(fw.axis[i], float(1 - rho_fw + 1e-4)));
    CHECK_TRUE(design_loop_poles_within(paper.axis[i], float(1 - rho_paper - 1e-4)));
    CHECK_FALSE(design_loop_poles_within(paper.axis[i], float(1 - rho_paper + 1e-4)));
    CHECK_TRUE(check_axis_gains(fw.axis[i]) == GainTableError::None);
    CHECK_TRUE(check_axis_gains(paper.axis[i]) == GainTableError::None);
  }
}

TEST(GainTable, EveryRefusalHasItsOwnText) {
  for (int i = int(GainTableError::BadSize); i <= int(GainTableError::BadReference); ++i) {
    CHECK_FALSE(std::strcmp("unknown", to_string(GainTableError(i))) == 0);
    for (int j = 0; j < i; ++j)
      CHECK_FALSE(std::strcmp(to_string(GainTableError(j)), to_string(GainTableError(i))) == 0);
  }
  STRCMP_CONTAINS("stabilise", to_string(GainTableError::UnstableLoop));
  STRCMP_CONTAINS("3600 s", to_string(GainTableError::UnstableLoop));
  STRCMP_CONTAINS("2(N+1)", to_string(GainTableError::UnusedGain));
  STRCMP_CONTAINS("Ki", to_string(GainTableError::BadIntegral));
  STRCMP_CONTAINS("Kr", to_string(GainTableError::BadReference));
  STRCMP_CONTAINS("weight", to_string(GainTableError::BadWeight));
  STRCMP_EQUAL("roll", gain_axis_name(3));
  STRCMP_EQUAL("yaw", gain_axis_name(5));
  STRCMP_EQUAL("table", gain_axis_name(-1));
  STRCMP_EQUAL("table", gain_axis_name(6));
}

TEST(GainTable, TheTablesOwnErrorsHaveNoAxis) {
  std::vector<uint8_t> b = firmware_bytes();
  b[kGainHeaderBytes + 50] ^= 0x01;
  check_refused(b, GainTableError::BadCrc, -1);
  b = firmware_bytes();
  poke<uint16_t>(b, 14, 1, true);  // the header's reserved field
  check_refused(b, GainTableError::BadReserved, -1);
  b.pop_back();
  check_refused(b, GainTableError::BadSize, -1);
}

TEST(GainTable, ANonZeroReservedByteIsRefusedWithItsAxis) {
  std::vector<uint8_t> b = firmware_bytes();
  poke<uint8_t>(b, field(3, 3), 0x40, true);
  check_refused(b, GainTableError::BadReserved, 3);
  b = paper_bytes();
  poke<uint8_t>(b, field(5, 3), 1, true);
  check_refused(b, GainTableError::BadReserved, 5);
}

TEST(GainTable, ANonZeroGainPastTwoNPlusOneIsRefusedWithItsAxis) {
  // The paper table's roll row: N = 1, Kr[0..3] used; Kr[4] and the last Kr[65] must be 0.
  std::vector<uint8_t> b = paper_bytes();
  CHECK_EQUAL(1, b[field(3, 0)]);
  poke<float>(b, field(3, kr(4)), 1e-3f, true);
  check_refused(b, GainTableError::UnusedGain, 3);
  b = paper_bytes();
  poke<float>(b, field(4, kr(kMpcMaxReference - 1)), -1e-20f, true);
  check_refused(b, GainTableError::UnusedGain, 4);
  b = paper_bytes();
  poke<float>(b, field(3, kr(3)), 0.0f, true);  // a used one may be 0 as far as this check goes
  CHECK_FALSE(refusal(b).error == GainTableError::UnusedGain);
}

TEST(GainTable, AWeightThatIsNotPositiveAndFiniteIsRefusedWithItsAxis) {
  std::vector<uint8_t> b = firmware_bytes();
  poke<float>(b, field(1, kQ2), 0.0f, true);
  check_refused(b, GainTableError::BadWeight, 1);
  b = firmware_bytes();
  poke<float>(b, field(4, kP1), -peek(b, field(4, kP1)), true);
  check_refused(b, GainTableError::BadWeight, 4);
  b = paper_bytes();
  poke<float>(b, field(2, kR), -1e-30f, true);
  check_refused(b, GainTableError::BadWeight, 2);
  b = paper_bytes();
  poke<float>(b, field(5, kR), NAN, true);
  check_refused(b, GainTableError::NonFiniteGain, 5);
  b = firmware_bytes();
  poke<float>(b, field(2, kQ2), INFINITY, true);
  check_refused(b, GainTableError::NonFiniteGain, 2);
  b = firmware_bytes();
  poke<float>(b, field(0, kTs), -0.004f, true);
  check_refused(b, GainTableError::NonFiniteGain, 0);
}

TEST(GainTable, ASignFlippedKxIsRefusedWithItsAxis) {
  // Kx negated: a real pole above 1 (det(I − M) changes sign with Kx[0]). On the firmware's pitch row
  // (offset-free) and the paper's z row.
  std::vector<uint8_t> b = firmware_bytes();
  poke<float>(b, field(4, kKx0), -peek(b, field(4, kKx0)), true);
  poke<float>(b, field(4, kKx1), -peek(b, field(4, kKx1)), true);
  check_refused(b, GainTableError::UnstableLoop, 4);
  b = paper_bytes();
  poke<float>(b, field(2, kKx0), -peek(b, field(2, kKx0)), true);
  poke<float>(b, field(2, kKx1), -peek(b, field(2, kKx1)), true);
  check_refused(b, GainTableError::UnstableLoop, 2);
  // Kx[0] and every Kr flipped together (test_closed_loop's WrongGainsAreNoticed: the reference
  // identities still hold): the loop refuses it.
  b = paper_bytes();
  poke<float>(b, field(0, kKx0), -peek(b, field(0, kKx0)), true);
  for (int k = 0; k < 6; ++k) poke<float>(b, field(0, kr(k)), -peek(b, field(0, kr(k))), true);
  check_refused(b, GainTableError::UnstableLoop, 0);
  // Kc flipped on the firmware's y row (the set-point acting, fed back the wrong way).
  b = firmware_bytes();
  poke<float>(b, field(1, kKc), -peek(b, field(1, kKc)), true);
  check_refused(b, GainTableError::UnstableLoop, 1);
}

TEST(GainTable, AnUnstableRowIsRefusedWithItsAxis) {
  // Every gain of a row scaled together: the reference identities still hold (they are linear), the loop
  // does not. The firmware's yaw row ×8: a pole at 3.3; its x row ×2: a pole at 2.0 (its design loop has
  // a gain margin below 1.5 on the model).
  std::vector<uint8_t> b = firmware_bytes();
  for (size_t at : {kKx0, kKx1, kKc, kKi}) poke<float>(b, field(5, at), 8 * peek(b, field(5, at)), false);
  for (int k = 0; k < 8; ++k) poke<float>(b, field(5, kr(k)), 8 * peek(b, field(5, kr(k))), k == 7);
  check_refused(b, GainTableError::UnstableLoop, 5);
  b = firmware_bytes();
  for (size_t at : {kKx0, kKx1, kKc, kKi}) poke<float>(b, field(0, at), 2 * peek(b, field(0, at)), false);
  for (int k = 0; k < 14; ++k) poke<float>(b, field(0, kr(k)), 2 * peek(b, field(0, kr(k))), k == 13);
  check_refused(b, GainTableError::UnstableLoop, 0);
  // Halved, the same rows are slower but stable: they load.
  b = firmware_bytes();
  for (size_t at : {kKx0, kKx1, kKc, kKi}) poke<float>(b, field(0, at), 0.5f * peek(b, field(0, at)), false);
  for (int k = 0; k < 14; ++k) poke<float>(b, field(0, kr(k)), 0.5f * peek(b, field(0, kr(k))), k == 13);
  check_refused(b, GainTableError::None, -1);
}

TEST(GainTable, TheMarginIsOneHourAtEveryPeriod) {
  // Poles placed on either side of 1 − ts/3600 s, real (a slow position mode) and complex, and near −1.
  for (double ts : {0.001, 0.004, 0.1, 1.0}) {
    const double edge = 1 - ts / 3600;  // the smallest radius refused
    const double inside = 1 - 2 * ts / 3600, outside = 1 - 0.5 * ts / 3600;
    CHECK_TRUE(check_axis_gains(paper_axis_with_poles(ts, inside, 0.5)) == GainTableError::None);
    CHECK_TRUE(check_axis_gains(paper_axis_with_poles(ts, outside, 0.5)) == GainTableError::UnstableLoop);
    CHECK_TRUE(check_axis_gains(paper_axis_with_poles(ts, 1.001, 0.5)) == GainTableError::UnstableLoop);
    CHECK_TRUE(check_axis_gains(paper_axis_with_poles(ts, 0.3, -0.99)) == GainTableError::None);
    CHECK_TRUE(check_axis_gains(paper_axis_with_poles(ts, 0.3, -1.01)) == GainTableError::UnstableLoop);
    // z = ρ(cos θ ± j sin θ), θ = 0.2 rad.
    for (double rho : {inside, outside, 1.01}) {
      const AxisGains a = paper_axis_with_poles(ts, rho * std::cos(0.2), rho * std::sin(0.2), true);
      CHECK_EQUAL(rho < edge, check_axis_gains(a) == GainTableError::None);
      if (rho >= edge) CHECK_TRUE(check_axis_gains(a) == GainTableError::UnstableLoop);
    }
  }
  // Through the parser, with its axis: the paper table's pitch row replaced by one with a 2-hour mode.
  GainTable t;
  const std::vector<uint8_t> p = paper_bytes();
  CHECK_TRUE(parse_gain_table(p.data(), p.size(), &t) == GainTableError::None);
  t.axis[4] = paper_axis_with_poles(0.1, 1 - 0.1 / 7200, 0.5);
  std::vector<uint8_t> b(kGainTableBytes);
  CHECK_EQUAL(kGainTableBytes, serialize_gain_table(t, b.data(), b.size()));
  check_refused(b, GainTableError::UnstableLoop, 4);
  t.axis[4] = paper_axis_with_poles(0.1, 1 - 0.1 / 1800, 0.5);  // half an hour: loads
  serialize_gain_table(t, b.data(), b.size());
  check_refused(b, GainTableError::None, -1);
}

TEST(GainTable, AnIntegralOfTheWrongSignIsRefusedAndAnInertOneIsNot) {
  // The firmware's roll row with Ki flipped: its integral loop gets a real pole at 1.16.
  std::vector<uint8_t> b = firmware_bytes();
  CHECK_TRUE(peek(b, field(3, kKi)) < 0);
  poke<float>(b, field(3, kKi), -peek(b, field(3, kKi)), true);
  check_refused(b, GainTableError::BadIntegral, 3);
  // Ki = 0 (what N = 2 gives: no move reaches a predicted z) does not act, and is allowed.
  b = firmware_bytes();
  poke<float>(b, field(2, kKi), 0.0f, true);
  check_refused(b, GainTableError::None, -1);
  // The integral's own loop is not required to be stable: the shipped roll row's has a pole at 1.009.
  AxisGains roll = firmware_axis(3);
  CHECK_TRUE(check_axis_gains(roll) == GainTableError::None);
  // The offset-free law needs N >= 2 (its first move acts a period later).
  roll.row.horizon = 1;
  CHECK_TRUE(check_axis_gains(roll) == GainTableError::HorizonOutOfRange);
}

TEST(GainTable, AReferenceRowThatDoesNotBelongToItsStateGainsIsRefusedWithItsAxis) {
  // Σ Kr[2i] = −Kx[0]: one position gain of the firmware's y row 1 % off.
  std::vector<uint8_t> b = firmware_bytes();
  poke<float>(b, field(1, kr(2)), 1.01f * peek(b, field(1, kr(2))), true);
  check_refused(b, GainTableError::BadReference, 1);
  // The ramp identity: the paper's z row with its velocity gains flipped (Kx kept: the loop is stable).
  b = paper_bytes();
  for (int k : {1, 3, 5}) poke<float>(b, field(2, kr(k)), -peek(b, field(2, kr(k))), true);
  check_refused(b, GainTableError::BadReference, 2);
  // Every Kr flipped, Kx kept (the sign-flipped rows of the issue), on the firmware's roll row.
  b = firmware_bytes();
  for (int k = 0; k < 8; ++k) poke<float>(b, field(3, kr(k)), -peek(b, field(3, kr(k))), true);
  check_refused(b, GainTableError::BadReference, 3);
  // The window shifted by one step (Kr[2i] moved to Kr[2i + 2]): the sums hold, the ramp does not.
  b = paper_bytes();
  const float k0 = peek(b, field(0, kr(0))), k2 = peek(b, field(0, kr(2))), k4 = peek(b, field(0, kr(4)));
  poke<float>(b, field(0, kr(0)), 0.0f, false);
  poke<float>(b, field(0, kr(2)), k0, false);
  poke<float>(b, field(0, kr(4)), k2, false);
  poke<float>(b, field(0, kr(6)), k4, true);  // N = 2 on x: Kr[6] is past 2(N+1)...
  check_refused(b, GainTableError::UnusedGain, 0);
  poke<float>(b, field(0, kr(6)), 0.0f, false);
  poke<float>(b, field(0, kr(4)), k2 + k4, true);  // ...so fold it into the last used one
  check_refused(b, GainTableError::BadReference, 0);
  // The tolerance: a change within 1e-4 of the terms' sum is float rounding, 1e-3 is not.
  AxisGains y = firmware_axis(1);
  double size = std::fabs(y.row.kx[0]);
  for (int i = 0; i <= y.row.horizon; ++i) size += std::fabs(y.row.kr[2 * i]);
  y.row.kr[0] += float(3e-5 * size);
  CHECK_TRUE(check_axis_gains(y) == GainTableError::None);
  y.row.kr[0] += float(1e-3 * size);
  CHECK_TRUE(check_axis_gains(y) == GainTableError::BadReference);
}
