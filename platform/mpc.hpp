// Model predictive control of one axis with a precomputed gain row (DESIGN §5):
//   paper:        u(k) = Kx·X(k) + Kr·Yr,   Yr = [s_r(k) v_r(k) … s_r(k+N) v_r(k+N)]ᵀ,
//                 X = [s v], the double integrator of eq. 1–2
//   offset-free:  u(k) = Kx·X(k) + Kc·p(k) + Ki·z(k) + Kr·Yr,
//                 p(k) = Vr(k−1) the set-point acting this period, z the integral of the position error,
//                 on the model of the axis the drives make (the set-point one period late, the velocity
//                 loop's lag τ) augmented with z(k+1) = z(k) + ts·(s(k) − s_r(k)).
// Integral action in the model makes the law offset-free (a constant disturbance — friction, a load —
// leaves no error at rest: z settles where its gain balances it). The rows come from the host
// (sixdof-gaingen, eq. 7–12 in double, the augmented model likewise); here the controller only evaluates
// dot products: 4 + 2(N+1) multiply-adds.
#pragma once

#include <cstdint>

#include "platform/types.hpp"

namespace sixdof {

/// Largest prediction horizon the firmware carries gain rows for.
constexpr int kMpcMaxHorizon = 32;
constexpr int kMpcMaxReference = 2 * (kMpcMaxHorizon + 1);

/// Which law a gain row was computed for (the rows only make sense with the law they come from).
enum class MpcLaw : uint8_t {
  Paper = 0,       ///< the paper's eq. 12 on X = [s v]
  OffsetFree = 1,  ///< eq. 12 on the lagged model X = [s v p] with the integral of the error z
};

inline const char* to_string(MpcLaw l) { return l == MpcLaw::Paper ? "paper" : "offset_free"; }

template <class S>
struct MpcGainRow {
  MpcLaw law = MpcLaw::Paper;
  int horizon = 0;              ///< N, 1 ≤ N ≤ kMpcMaxHorizon
  S kx[2] = {};                 ///< on X = [s v]
  S kc = S(0);                  ///< on p, the set-point acting this period; 0 under the paper's law
  S ki = S(0);                  ///< on z, the integral of s − s_r (m·s or rad·s); 0 under the paper's law
  S kr[kMpcMaxReference] = {};  ///< on Yr, 2(N+1) used
};

/// The unconstrained MPC acceleration for state (s, v), the set-point acting this period p and the
/// integral of the error z (both ignored by the paper's rows: their Kc and Ki are 0) and reference
/// window yr (2(N+1) values, as Trajectory::reference_window fills them). Limits are applied afterwards
/// by the velocity command (velocity_command.hpp).
template <class S>
S mpc_acceleration(const MpcGainRow<S>& row, S position, S velocity, const S* yr, S previous_command = S(0),
                   S integral = S(0)) {
  S u = row.kx[0] * position + row.kx[1] * velocity + row.kc * previous_command + row.ki * integral;
  const int n = 2 * (row.horizon + 1);
  for (int i = 0; i < n; ++i) u += row.kr[i] * yr[i];
  return u;
}

}  // namespace sixdof
