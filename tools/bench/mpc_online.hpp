// The MPC step solved online, for the benchmark only: per axis and per step, build
// Ā, B̄, Q̄ (DESIGN §5, as tools/gaingen/mpc_gains.cpp does in double), form
// H = B̄ᵀQ̄B̄ + R̄ and g = B̄ᵀQ̄(Yr − Ā·X), factorise H = L·Lᵀ (Cholesky), solve
// H·Û = g and apply Û(0). Templated on the scalar so the benchmark runs it in float
// (the firmware's scalar), in double, and with an operation-counting scalar that
// checks the analytic count below. Fixed-capacity storage, no heap.
//
// The implementation uses the problem's known structure, so the comparison with the
// gain rows is not against a straw man: Q̄ is a diagonal (a vector), B̄ is block lower
// triangular with a zero first block row and Toeplitz blocks A^(i−1−j)·B (only the N
// distinct blocks are computed; known zeros are never multiplied), H is symmetric
// (only its lower triangle is formed) and is factorised in place.
#pragma once

#include <cmath>

#include "platform/mpc.hpp"

namespace sixdof::bench {

template <class S>
struct OnlineScratch {
  S apow[kMpcMaxHorizon + 1][4];             ///< Ā: block i = A^i, row-major 2×2
  S bvec[kMpcMaxHorizon][2];                 ///< A^m·B, m = 0..N−1
  S bbar[kMpcMaxReference][kMpcMaxHorizon];  ///< B̄, 2(N+1) × N
  S qbar[kMpcMaxReference];                  ///< diag(Q̄)
  S bq[kMpcMaxReference][kMpcMaxHorizon];    ///< Q̄·B̄ (its non-zero part)
  S h[kMpcMaxHorizon][kMpcMaxHorizon];       ///< H (lower triangle), then L
  S e[kMpcMaxReference];                     ///< Yr − Ā·X
  S g[kMpcMaxHorizon];                       ///< B̄ᵀQ̄(Yr − Ā·X)
  S y[kMpcMaxHorizon];                       ///< L⁻¹·g, then Û = L⁻ᵀ·y
};

/// Per-axis weights in the scalar of the solve.
template <class S>
struct OnlineWeights {
  S ts, p[2], q[2], r;
  int horizon;
};

/// Û(0) of the unconstrained problem for state (s, v) and reference window yr (2(N+1) values).
/// Returns NaN if H is not positive definite in S.
template <class S>
S online_mpc_acceleration(const OnlineWeights<S>& w, S s, S v, const S* yr, OnlineScratch<S>& m) {
  using std::sqrt;
  const int n = w.horizon;
  const int rows = 2 * (n + 1);
  const S a[4] = {S(1), w.ts, S(0), S(1)};
  const S b[2] = {w.ts * w.ts * S(0.5), w.ts};  // 2
  // Ā: A^0 = I, A^i = A·A^(i−1).                                    12N (8 mul + 4 add per 2×2 product)
  m.apow[0][0] = S(1), m.apow[0][1] = S(0), m.apow[0][2] = S(0), m.apow[0][3] = S(1);
  for (int i = 1; i <= n; ++i) {
    const S* p = m.apow[i - 1];
    S* o = m.apow[i];
    o[0] = a[0] * p[0] + a[1] * p[2];
    o[1] = a[0] * p[1] + a[1] * p[3];
    o[2] = a[2] * p[0] + a[3] * p[2];
    o[3] = a[2] * p[1] + a[3] * p[3];
  }
  // The N distinct blocks of B̄: A^m·B.                               6N
  for (int k = 0; k < n; ++k) {
    m.bvec[k][0] = m.apow[k][0] * b[0] + m.apow[k][1] * b[1];
    m.bvec[k][1] = m.apow[k][2] * b[0] + m.apow[k][3] * b[1];
  }
  // B̄ (block (i, j) = A^(i−1−j)·B for j < i, else 0) and Q̄ = diag(Q…Q P): copies only.
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j < n; ++j) {
      const bool nz = j < i;
      m.bbar[2 * i][j] = nz ? m.bvec[i - 1 - j][0] : S(0);
      m.bbar[2 * i + 1][j] = nz ? m.bvec[i - 1 - j][1] : S(0);
    }
    m.qbar[2 * i] = i < n ? w.q[0] : w.p[0];
    m.qbar[2 * i + 1] = i < n ? w.q[1] : w.p[1];
  }
  // Q̄·B̄ on the non-zero rows of each column j (rows 2(j+1)…2N+1).   Σ_j 2(N−j) = N(N+1)
  for (int j = 0; j < n; ++j) {
    for (int r = 2 * (j + 1); r < rows; ++r) m.bq[r][j] = m.qbar[r] * m.bbar[r][j];
  }
  // H = B̄ᵀ(Q̄B̄) + R̄, lower triangle k ≥ j: 2(N−k) products, 2(N−k)−1 adds, + R on the diagonal.
  //   Σ_{k<N} (k+1)(4(N−k)−1) + N = N(N+1)(4N+5)/6 + N
  for (int k = 0; k < n; ++k) {
    for (int j = 0; j <= k; ++j) {
      const int r0 = 2 * (k + 1);
      S acc = m.bbar[r0][j] * m.bq[r0][k];
      for (int r = r0 + 1; r < rows; ++r) acc += m.bbar[r][j] * m.bq[r][k];
      if (j == k) acc += w.r;
      m.h[k][j] = acc;
    }
  }
  // e = Yr − Ā·X.                                                      6(N+1) + 2(N+1)
  for (int i = 0; i <= n; ++i) {
    const S* p = m.apow[i];
    m.e[2 * i] = yr[2 * i] - (p[0] * s + p[1] * v);
    m.e[2 * i + 1] = yr[2 * i + 1] - (p[2] * s + p[3] * v);
  }
  // g = (Q̄B̄)ᵀ·e on the non-zero rows.                                Σ_j (4(N−j)−1) = 2N² + N
  for (int j = 0; j < n; ++j) {
    const int r0 = 2 * (j + 1);
    S acc = m.bq[r0][j] * m.e[r0];
    for (int r = r0 + 1; r < rows; ++r) acc += m.bq[r][j] * m.e[r];
    m.g[j] = acc;
  }
  // Cholesky H = L·Lᵀ in place (column j: 2j + 1 for the diagonal with its sqrt, 2j + 1 for
  // each of the N−1−j entries below with its division).             Σ_j (N−j)(2j+1) = N(N+1)(2N+1)/6
  for (int j = 0; j < n; ++j) {
    S d = m.h[j][j];
    for (int k = 0; k < j; ++k) d -= m.h[j][k] * m.h[j][k];
    if (!(d > S(0))) return S(NAN);
    const S l = sqrt(d);
    m.h[j][j] = l;
    for (int i = j + 1; i < n; ++i) {
      S acc = m.h[i][j];
      for (int k = 0; k < j; ++k) acc -= m.h[i][k] * m.h[j][k];
      m.h[i][j] = acc / l;
    }
  }
  // L·y = g, then Lᵀ·Û = y (Û(0) needs the whole back substitution).   N² + N²
  for (int i = 0; i < n; ++i) {
    S acc = m.g[i];
    for (int k = 0; k < i; ++k) acc -= m.h[i][k] * m.y[k];
    m.y[i] = acc / m.h[i][i];
  }
  for (int i = n - 1; i >= 0; --i) {
    S acc = m.y[i];
    for (int k = i + 1; k < n; ++k) acc -= m.h[k][i] * m.y[k];
    m.y[i] = acc / m.h[i][i];
  }
  return m.y[0];
}

/// Floating-point operations of online_mpc_acceleration for horizon N, one axis (a multiply,
/// add, subtract, divide or square root counts 1; copies, compares and index arithmetic 0):
///   2 + 12N + 6N + N(N+1) + [N(N+1)(4N+5)/6 + N] + 8(N+1) + (2N² + N) + N(N+1)(2N+1)/6 + 2N²
/// = N³ + 7N² + 30N + 10  (the two sixths add up to N(N+1)²; each is an integer).
constexpr long online_flops(long n) {
  return 2 + 12 * n + 6 * n + n * (n + 1) + (n * (n + 1) * (4 * n + 5) / 6 + n) + 8 * (n + 1) + (2 * n * n + n) +
         n * (n + 1) * (2 * n + 1) / 6 + 2 * n * n;
}
static_assert(online_flops(1) == 48 && online_flops(3) == 190 && online_flops(32) == 32768 + 7 * 1024 + 960 + 10);

/// Floating-point operations of mpc_acceleration (platform/mpc.hpp) for horizon N, one axis:
/// Kx·X is 2 products and 1 add, the offset-free law's Kc·u(k−1) + Ki·∫e 2 products and 2 adds, Kr·Yr
/// 2(N+1) products and 2(N+1) adds: 4N + 11.
constexpr long gain_row_flops(long n) { return 4 * n + 11; }

}  // namespace sixdof::bench
