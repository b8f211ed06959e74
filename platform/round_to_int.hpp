// Rounding to an integer in the firmware's float paths without a library call: lroundf is one on the
// Cortex-M4F (about 40 instructions), and the protocol encoder and the drive master round every cycle.
#pragma once

#include <cstdint>

namespace sixdof {

/// x rounded half away from zero (as lround), |x| < 2^31: the truncation and the fraction left are
/// exact in float.
inline int32_t round_to_int(float x) {
  const auto t = static_cast<int32_t>(x);
  const float fraction = x - static_cast<float>(t);
  return t + (fraction >= 0.5f ? 1 : 0) - (fraction <= -0.5f ? 1 : 0);
}

}  // namespace sixdof
