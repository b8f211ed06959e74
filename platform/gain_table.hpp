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
//
// What parse_gain_table checks (at the firmware's boot, never in the control cycle). The CRC only says
// the bytes are the ones the host wrote; a table with a correct CRC is also checked for meaning, axis by
// axis (check_axis_gains), and the first failure is reported with its axis:
//   - integrity: size, magic, format version, layout, CRC; reserved fields 0 (BadReserved);
//   - fields: 1 ≤ N ≤ kMpcMaxHorizon, N ≥ 2 under the offset-free law (HorizonOutOfRange); every value
//     finite, ts > 0 (NonFiniteGain); a known law, the paper's with I = τ = Kc = Ki = 0, the offset-free
//     with I > 0 and τ ≥ 0 (BadLaw); the gains past 2(N+1) 0 (UnusedGain); P1, P2, Q1, Q2, R > 0
//     (BadWeight);
//   - the loop (UnstableLoop): the closed loop of the model the rows were designed on has every pole
//     inside the circle of radius 1 − ts/kGainSlowestTimeConstant (1 hour: every mode of the nominal loop
//     decays at least by e per hour; see below). The paper's law: the double integrator of eq. 1–2,
//     A + B·Kx on X = [s v]. The offset-free law: the lagged model of mpc.hpp on [s v p] with Kx and Kc,
//     WITHOUT the integral z: the integral acts only at rest, inside a small zone around the target, and
//     its linear loop is not required to be stable — the shipped firmware table's rotation rows put a pole
//     of it at 1.009, a complex pair, held in check by the zone and HoldWindow (README, Control) — so only
//     its direction is checked (BadIntegral: Ki ≤ 0, the integral pushes back towards the target). With
//     the loop without z stable (so Kx[0] < 0), the loop with z has det(I − M₄) = det(I − M₃)·ts·Ki/Kx[0]:
//     a Ki > 0 puts a real pole of it above 1 whatever the rest (1.16 for the rotation rows with Ki
//     flipped). Ki = 0 is allowed: it is what N = 2 gives (no move reaches a predicted z within the
//     horizon), an integral that does not act;
//   - the reference window (BadReference): every row eq. 12 produces, whatever its weights, law, ts and N,
//     tracks a window that continues the current state with U = 0, exactly (that prediction costs 0),
//     so its gains satisfy two identities, checked to kGainReferenceTolerance of their terms' sum:
//       a constant window s_r = s, v_r = 0 (and p = 0, z = 0):   Σ_i Kr[2i] = −Kx[0];
//       a ramp s_r(k+i) = s + i·ts·v, v_r = v (p = v, z = 0):      ts·Σ_i i·Kr[2i] + Σ_i Kr[2i+1] = −(Kx[1] + Kc).
//     Together with the stable loop and finite gains this is the bounded response to the reference
//     window: a bounded window gives a bounded command, and a window at rest or at constant velocity
//     leaves no steady-state error on the model.
// A sign-flipped Kx puts a real pole above 1 (det(I − M) changes sign with Kx[0]); a row scaled as a
// whole by a factor < 0 likewise, by a large one (×2 on the firmware's x row) pushes poles out of the
// circle; a Kr that does not belong to its Kx (flipped, scaled, shifted, another table's) fails an
// identity.
//
// Why the target does not recompute the rows from the stored weights: that needs eq. 7–12 in double (an
// N × N Cholesky solve, N ≤ 32, on weights spanning 1e-4..1e13) that float does not reproduce, nor is
// it needed for safety: a row that passes the checks above is a stabilising controller of the axis's
// model with no steady-state error, whatever weights it came from. Whether it is the optimum for the
// stored weights (and so the tuned controller) is checked on the host, in double, before a table is
// written or loaded (gain_rows_mismatch in tools/gaingen/gain_table_io.hpp); the CRC then says the
// firmware has those bytes.
//
// The margin: the nominal loop's poles are compared with 1 − ts/T, T = kGainSlowestTimeConstant, so the
// bound is the same in seconds at every period (a remade table keeps its meaning). Measured
// (spectral radius ρ, slowest time constant −ts/ln ρ): the firmware's table (4 ms, offset-free) 0.730
// (12.7 ms) on x, y, z and 0.836 (22.4 ms) on roll, pitch, yaw; the paper's (0.1 s) 0.979 (4.7 s) and
// 0.989 (8.9 s). The slowest table the tests tune is the paper's law at 4 ms on the firmware scenario:
// ρ = 0.99998, 172 s. A loop slower than an hour is not position control (a disturbance drifts it away
// for good), and one on or outside the unit circle is no controller; the check is exact enough for that:
// it is done on the shifted polynomial det((z − 1)I − (M − I)) so the poles near 1 that slow rows give
// keep their digits in float.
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
/// Every pole of an axis's design loop lies inside 1 − ts/kGainSlowestTimeConstant (s): its slowest mode
/// decays at least by e in this time.
constexpr float kGainSlowestTimeConstant = 3600.0f;
/// The reference identities hold to this share of the sum of their terms' magnitudes (float rounding of
/// the stored rows: below 1e-7).
constexpr float kGainReferenceTolerance = 1e-4f;

struct AxisGains {
  float ts = 0;                       ///< control period the rows were computed for, s
  float p[2] = {}, q[2] = {}, r = 0;  ///< MPC weights (terminal, stage, input)
  float i = 0;                        ///< weight on the integral of the error (offset-free law; 0: paper)
  float tau = 0;                      ///< the drives' velocity-loop lag in the model, s (offset-free law; 0: paper)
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
  BadReserved,        ///< a reserved field is not 0
  UnusedGain,         ///< a gain past 2(N+1) is not 0
  BadWeight,          ///< P1, P2, Q1, Q2 or R not positive
  UnstableLoop,  ///< the design model's closed loop under the rows has a pole outside 1 − ts/kGainSlowestTimeConstant
  BadIntegral,   ///< offset-free: Ki > 0, the integral of the error drives the axis away from the target
  BadReference,  ///< Kr disagrees with Kx and Kc: a window at rest or at constant velocity would leave an error
};

const char* to_string(GainTableError e);

/// The axis names of a table's records, 0..5: "x", "y", "z", "roll", "pitch", "yaw"; "table" otherwise.
const char* gain_axis_name(int axis);

/// CRC-32 (IEEE 802.3: reflected polynomial 0xEDB88320, initial and final 0xFFFFFFFF).
uint32_t crc32(const uint8_t* data, size_t size);

/// Validates and decodes a serialised table (the checks above). On error *out is left untouched and, when
/// `axis` is given, *axis says where: the refused axis record 0..5 (x, y, z, roll, pitch, yaw), or −1 when
/// the error is the table's own (size, header, CRC, the header's reserved field); −1 on success.
GainTableError parse_gain_table(const uint8_t* data, size_t size, GainTable* out, int* axis = nullptr);

/// The checks of one decoded axis record (everything above after the CRC but its reserved byte), in the
/// order listed; None when it may run.
GainTableError check_axis_gains(const AxisGains& a);

/// Whether every pole of the axis's design loop (above: the paper's A + B·Kx, the offset-free lagged model
/// with Kx and Kc, without z) lies strictly inside the circle of radius 1 − margin, 0 ≤ margin < 1. False
/// for an unknown law or gains that overflow float. check_axis_gains uses margin = ts/kGainSlowestTimeConstant.
bool design_loop_poles_within(const AxisGains& a, float margin);

/// Writes the table into out (kGainTableBytes), computing the CRC. Returns the
/// number of bytes written, 0 if capacity is too small.
size_t serialize_gain_table(const GainTable& table, uint8_t* out, size_t capacity);

}  // namespace sixdof
