#include "platform/gain_table.hpp"

#include <cmath>

#include "platform/little_endian.hpp"

namespace sixdof {
namespace {

constexpr size_t kCrcOffset = 20;

}  // namespace

const char* to_string(GainTableError e) {
  switch (e) {
    case GainTableError::None:
      return "ok";
    case GainTableError::BadSize:
      return "bad size";
    case GainTableError::BadMagic:
      return "bad magic";
    case GainTableError::BadVersion:
      return "unsupported format version";
    case GainTableError::OldVersion:
      return "format version 1 (before the offset-free law): regenerate it with sixdof-gaingen tune";
    case GainTableError::BadLayout:
      return "axis count or horizon capacity mismatch";
    case GainTableError::BadCrc:
      return "CRC mismatch";
    case GainTableError::HorizonOutOfRange:
      return "horizon out of range";
    case GainTableError::NonFiniteGain:
      return "non-finite gain or period";
    case GainTableError::BadLaw:
      return "unknown law, or the offset-free law's I, tau, Kc or Ki on a paper-law row";
    case GainTableError::BadReserved:
      return "a reserved field is not 0";
    case GainTableError::UnusedGain:
      return "a gain past 2(N+1) is not 0";
    case GainTableError::BadWeight:
      return "a weight P1, P2, Q1, Q2 or R is not positive";
    case GainTableError::UnstableLoop:
      return "its rows do not stabilise the axis's model with the margin (a closed-loop pole outside "
             "1 - ts/3600 s: unstable, or a mode slower than an hour)";
    case GainTableError::BadIntegral:
      return "its integral gain Ki is positive: the integral would drive the axis away from the target";
    case GainTableError::BadReference:
      return "its Kr does not match its Kx and Kc: a reference at rest or at constant velocity would leave an error";
  }
  return "unknown";
}

const char* gain_axis_name(int axis) {
  static const char* const names[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
  return axis >= 0 && axis < 6 ? names[axis] : "table";
}

namespace {
/// The running (not yet inverted) CRC-32 register after feeding data.
uint32_t crc32_update(uint32_t crc, const uint8_t* data, size_t size) {
  for (size_t i = 0; i < size; ++i) {
    crc ^= data[i];
    for (int b = 0; b < 8; ++b) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return crc;
}
}  // namespace

uint32_t crc32(const uint8_t* data, size_t size) { return ~crc32_update(0xFFFFFFFFu, data, size); }

size_t serialize_gain_table(const GainTable& t, uint8_t* out, size_t capacity) {
  if (capacity < kGainTableBytes) return 0;
  std::memset(out, 0, kGainTableBytes);
  LeWriter w{out};
  w.u32(kGainTableMagic);
  w.u16(kGainTableFormatVersion);
  w.u16(6);
  w.u32(t.generator_version);
  w.u16(uint16_t(kMpcMaxHorizon));
  w.u16(0);
  w.u32(uint32_t(6 * kGainAxisBytes));
  w.u32(0);  // CRC, filled in below
  for (const AxisGains& a : t.axis) {
    w.u16(uint16_t(a.row.horizon));
    w.u8(uint8_t(a.row.law));
    w.u8(0);
    for (float v :
         {a.ts, a.p[0], a.p[1], a.q[0], a.q[1], a.r, a.i, a.tau, a.cost, a.row.kx[0], a.row.kx[1], a.row.kc, a.row.ki})
      w.f32(v);
    for (float v : a.row.kr) w.f32(v);
  }
  LeWriter{out + kCrcOffset}.u32(crc32(out, kGainTableBytes));
  return kGainTableBytes;
}

namespace {

/// 1 − e^(−x) for x ≥ 0 in float, to a few ulp relative (no expf on the target, and 1 − expf(−x) would
/// lose the digits of a slow lag): halve x to at most 1/8, Taylor there, then 1 − e^(−2y) = b·(2 − b)
/// per doubling, which never grows b's relative error.
float one_minus_exp_neg(float x) {
  if (!(x < 64.0f)) return 1.0f;  // e^−64 < 1e-27 (and NaN, which the caller has excluded)
  int doublings = 0;
  while (x > 0.125f) {
    x *= 0.5f;
    ++doublings;
  }
  float b = x * (1.0f - x / 2.0f * (1.0f - x / 3.0f * (1.0f - x / 4.0f * (1.0f - x / 5.0f * (1.0f - x / 6.0f)))));
  for (; doublings > 0; --doublings) b *= 2.0f - b;
  return b;
}

/// The characteristic polynomial of E = M − I, q(w) = det(wI − E) = w³ + e2·w² + e1·w + e0, and its
/// derivative: M's poles are z = 1 + w.
struct ShiftedPolynomial {
  float e2, e1, e0;
  float at(float w) const { return ((w + e2) * w + e1) * w + e0; }
  float slope(float w) const { return (3.0f * w + 2.0f * e2) * w + e1; }
};

ShiftedPolynomial characteristic(const float e[3][3]) {
  const float trace = e[0][0] + e[1][1] + e[2][2];
  const float minors = (e[0][0] * e[1][1] - e[0][1] * e[1][0]) + (e[0][0] * e[2][2] - e[0][2] * e[2][0]) +
                       (e[1][1] * e[2][2] - e[1][2] * e[2][1]);
  const float det = e[0][0] * (e[1][1] * e[2][2] - e[1][2] * e[2][1]) -
                    e[0][1] * (e[1][0] * e[2][2] - e[1][2] * e[2][0]) +
                    e[0][2] * (e[1][0] * e[2][1] - e[1][1] * e[2][0]);
  return {-trace, minors, -det};
}

}  // namespace

bool design_loop_poles_within(const AxisGains& a, float margin) {
  // M − I of the design loop, 3 × 3 (the paper's 2 × 2 with a decoupled pole at z = 0 added).
  const float ts = a.ts, h = ts / 2.0f, k0 = a.row.kx[0], k1 = a.row.kx[1];
  float e[3][3] = {};
  if (a.row.law == MpcLaw::Paper) {
    // A + B·Kx, A = [[1, ts], [0, 1]], B = [ts²/2, ts].
    e[0][0] = h * ts * k0;
    e[0][1] = ts + h * ts * k1;
    e[1][0] = ts * k0;
    e[1][1] = ts * k1;
    e[2][2] = -1.0f;
  } else if (a.row.law == MpcLaw::OffsetFree) {
    // [s v p]: s += lag·v + (ts − lag)·p, v += (1 − d)(p − v), p += U·ts/2 with U = Kx·[s v] + Kc·p;
    // d = e^(−ts/τ) (0 for τ = 0), lag = τ(1 − d) (mpc_gains.cpp, offset_free_gains).
    const float b = a.tau > 0.0f ? one_minus_exp_neg(ts / a.tau) : 1.0f;
    const float lag = a.tau * b;
    e[0][1] = lag;
    e[0][2] = ts - lag;
    e[1][1] = -b;
    e[1][2] = b;
    e[2][0] = h * k0;
    e[2][1] = h * k1;
    e[2][2] = h * a.row.kc;
  } else {
    return false;
  }
  // Every root of p(z) = q(z − 1) inside |z| < r = 1 − margin: by the bilinear map z = r(1 + s)/(1 − s),
  // r³·(1 − s)³·p(r(1+s)/(1−s))/r³ = b3 s³ + b2 s² + b1 s + b0 is Hurwitz (all b > 0, b1·b2 > b0·b3), with
  //   b0 = p(r), b1 = 2r·p'(r) − 3p(r), b2 = 2r·p'(−r) + 3p(−r), b3 = −p(−r)   (times r³ > 0).
  // p and p' near z = r are q and q' near w = −margin: the slow poles keep their digits.
  const ShiftedPolynomial q = characteristic(e);
  const float r = 1.0f - margin;
  const float at_r = q.at(-margin), at_minus_r = q.at(margin - 2.0f);
  float c[4] = {at_r, 2.0f * r * q.slope(-margin) - 3.0f * at_r, 2.0f * r * q.slope(margin - 2.0f) + 3.0f * at_minus_r,
                -at_minus_r};
  float largest = 0.0f;
  for (float v : c) {
    if (!(v > 0.0f) || !(v < 3.0e38f)) return false;  // also NaN and overflow
    largest = v > largest ? v : largest;
  }
  for (float& v : c) v /= largest;  // the products below stay finite
  return c[1] * c[2] > c[0] * c[3];
}

GainTableError check_axis_gains(const AxisGains& a) {
  const MpcGainRow<float>& row = a.row;
  if (row.horizon < 1 || row.horizon > kMpcMaxHorizon) return GainTableError::HorizonOutOfRange;
  const float fields[] = {a.ts,  a.p[0], a.p[1],    a.q[0],    a.q[1], a.r,   a.i,
                          a.tau, a.cost, row.kx[0], row.kx[1], row.kc, row.ki};
  for (float f : fields) {
    if (!std::isfinite(f)) return GainTableError::NonFiniteGain;
  }
  for (float k : row.kr) {
    if (!std::isfinite(k)) return GainTableError::NonFiniteGain;
  }
  if (!(a.ts > 0.0f)) return GainTableError::NonFiniteGain;
  if (row.law == MpcLaw::Paper) {
    if (a.i != 0.0f || a.tau != 0.0f || row.kc != 0.0f || row.ki != 0.0f) return GainTableError::BadLaw;
  } else if (row.law == MpcLaw::OffsetFree) {
    if (!(a.i > 0.0f) || a.tau < 0.0f) return GainTableError::BadLaw;
    if (row.horizon < 2) return GainTableError::HorizonOutOfRange;  // its first move acts a period later
  } else {
    return GainTableError::BadLaw;
  }
  const int used = 2 * (row.horizon + 1);
  for (int k = used; k < kMpcMaxReference; ++k) {
    if (row.kr[k] != 0.0f) return GainTableError::UnusedGain;
  }
  for (float w : {a.p[0], a.p[1], a.q[0], a.q[1], a.r}) {
    if (!(w > 0.0f)) return GainTableError::BadWeight;
  }
  // The slowest decay allowed, per period (at most 1/2: a period of half an hour is no control period).
  const float margin = a.ts < 0.5f * kGainSlowestTimeConstant ? a.ts / kGainSlowestTimeConstant : 0.5f;
  if (!design_loop_poles_within(a, margin)) return GainTableError::UnstableLoop;
  // Ki = 0 is the inert integral of N = 2 (no move reaches a predicted z within the horizon): allowed.
  if (row.law == MpcLaw::OffsetFree && row.ki > 0.0f) return GainTableError::BadIntegral;
  // The window at rest and the ramp (header): each identity's residual against its terms' magnitudes.
  float rest = row.kx[0], rest_size = std::fabs(row.kx[0]);
  float ramp = row.kx[1] + row.kc, ramp_size = std::fabs(row.kx[1]) + std::fabs(row.kc);
  for (int i = 0; i <= row.horizon; ++i) {
    const size_t k = 2 * size_t(i);
    const float position = row.kr[k], velocity = row.kr[k + 1], ahead = float(i) * a.ts;
    rest += position;
    rest_size += std::fabs(position);
    ramp += ahead * position + velocity;
    ramp_size += ahead * std::fabs(position) + std::fabs(velocity);
  }
  if (!(std::fabs(rest) <= kGainReferenceTolerance * rest_size) ||
      !(std::fabs(ramp) <= kGainReferenceTolerance * ramp_size))
    return GainTableError::BadReference;
  return GainTableError::None;
}

GainTableError parse_gain_table(const uint8_t* data, size_t size, GainTable* out, int* axis) {
  if (axis != nullptr) *axis = -1;
  if (data == nullptr || size != kGainTableBytes) return GainTableError::BadSize;
  LeReader r{data};
  if (r.u32() != kGainTableMagic) return GainTableError::BadMagic;
  const uint16_t version = r.u16();
  if (version == 1) return GainTableError::OldVersion;
  if (version != kGainTableFormatVersion) return GainTableError::BadVersion;
  const uint16_t axes = r.u16();
  GainTable t;
  t.generator_version = r.u32();
  const uint16_t max_horizon = r.u16();
  const uint16_t reserved = r.u16();
  if (axes != 6 || max_horizon != kMpcMaxHorizon) return GainTableError::BadLayout;
  if (r.u32() != 6 * kGainAxisBytes) return GainTableError::BadSize;
  const uint32_t stored_crc = r.u32();
  // The CRC covers the table with its own field as zero.
  const uint8_t zero[4] = {0, 0, 0, 0};
  uint32_t crc = crc32_update(0xFFFFFFFFu, data, kCrcOffset);
  crc = crc32_update(crc, zero, 4);
  crc = ~crc32_update(crc, data + kCrcOffset + 4, kGainTableBytes - kCrcOffset - 4);
  if (crc != stored_crc) return GainTableError::BadCrc;
  if (reserved != 0) return GainTableError::BadReserved;
  for (int i = 0; i < 6; ++i) {
    AxisGains& a = t.axis[i];
    a.row.horizon = r.u16();
    const uint8_t law = r.u8();
    const uint8_t axis_reserved = r.u8();
    // cppcheck-suppress constVariable ; it is (const pointers), cppcheck 2.10 asks again
    float* const fields[] = {&a.ts,  &a.p[0], &a.p[1],      &a.q[0],      &a.q[1],   &a.r,     &a.i,
                             &a.tau, &a.cost, &a.row.kx[0], &a.row.kx[1], &a.row.kc, &a.row.ki};
    for (float* f : fields) *f = r.f32();
    for (float& k : a.row.kr) k = r.f32();
    GainTableError e = GainTableError::None;
    if (law > uint8_t(MpcLaw::OffsetFree)) {
      e = GainTableError::BadLaw;
    } else if (axis_reserved != 0) {
      e = GainTableError::BadReserved;
    } else {
      a.row.law = MpcLaw(law);
      e = check_axis_gains(a);
    }
    if (e != GainTableError::None) {
      if (axis != nullptr) *axis = i;
      return e;
    }
  }
  *out = t;
  return GainTableError::None;
}

}  // namespace sixdof
