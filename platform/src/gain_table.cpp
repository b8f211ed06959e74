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
      return "a reserved field or an unused gain is not 0";
  }
  return "unknown";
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
    for (float v : {a.ts, a.p[0], a.p[1], a.q[0], a.q[1], a.r, a.i, a.tau, a.cost, a.row.kx[0], a.row.kx[1],
                    a.row.kc, a.row.ki})
      w.f32(v);
    for (float v : a.row.kr) w.f32(v);
  }
  LeWriter{out + kCrcOffset}.u32(crc32(out, kGainTableBytes));
  return kGainTableBytes;
}

GainTableError parse_gain_table(const uint8_t* data, size_t size, GainTable* out) {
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
  for (AxisGains& a : t.axis) {
    a.row.horizon = r.u16();
    const uint8_t law = r.u8();
    const uint8_t axis_reserved = r.u8();
    float* fields[] = {&a.ts,   &a.p[0], &a.p[1],      &a.q[0],      &a.q[1],   &a.r,     &a.i,
                       &a.tau, &a.cost, &a.row.kx[0], &a.row.kx[1], &a.row.kc, &a.row.ki};
    for (float* f : fields) *f = r.f32();
    for (float& k : a.row.kr) k = r.f32();
    if (a.row.horizon < 1 || a.row.horizon > kMpcMaxHorizon) return GainTableError::HorizonOutOfRange;
    if (!(a.ts > 0)) return GainTableError::NonFiniteGain;
    for (float* f : fields) {
      if (!std::isfinite(*f)) return GainTableError::NonFiniteGain;
    }
    for (float k : a.row.kr) {
      if (!std::isfinite(k)) return GainTableError::NonFiniteGain;
    }
    if (law > uint8_t(MpcLaw::OffsetFree)) return GainTableError::BadLaw;
    a.row.law = MpcLaw(law);
    if (a.row.law == MpcLaw::Paper && (a.i != 0 || a.tau != 0 || a.row.kc != 0 || a.row.ki != 0))
      return GainTableError::BadLaw;
    if (a.row.law == MpcLaw::OffsetFree && (!(a.i > 0) || a.tau < 0)) return GainTableError::BadLaw;
    if (axis_reserved != 0) return GainTableError::BadReserved;
    for (int k = 2 * (a.row.horizon + 1); k < kMpcMaxReference; ++k) {
      if (a.row.kr[k] != 0) return GainTableError::BadReserved;
    }
  }
  *out = t;
  return GainTableError::None;
}

}  // namespace sixdof
