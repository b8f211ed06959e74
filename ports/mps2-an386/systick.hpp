// SysTick (ARMv7-M System Control Space) as the instruction counter of the QEMU images: a 24-bit
// down-counter on the processor clock, extended to 32 bits (with -icount shift=0 one tick is 40
// instructions on this board, DESIGN §7).
#pragma once

#include <cstdint>

namespace sixdof::mps2 {

struct SysTick {
  // cppcheck-suppress unusedStructMember ; calib is part of the register block's layout
  volatile uint32_t ctrl, load, val, calib;
};
inline SysTick& systick() { return *reinterpret_cast<SysTick*>(0xE000E010u); }

/// Enables it free-running (processor clock, no interrupt).
inline void start_ticks() {
  systick().load = 0xFFFFFFu;
  systick().val = 0;
  systick().ctrl = 0x5u;
}

/// SysTick as a 32-bit up-count: read often enough (more often than the 0.67 s of virtual time it takes
/// to wrap) to extend its 24 bits.
inline uint32_t ticks() {
  static uint32_t last = 0, high = 0;
  const uint32_t now = (0xFFFFFFu - systick().val) & 0xFFFFFFu;
  if (now < last) high += 0x1000000u;
  last = now;
  return high + now;
}

}  // namespace sixdof::mps2
