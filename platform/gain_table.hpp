// The MPC gain table: what the host generator (sixdof-gaingen) hands the
// firmware. One serialised form, little-endian, fixed size, used both as the
// binary blob and as the byte array inside the generated C++ header; the
// firmware parses and validates it at boot and refuses to run on any error.
//
// Layout (offsets in bytes):
//   header, 24 bytes
//     0  u32 magic            0x54473653 ("S6GT")
//     4  u16 format version   kGainTableFormatVersion
//     6  u16 axis count       6 (x, y, z, roll, pitch, yaw)
//     8  u32 generator version (major << 16 | minor << 8 | patch)
//    12  u16 max horizon      kMpcMaxHorizon of the generator (must match)
//    14  u16 reserved         0
//    16  u32 payload bytes    6 · kGainAxisBytes
//    20  u32 CRC-32           IEEE 802.3 over the whole table with this field as 0
//   six axis records, kGainAxisBytes each
//     0  u16 horizon N        1 ≤ N ≤ kMpcMaxHorizon
//     2  u8  law              MpcLaw: 0 paper, 1 offset-free
//     3  u8  reserved         0
//     4  f32 ts, P1, P2, Q1, Q2, R, I, tau, tuning cost  (s; weights; the model's servo lag, s; loss)
//    40  f32 Kx[2], Kc, Ki                          (on s, v, the set-point acting, the error's integral)
//    56  f32 Kr[kMpcMaxReference]                   (2(N+1) used, the rest 0)
// I, tau, Kc and Ki are 0 under the paper's law.
//
// Version 1 (before the offset-free law) had no law, I or Ki; such a table is refused
// (GainTableError::OldVersion) rather than read as the paper's law: regenerate it.
#pragma once

#include <cstddef>
#include <cstdint>

#include "platform/mpc.hpp"

namespace sixdof {

constexpr uint32_t kGainTableMagic = 0x54473653u;
constexpr uint16_t kGainTableFormatVersion = 2;
constexpr size_t kGainHeaderBytes = 24;
constexpr size_t kGainAxisBytes = 56 + 4 * kMpcMaxReference;
constexpr size_t kGainTableBytes = kGainHeaderBytes + 6 * kGainAxisBytes;

struct AxisGains {
  float ts = 0;                       ///< control period the rows were computed for, s
  float p[2] = {}, q[2] = {}, r = 0;  ///< MPC weights (terminal, stage, input)
  float i = 0;    ///< weight on the integral of the error (offset-free law; 0: paper)
  float tau = 0;  ///< the drives' velocity-loop lag in the model, s (offset-free law; 0: paper)
  float cost = 0;                     ///< tuning loss this axis ended with (eq. 14)
  MpcGainRow<float> row;              ///< horizon and gain rows
};

struct GainTable {
  uint32_t generator_version = 0;
  AxisGains axis[6];
};

enum class GainTableError : uint8_t {
  None,
  BadSize,  ///< not exactly kGainTableBytes, or the payload size field disagrees
  BadMagic,
  BadVersion,  ///< format version this firmware does not read
  OldVersion,  ///< format version 1: rows for the paper's law only, no law field; regenerate the table
  BadLayout,   ///< axis count or max horizon differ from this firmware's
  BadCrc,
  HorizonOutOfRange,  ///< an axis with N < 1 or N > kMpcMaxHorizon
  NonFiniteGain,      ///< a NaN or infinite weight, gain, cost, or a period ≤ 0
  BadLaw,             ///< an unknown law, or a paper row with the offset-free law's I, tau, Kc or Ki
  BadReserved,        ///< a reserved field or a gain past 2(N+1) is not 0
};

const char* to_string(GainTableError e);

/// CRC-32 (IEEE 802.3: reflected polynomial 0xEDB88320, initial and final 0xFFFFFFFF).
uint32_t crc32(const uint8_t* data, size_t size);

/// Validates and decodes a serialised table. On error *out is left untouched.
GainTableError parse_gain_table(const uint8_t* data, size_t size, GainTable* out);

/// Writes the table into out (kGainTableBytes), computing the CRC. Returns the
/// number of bytes written, 0 if capacity is too small.
size_t serialize_gain_table(const GainTable& table, uint8_t* out, size_t capacity);

}  // namespace sixdof
