// 32-bit saturating fixed-point scalar for the FPU-free path of the platform core.
//
// Fixed<F> stores a value v as the int32_t raw = round(v * 2^F): 1 sign bit, 31-F integer bits,
// F fraction bits. The default Q7_24 = Fixed<24> has LSB 2^-24 ≈ 5.96e-8 and range
// [-128, 128 - 2^-24].
//
// - Every operation saturates to [min, max] instead of wrapping, and saturation raises a sticky
//   overflow flag (fixed_overflow(), below), like an FPU's status flags.
// - Rounding is to nearest, ties away from zero, everywhere (conversions, *, /, sqrt), so
//   (-a)*b == -(a*b) exactly.
// - Intermediates are 64-bit; no operation relies on signed overflow or on shifting negative values.
// - sqrt, sin, cos and atan2 use integer arithmetic only (no float/double at run time). They are
//   hidden friends, found by ADL only (`using std::sqrt; sqrt(x);`), so they never hide std::sin
//   etc. for doubles inside namespace sixdof. Measured accuracy (tests/unit/test_fixed.cpp),
//   against the exact value of the argument, Q7_24:
//     sqrt            correctly rounded, ≤ 0.5 LSB, over the whole range;
//     sin, cos        ≤ 0.52 LSB (≈ 3.1e-8) over [-4π, 4π] and over the whole range;
//     atan2           ≤ 0.52 LSB over all four quadrants, from tiny to full-range arguments.
//   (The internal work is in Q1.31 / Q32, so formats with F close to 30 see up to ~1.6 LSB.)
// - Conversions from int, float and double are explicit, so generic code writes S(0.5), S(2) and
//   static_cast<double>(x) for S in {double, float, Fixed}.
// - An Eigen::NumTraits specialization at the end makes fixed-size Eigen matrices of Fixed work.
//   Mind the range: squaredNorm(), norm() and isApprox() square the entries, so in Q7.24 they
//   saturate (and flag) once the squared norm reaches 128, i.e. a norm of about 11.3.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <type_traits>

#include <Eigen/Core>

namespace sixdof {

namespace detail {
/// The sticky overflow flag shared by every Fixed<F>. One global: NOT thread- or ISR-safe.
inline bool g_fixed_overflow = false;  // NOLINT(cppcoreguidelines-avoid-non-const-global-variables): like errno
}  // namespace detail

/// True if any Fixed operation saturated (or got NaN / divided by zero) since the last clear.
/// The flag is global and not thread-safe: check it once per computation (e.g. per control
/// cycle) in the one context that does fixed-point math, then clear it.
inline bool fixed_overflow() noexcept { return detail::g_fixed_overflow; }
inline void clear_fixed_overflow() noexcept { detail::g_fixed_overflow = false; }

namespace detail {

constexpr int32_t kRawMax = INT32_MAX;
constexpr int32_t kRawMin = INT32_MIN;

/// Clamps a 64-bit raw value to int32, raising the flag when it had to.
constexpr int32_t saturate(int64_t v) noexcept {
  if (v > kRawMax) {
    g_fixed_overflow = true;
    return kRawMax;
  }
  if (v < kRawMin) {
    g_fixed_overflow = true;
    return kRawMin;
  }
  return static_cast<int32_t>(v);
}

constexpr uint64_t magnitude(int64_t v) noexcept {
  return v < 0 ? uint64_t{0} - static_cast<uint64_t>(v) : static_cast<uint64_t>(v);
}

/// v / 2^s rounded to nearest, ties away from zero (s >= 1). Works on the magnitude, so it never
/// shifts a negative value.
constexpr int64_t shr_round(int64_t v, int s) noexcept {
  const uint64_t m = (magnitude(v) + (uint64_t{1} << (s - 1))) >> s;
  return v < 0 ? -static_cast<int64_t>(m) : static_cast<int64_t>(m);
}

/// floor(v / 2^s), i.e. an arithmetic right shift, spelled without shifting a negative value.
constexpr int64_t shr_floor(int64_t v, int s) noexcept { return v >= 0 ? v >> s : ~(~v >> s); }

/// Raw quotient a/b of two Fixed<F> raws, rounded; b == 0 gives the signed extreme (0/0 → 0).
constexpr int32_t div_raw(int32_t a, int32_t b, int frac_bits) noexcept {
  if (b == 0) {
    g_fixed_overflow = true;
    return a > 0 ? kRawMax : (a < 0 ? kRawMin : 0);
  }
  const uint64_t ub = magnitude(b);
  const uint64_t q = ((magnitude(a) << frac_bits) + ub / 2) / ub;  // < 2^62: no overflow
  return saturate((a < 0) != (b < 0) ? -static_cast<int64_t>(q) : static_cast<int64_t>(q));
}

/// round(sqrt(n)) for n < 2^62, bit by bit (never a tie: (r + 1/2)^2 is not an integer).
constexpr uint32_t isqrt_round(uint64_t n) noexcept {
  uint64_t rem = n, root = 0, bit = uint64_t{1} << 62;
  while (bit > rem) bit >>= 2;
  while (bit != 0) {
    if (rem >= root + bit) {
      rem -= root + bit;
      root = (root >> 1) + bit;
    } else {
      root >>= 1;
    }
    bit >>= 2;
  }
  if (rem > root) ++root;  // rem = n - root^2 > root  <=>  n > (root + 1/2)^2
  return static_cast<uint32_t>(root);
}

// ---- sin / cos: reduce to a 32-bit phase (2^-32 turn ≈ 1.5e-9 rad), fold to [0, π/4],
// ---- evaluate Taylor polynomials in unsigned Q1.31 (LSB 2^-31 ≈ 4.7e-10).
constexpr uint32_t kOneQ31 = uint32_t{1} << 31;
constexpr uint32_t kQuarterTurn = uint32_t{1} << 30;     // in 2^-32 turn
constexpr uint64_t kInvTwoPiQ64 = 2935890503282001226u;  // round(2^64 / 2π)
constexpr int64_t kHalfPiQ32 = 6746518852;               // round(π/2 * 2^32)

constexpr uint32_t mul_q31(uint32_t a, uint32_t b) noexcept {  // a, b <= 1.0
  return static_cast<uint32_t>((uint64_t{a} * b + (uint64_t{1} << 30)) >> 31);
}

/// 1 - z*t/k in Q31, for z*t/k <= 1: one step of the nested Taylor form.
constexpr uint32_t one_minus(uint32_t z, uint32_t t, uint32_t k) noexcept {
  return kOneQ31 - (mul_q31(z, t) + k / 2) / k;
}

/// sin(u), 0 <= u <= π/4, Q31. u(1 - u²/6(1 - u²/20(1 - u²/42(1 - u²/72(1 - u²/110))))):
/// terms to u^11/11!, truncation error < u^13/13! ≈ 7e-12.
constexpr uint32_t sin_q31(uint32_t u) noexcept {
  const uint32_t z = mul_q31(u, u);
  uint32_t t = kOneQ31;
  for (uint32_t k : {110u, 72u, 42u, 20u, 6u}) t = one_minus(z, t, k);
  return mul_q31(u, t);
}

/// cos(u), 0 <= u <= π/4, Q31. Terms to u^10/10!, truncation error < u^12/12! ≈ 1.2e-10.
constexpr uint32_t cos_q31(uint32_t u) noexcept {
  const uint32_t z = mul_q31(u, u);
  uint32_t t = kOneQ31;
  for (uint32_t k : {90u, 56u, 30u, 12u, 2u}) t = one_minus(z, t, k);
  return t;
}

/// The angle raw * 2^-frac_bits rad as a phase in units of 2^-32 turn, modulo one turn.
/// |raw| * round(2^64/2π) is a 95-bit product, formed from two 32x64 halves; the constant's
/// error contributes < 2^-57 turn even at |raw| = 2^31.
constexpr uint32_t phase_q32(int32_t raw, int frac_bits) noexcept {
  const uint64_t a = magnitude(raw);  // <= 2^31
  const uint64_t lo = a * (kInvTwoPiQ64 & 0xFFFFFFFFu);
  const uint64_t hi = a * (kInvTwoPiQ64 >> 32);
  const uint64_t p = hi + (lo >> 32);  // = floor(a * kInvTwoPiQ64 / 2^32) < 2^63
  // Round to the nearest 2^-32 turn and keep the fraction of a turn.
  const uint32_t ph = static_cast<uint32_t>((p + (uint64_t{1} << (frac_bits - 1))) >> frac_bits);
  return raw < 0 ? 0u - ph : ph;
}

/// sin(2π * ph / 2^32) in Q31, signed (1.0 = 2^31 needs the 64-bit result).
constexpr int64_t sin_phase_q31(uint32_t ph) noexcept {
  const uint32_t quadrant = ph >> 30;
  uint32_t t = ph & (kQuarterTurn - 1);  // angle inside the quadrant
  bool use_sin = (quadrant & 1u) == 0;
  if (t > kQuarterTurn / 2) {  // past π/4: sin θ = cos(π/2 - θ)
    t = kQuarterTurn - t;
    use_sin = !use_sin;
  }
  // u = t * 2π/2^32 rad, in Q31: t * (π/2 in Q32) / 2^31, with t <= 2^29.
  const uint32_t u = static_cast<uint32_t>((uint64_t{t} * kHalfPiQ32 + (uint64_t{1} << 30)) >> 31);
  const int64_t v = use_sin ? sin_q31(u) : cos_q31(u);
  return quadrant >= 2 ? -v : v;
}

/// round(atan(2^-i) * 2^32) for i = 0..10; beyond that it is exactly 2^(32-i).
inline constexpr int64_t kAtanQ32[11] = {3373259426, 1991351318, 1052175346, 534100635, 268086748, 134174063,
                                         67103403,   33553749,   16777131,   8388597,   4194303};

/// atan2(y, x) in Q32 radians, [-π, π], by CORDIC vectoring in 64-bit integers.
constexpr int64_t atan2_q32(int32_t y_raw, int32_t x_raw) noexcept {
  if (x_raw == 0 && y_raw == 0) return 0;
  int64_t x = x_raw, y = y_raw;
  // Scale so max(|x|, |y|) is in [2^40, 2^41): full precision, and the CORDIC growth
  // (x 1.65, plus √2 for the vector length) stays below 2^43.
  const uint64_t m = magnitude(x) > magnitude(y) ? magnitude(x) : magnitude(y);
  int shift = 0;
  while ((m << shift) < (uint64_t{1} << 40)) ++shift;
  x *= int64_t{1} << shift;
  y *= int64_t{1} << shift;
  int64_t z = 0;
  if (x < 0) {  // rotate by -+90° into the right half-plane
    const int64_t x0 = x;
    if (y >= 0) {
      x = y, y = -x0, z = kHalfPiQ32;
    } else {
      x = -y, y = x0, z = -kHalfPiQ32;
    }
  }
  for (int i = 0; i < 32; ++i) {  // residual angle after the loop < atan(2^-31) ≈ 4.7e-10
    const int64_t dx = shr_floor(y, i), dy = shr_floor(x, i);
    const int64_t a = i <= 10 ? kAtanQ32[i] : int64_t{1} << (32 - i);
    if (y > 0) {
      x += dx, y -= dy, z += a;
    } else {
      x -= dx, y += dy, z -= a;
    }
  }
  return z;
}

}  // namespace detail

template <int FracBits>
class Fixed {
  static_assert(FracBits >= 1 && FracBits <= 30, "Fixed<F>: 1 <= F <= 30 (1.0 must fit)");

 public:
  static constexpr int kFracBits = FracBits;
  static constexpr int32_t kOneRaw = int32_t{1} << FracBits;  // raw value of 1.0

  constexpr Fixed() noexcept = default;  // zero

  /// From any integer type; saturates (and flags) outside [-2^(31-F), 2^(31-F) - 1].
  template <class I, std::enable_if_t<std::is_integral_v<I>, int> = 0>
  explicit constexpr Fixed(I v) noexcept : raw_(from_integer(v)) {}
  /// Round to nearest (ties away from zero); saturates and flags out of range; NaN → 0, flagged.
  explicit constexpr Fixed(float v) noexcept : raw_(from_real(v)) {}
  explicit constexpr Fixed(double v) noexcept : raw_(from_real(v)) {}

  static constexpr Fixed from_raw(int32_t raw) noexcept {
    Fixed f;
    f.raw_ = raw;
    return f;
  }
  constexpr int32_t raw() const noexcept { return raw_; }

  /// Exact (a double holds any raw value).
  constexpr double to_double() const noexcept { return static_cast<double>(raw_) * (double(1) / kOneRaw); }
  /// Correctly rounded, single-precision only (one int → float conversion, exact scaling).
  constexpr float to_float() const noexcept { return static_cast<float>(raw_) * (1.0f / kOneRaw); }
  explicit constexpr operator double() const noexcept { return to_double(); }
  explicit constexpr operator float() const noexcept { return to_float(); }

  // ---- arithmetic: saturating, rounded to nearest ----
  friend constexpr Fixed operator+(Fixed a) noexcept { return a; }
  friend constexpr Fixed operator-(Fixed a) noexcept {  // -min saturates to max
    return from_raw(detail::saturate(-int64_t{a.raw_}));
  }
  friend constexpr Fixed operator+(Fixed a, Fixed b) noexcept {
    return from_raw(detail::saturate(int64_t{a.raw_} + b.raw_));
  }
  friend constexpr Fixed operator-(Fixed a, Fixed b) noexcept {
    return from_raw(detail::saturate(int64_t{a.raw_} - b.raw_));
  }
  friend constexpr Fixed operator*(Fixed a, Fixed b) noexcept {  // |a.raw * b.raw| <= 2^62
    return from_raw(detail::saturate(detail::shr_round(int64_t{a.raw_} * b.raw_, FracBits)));
  }
  friend constexpr Fixed operator/(Fixed a, Fixed b) noexcept {  // x/0 → ±max, 0/0 → 0, flagged
    return from_raw(detail::div_raw(a.raw_, b.raw_, FracBits));
  }
  constexpr Fixed& operator+=(Fixed b) noexcept { return *this = *this + b; }
  constexpr Fixed& operator-=(Fixed b) noexcept { return *this = *this - b; }
  constexpr Fixed& operator*=(Fixed b) noexcept { return *this = *this * b; }
  constexpr Fixed& operator/=(Fixed b) noexcept { return *this = *this / b; }

  friend constexpr bool operator==(Fixed a, Fixed b) noexcept { return a.raw_ == b.raw_; }
  friend constexpr bool operator!=(Fixed a, Fixed b) noexcept { return a.raw_ != b.raw_; }
  friend constexpr bool operator<(Fixed a, Fixed b) noexcept { return a.raw_ < b.raw_; }
  friend constexpr bool operator<=(Fixed a, Fixed b) noexcept { return a.raw_ <= b.raw_; }
  friend constexpr bool operator>(Fixed a, Fixed b) noexcept { return a.raw_ > b.raw_; }
  friend constexpr bool operator>=(Fixed a, Fixed b) noexcept { return a.raw_ >= b.raw_; }

  // ---- math, found by ADL; integer-only ----
  friend constexpr Fixed abs(Fixed a) noexcept {  // abs(min) saturates to max
    return a.raw_ < 0 ? -a : a;
  }
  /// Correctly rounded; negative input → 0, flagged.
  friend constexpr Fixed sqrt(Fixed a) noexcept {
    if (a.raw_ < 0) {
      detail::g_fixed_overflow = true;
      return Fixed{};
    }
    // sqrt(raw * 2^-F) * 2^F = sqrt(raw * 2^F); raw * 2^F < 2^61.
    return from_raw(static_cast<int32_t>(detail::isqrt_round(uint64_t(a.raw_) << FracBits)));
  }
  friend constexpr Fixed sin(Fixed a) noexcept {
    return from_q31(detail::sin_phase_q31(detail::phase_q32(a.raw_, FracBits)));
  }
  friend constexpr Fixed cos(Fixed a) noexcept {  // cos x = sin(x + quarter turn)
    return from_q31(detail::sin_phase_q31(detail::phase_q32(a.raw_, FracBits) + detail::kQuarterTurn));
  }
  /// In [-π, π]; atan2(0, 0) = 0. Saturates (flagged) only for F = 30, where π does not fit.
  friend constexpr Fixed atan2(Fixed y, Fixed x) noexcept {
    return from_raw(detail::saturate(detail::shr_round(detail::atan2_q32(y.raw_, x.raw_), 32 - FracBits)));
  }

 private:
  template <class I>
  static constexpr int32_t from_integer(I v) noexcept {
    constexpr long long kMaxInt = detail::kRawMax >> FracBits;  // 127 for Q7.24
    long long w = 0;
    if constexpr (std::is_signed_v<I>) {
      w = v;
    } else {
      w = static_cast<unsigned long long>(v) > static_cast<unsigned long long>(kMaxInt) ? kMaxInt + 1
                                                                                        : static_cast<long long>(v);
    }
    // Pull far-out values in so the product below cannot overflow; saturate() still flags them.
    if (w > kMaxInt) w = kMaxInt + 1;
    if (w < -kMaxInt - 1) w = -kMaxInt - 2;
    return detail::saturate(w * kOneRaw);
  }

  template <class R>
  static constexpr int32_t from_real(R v) noexcept {
    if (v != v) {  // NaN
      detail::g_fixed_overflow = true;
      return 0;
    }
    const R scaled = v * static_cast<R>(kOneRaw);     // exact: power of two (or ±inf)
    constexpr R kFar = static_cast<R>(4294967296.0);  // 2^32, exact in float and double
    if (scaled >= kFar) return detail::saturate(int64_t{1} << 32);
    if (scaled <= -kFar) return detail::saturate(-(int64_t{1} << 32));
    int64_t t = static_cast<int64_t>(scaled);   // truncates toward zero
    const R frac = scaled - static_cast<R>(t);  // exact
    if (frac >= static_cast<R>(0.5)) ++t;
    if (frac <= static_cast<R>(-0.5)) --t;
    return detail::saturate(t);
  }

  static constexpr Fixed from_q31(int64_t v) noexcept {  // |v| <= 2^31
    return from_raw(static_cast<int32_t>(detail::shr_round(v, 31 - FracBits)));
  }

  int32_t raw_ = 0;
};

/// The default fixed-point scalar: Q7.24, LSB 2^-24 ≈ 5.96e-8, range [-128, 128).
using Q7_24 = Fixed<24>;

static_assert(sizeof(Q7_24) == 4 && std::is_trivially_copyable_v<Q7_24>);

}  // namespace sixdof

namespace Eigen {

/// Lets Eigen::Matrix<Fixed<F>, R, C> work (see Eigen's "Using custom scalar types").
template <int F>
struct NumTraits<sixdof::Fixed<F>> {
  using Real = sixdof::Fixed<F>;
  using NonInteger = Real;
  using Literal = Real;
  using Nested = Real;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 0,  // trivially copyable: Eigen may relocate it with memcpy
    ReadCost = 1,
    AddCost = 2,
    MulCost = 4
  };
  /// One LSB.
  static constexpr Real epsilon() noexcept { return Real::from_raw(1); }
  /// 2^-(F/2) (2^-12 ≈ 2.4e-4 for Q7.24): the largest power of two whose square (used by
  /// isApprox) is still representable, as one LSB.
  static constexpr Real dummy_precision() noexcept { return Real::from_raw(int32_t{1} << (F - F / 2)); }
  static constexpr Real highest() noexcept { return Real::from_raw(INT32_MAX); }
  static constexpr Real lowest() noexcept { return Real::from_raw(INT32_MIN); }
  static constexpr int digits10() noexcept { return F * 30103 / 100000; }  // floor(F log10 2)
  static constexpr int digits() noexcept { return 31; }
};

}  // namespace Eigen
