// The MPC gain rows in double precision on the host (DESIGN §5, the paper's
// eq. 7–12): the first row of the unconstrained finite-horizon optimum, for the
// paper's model X = [s v] or the offset-free one X = [s v z] (platform/mpc.hpp).
#pragma once

#include <vector>

#include "platform/mpc.hpp"

namespace sixdof {

struct MpcWeights {
  double p[2] = {1, 1};  ///< terminal weight diag(P1, P2) on [s v]
  double q[2] = {1, 1};  ///< stage weight diag(Q1, Q2)
  double r = 1;          ///< input weight on U = a
  int horizon = 3;       ///< N
  MpcLaw law = MpcLaw::Paper;
  double i = 0;    ///< offset-free: weight I on z², the integral of the error, at every predicted step 1..N
  double tau = 0;  ///< offset-free: the drives' velocity-loop lag τ the model has, s (0: none)
};

struct MpcGains {
  double kx[2] = {0, 0};
  double kc = 0;  ///< on the set-point acting this period p (offset-free law; 0 for the paper's)
  double ki = 0;  ///< on z, the integral of the error (offset-free law; 0 for the paper's)
  std::vector<double> kr;  ///< 2(N+1) values, on Yr = [s_r(k) v_r(k) … s_r(k+N) v_r(k+N)]
};

/// u(k) = Kx·X + Kr·Yr minimising Σ_{i<N} (X̂_i−Yr_i)ᵀQ(X̂_i−Yr_i) + (X̂_N−Yr_N)ᵀP(X̂_N−Yr_N) + Σ Uᵀ R U;
/// for the offset-free law u(k) = Kx·X + Kc·p + Ki·z + Kr·Yr minimising the same plus Σ_{i=1..N} I·ẑ_i²
/// on the lagged model with the integral of the error (mpc_gains.cpp). Throws std::invalid_argument for ts ≤ 0, N < 1 (N < 2 for the offset-free law: its
/// first move acts a period later) or weights that make the problem ill-posed.
MpcGains compute_mpc_gains(double ts, const MpcWeights& w);

/// e^(−ts/τ), 0 for τ = 0: the share of the velocity a first-order loop keeps over one period.
double decay(double ts, double tau);

}  // namespace sixdof
