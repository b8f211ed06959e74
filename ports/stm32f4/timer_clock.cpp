#include "ports/stm32f4/timer_clock.hpp"

#include "ports/stm32f4/registers.hpp"

namespace sixdof::stm32f4 {

// A member although it touches only TIM2: it starts this clock, the one object that owns the timer.
void TimerClock::start() {  // NOLINT(readability-convert-member-functions-to-static)
  rcc_regs().apb1enr |= rcc::kApb1Tim2;
  (void)rcc_regs().apb1enr;
  GeneralTimerRegisters& t = tim2_regs();
  t.cr1 = 0;
  t.psc = kTim2Prescaler;
  t.arr = 0xFFFFFFFFu;  // the full 32 bits
  t.egr = tim::kEgrUg;  // loads PSC (it is buffered) and clears the counter
  t.sr = 0;
  dbgmcu_regs().apb1_fz |= dbgmcu::kApb1FzTim2;  // time stands still while a debugger halts the core
  t.cr1 = tim::kCr1Cen;
}

uint64_t TimerClock::now_us() const {
  // PRIMASK on for a few instructions: an interrupt (the CAN receive stamps its frames) may call this
  // between our read of the counter and the update of last_/wraps_.
  uint32_t primask = 0;
  __asm__ volatile("mrs %0, primask\n\tcpsid i" : "=r"(primask)::"memory");
  const uint32_t now = tim2_regs().cnt;
  if (now < last_) ++wraps_;
  last_ = now;
  const uint64_t t = (uint64_t(wraps_) << 32) | now;
  __asm__ volatile("msr primask, %0" ::"r"(primask) : "memory");
  return t;
}

}  // namespace sixdof::stm32f4
