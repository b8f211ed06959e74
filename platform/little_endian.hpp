// Little-endian fields in byte buffers: CANopen frames, the drives' PDOs, the
// gain-table blob, the configuration block. The one place that knows the byte order.
#pragma once

#include <cstdint>
#include <cstring>

namespace sixdof {

/// The low `bytes` (1..4) bytes of v at p, least significant first.
inline void put_le(uint8_t* p, uint32_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) p[i] = uint8_t(v >> (8 * i));
}
/// `bytes` (1..4) bytes at p, least significant first.
inline uint32_t get_le(const uint8_t* p, int bytes) {
  uint32_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = v << 8 | p[i];
  return v;
}

// The fixed sizes spelled out: compilers turn these into one load or store.
inline void put_u16(uint8_t* p, uint16_t v) {
  p[0] = uint8_t(v);
  p[1] = uint8_t(v >> 8);
}
inline void put_u32(uint8_t* p, uint32_t v) {
  p[0] = uint8_t(v);
  p[1] = uint8_t(v >> 8);
  p[2] = uint8_t(v >> 16);
  p[3] = uint8_t(v >> 24);
}
inline uint16_t get_u16(const uint8_t* p) { return uint16_t(p[0] | p[1] << 8); }
inline uint32_t get_u32(const uint8_t* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

/// IEEE 754 single precision, as its bit pattern.
inline void put_f32(uint8_t* p, float v) {
  uint32_t bits = 0;
  std::memcpy(&bits, &v, 4);
  put_u32(p, bits);
}
inline float get_f32(const uint8_t* p) {
  const uint32_t bits = get_u32(p);
  float v = 0;
  std::memcpy(&v, &bits, 4);
  return v;
}

/// Little-endian fields written one after the other (the gain table, the configuration block).
struct LeWriter {
  uint8_t* p;
  void u8(uint8_t v) { *p++ = v; }
  void u16(uint16_t v) {
    put_u16(p, v);
    p += 2;
  }
  void u32(uint32_t v) {
    put_u32(p, v);
    p += 4;
  }
  void f32(float v) {
    put_f32(p, v);
    p += 4;
  }
};

/// Little-endian fields read one after the other.
struct LeReader {
  const uint8_t* p;
  uint8_t u8() { return *p++; }
  uint16_t u16() {
    const uint16_t v = get_u16(p);
    p += 2;
    return v;
  }
  uint32_t u32() {
    const uint32_t v = get_u32(p);
    p += 4;
    return v;
  }
  float f32() {
    const float v = get_f32(p);
    p += 4;
    return v;
  }
};

}  // namespace sixdof
