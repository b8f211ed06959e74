#include "tools/gaingen/mpc_gains.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <stdexcept>

#include "platform/axis_model.hpp"

namespace sixdof {

double decay(double ts, double tau) { return tau > 0 ? std::exp(-ts / tau) : 0.0; }

namespace {

/// The offset-free rows. Their model is the axis as the drives make it move: the velocity set-point of
/// eq. 15, p(k+1) = Vr(k) = p(k) + U(k)·ts/2, reaches the drive one period later (CiA 402 cyclic
/// synchronous: the set-point sent after SYNC k acts from SYNC k + 1), whose velocity loop follows it with
/// the lag τ; with a = e^(−ts/τ), over one period
///   s(k+1) = s + τ(1−a)·v + (ts − τ(1−a))·p,   v(k+1) = a·v + (1−a)·p,
/// and z(k+1) = z + ts·(s − s_r(k)) integrates the error. The state is ξ = [s v p z] (p: the set-point
/// acting this period, which the controller knows). The predicted tracking terms
/// E = [ŝ_i − s_r, v̂_i − v_r, ẑ_i] (i = 0..N) are affine in ξ, the moves Û and the window Yr,
/// E = Mx·ξ + Mu·Û + Mr·Yr; the columns of the three maps are the predictions of unit inputs, and
/// Û = −(MuᵀWMu + R·I)⁻¹MuᵀW(Mx·ξ + Mr·Yr), W = diag(Q, I, …, Q, I, P, I) (no I on ẑ_0, which no move
/// changes).
MpcGains offset_free_gains(double ts, const MpcWeights& w) {
  const int n = w.horizon;
  const int terms = 3 * (n + 1), refs = 2 * (n + 1);
  const double a = decay(ts, w.tau);
  const double lag = w.tau * (1 - a);  // s gained per unit of v over one period
  using Vector4 = Eigen::Matrix<double, 4, 1>;
  auto predict = [&](const Vector4& xi, const Eigen::VectorXd& u, const Eigen::VectorXd& yr) {
    Eigen::VectorXd e(terms);
    double s = xi(0), v = xi(1), p = xi(2), z = xi(3);
    for (int i = 0; i <= n; ++i) {
      e(3 * i) = s - yr(2 * i);
      e(3 * i + 1) = v - yr(2 * i + 1);
      e(3 * i + 2) = z;
      if (i == n) break;
      z += ts * (s - yr(2 * i));
      const double s_next = s + lag * v + (ts - lag) * p;
      v = a * v + (1 - a) * p;
      s = s_next;
      p += ts / 2 * u(i);
    }
    return e;
  };
  Eigen::MatrixXd mx(terms, 4), mu(terms, n), mr(terms, refs);
  const Eigen::VectorXd zero_u = Eigen::VectorXd::Zero(n), zero_r = Eigen::VectorXd::Zero(refs);
  for (int c = 0; c < 4; ++c) mx.col(c) = predict(Vector4::Unit(c), zero_u, zero_r);
  for (int c = 0; c < n; ++c) mu.col(c) = predict(Vector4::Zero(), Eigen::VectorXd::Unit(n, c), zero_r);
  for (int c = 0; c < refs; ++c) mr.col(c) = predict(Vector4::Zero(), zero_u, Eigen::VectorXd::Unit(refs, c));
  Eigen::VectorXd weight(terms);
  for (int i = 0; i <= n; ++i) {
    const bool last = i == n;
    weight.segment<3>(3 * i) << (last ? w.p[0] : w.q[0]), (last ? w.p[1] : w.q[1]), (i == 0 ? 0.0 : w.i);
  }
  const Eigen::MatrixXd muw = mu.transpose() * weight.asDiagonal();
  const Eigen::MatrixXd h = muw * mu + w.r * Eigen::MatrixXd::Identity(n, n);
  const Eigen::LLT<Eigen::MatrixXd> llt(h);
  if (llt.info() != Eigen::Success) throw std::invalid_argument("MuᵀWMu + R̄ is not positive definite");
  const Eigen::RowVectorXd first = -llt.solve(muw).row(0);  // Û's first move per unit of Mx·ξ + Mr·Yr
  const Eigen::RowVector4d kxi = first * mx;
  const Eigen::RowVectorXd kr = first * mr;
  MpcGains g;
  g.kx[0] = kxi(0);
  g.kx[1] = kxi(1);
  g.kc = kxi(2);
  g.ki = kxi(3);
  g.kr.assign(kr.data(), kr.data() + refs);
  return g;
}

}  // namespace

MpcGains compute_mpc_gains(double ts, const MpcWeights& w) {
  const int n = w.horizon;
  if (!(ts > 0) || !std::isfinite(ts)) throw std::invalid_argument("ts must be positive");
  if (n < 1) throw std::invalid_argument("horizon must be at least 1");
  for (double v : {w.p[0], w.p[1], w.q[0], w.q[1]}) {
    if (!(v >= 0) || !std::isfinite(v)) throw std::invalid_argument("P and Q must be finite and non-negative");
  }
  if (!(w.r > 0) || !std::isfinite(w.r)) throw std::invalid_argument("R must be finite and positive");
  if (!axis_controllable(ts)) throw std::invalid_argument("the axis model is not controllable at this ts");
  if (w.law == MpcLaw::OffsetFree) {
    if (!(w.i > 0) || !std::isfinite(w.i)) throw std::invalid_argument("I must be finite and positive");
    if (!(w.tau >= 0) || !std::isfinite(w.tau)) throw std::invalid_argument("tau must be finite and not negative");
    if (n < 2) throw std::invalid_argument("the offset-free law needs N >= 2 (its first move acts a period later)");
    return offset_free_gains(ts, w);
  }
  if (w.i != 0 || w.tau != 0)
    throw std::invalid_argument("the paper's law has no integral state or servo lag: I and tau must be 0");

  const Eigen::Matrix2d a = axis_model_a(ts);
  const Eigen::Vector2d b = axis_model_b(ts);
  const int rows = 2 * (n + 1);
  // Ā = [I; A; …; A^N],  B̄: block row i holds A^(i−1−j)·B in column j < i.
  Eigen::MatrixXd abar(rows, 2), bbar = Eigen::MatrixXd::Zero(rows, n);
  Eigen::Matrix2d power = Eigen::Matrix2d::Identity();
  for (int i = 0; i <= n; ++i) {
    abar.block<2, 2>(2 * i, 0) = power;
    power = a * power;
  }
  for (int i = 1; i <= n; ++i) {
    Eigen::Vector2d col = b;  // A^0·B for j = i−1
    for (int j = i - 1; j >= 0; --j) {
      bbar.block<2, 1>(2 * i, j) = col;
      col = a * col;
    }
  }
  // Q̄ = diag(Q, …, Q, P): N blocks of Q for i = 0..N−1, then P;  R̄ = R·I.
  Eigen::VectorXd qbar(rows);
  for (int i = 0; i < n; ++i) qbar.segment<2>(2 * i) << w.q[0], w.q[1];
  qbar.segment<2>(2 * n) << w.p[0], w.p[1];
  const Eigen::MatrixXd bq = bbar.transpose() * qbar.asDiagonal();
  const Eigen::MatrixXd h = bq * bbar + w.r * Eigen::MatrixXd::Identity(n, n);
  const Eigen::LLT<Eigen::MatrixXd> llt(h);
  if (llt.info() != Eigen::Success) throw std::invalid_argument("B̄ᵀQ̄B̄ + R̄ is not positive definite");
  const Eigen::MatrixXd k = llt.solve(bq);  // N × 2(N+1); only the first move is applied
  const Eigen::RowVectorXd first = k.row(0);
  const Eigen::RowVector2d kx = -first * abar;
  MpcGains g;
  g.kx[0] = kx(0);
  g.kx[1] = kx(1);
  g.kr.assign(first.data(), first.data() + rows);
  return g;
}

}  // namespace sixdof
