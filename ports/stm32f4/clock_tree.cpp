#include "ports/stm32f4/clock_tree.hpp"

#include "ports/stm32f4/cycle_counter.hpp"
#include "ports/stm32f4/registers.hpp"

namespace sixdof::stm32f4 {

const char* to_string(ClockSource s) {
  switch (s) {
    case ClockSource::Hse:
      return "hse_pll";
    case ClockSource::Hsi:
      return "hsi_pll";
    case ClockSource::HsiRaw:
      return "hsi_no_pll";
  }
  return "unknown";
}

namespace {

// The waits run while the core is still on the 16 MHz HSI, so a time in cycles of that clock. The
// SWS wait runs across the switch to 168 MHz, where the same count is ten times shorter: the switch
// itself takes a few cycles.
constexpr uint32_t cycles_at_hsi(uint32_t ms) { return ms * (kHsiHz / 1000u); }
constexpr uint32_t kPllLockCycles = cycles_at_hsi(10);  // the datasheet's lock time is ~100 µs
constexpr uint32_t kSwitchCycles = cycles_at_hsi(10);

// RM0090 table 10, 2.7..3.6 V: 5 wait states for 150 < HCLK ≤ 168 MHz.
constexpr uint32_t kFlashWaitStates = 5;

}  // namespace

ClockTreeResult configure_clock_tree() {
  RccRegisters& rcc = rcc_regs();
  start_cycle_counter();

  // Regulator scale 1 (its reset value on the F407; set so the 168 MHz never depends on it).
  rcc.apb1enr |= rcc::kApb1Pwr;
  (void)rcc.apb1enr;  // the clock enable takes effect before the next access to PWR
  pwr_regs().cr |= pwr::kCrVos;

  // The crystal, with a time-out; if it does not start, off again and the HSI feeds the PLL.
  rcc.cr = (rcc.cr & ~rcc::kCrHseByp) | rcc::kCrHseOn;
  const bool hse = wait_for(rcc.cr, rcc::kCrHseRdy, rcc::kCrHseRdy, cycles_at_hsi(kHseStartTimeoutMs));
  if (!hse) rcc.cr &= ~rcc::kCrHseOn;
  const uint32_t source_hz = hse ? kHseHz : kHsiHz;

  // The PLL may only be configured while off (it is off after any reset).
  const PllSetting pll = pll_setting(source_hz);
  rcc.pllcfgr = (rcc.pllcfgr & ~rcc::kPllcfgrFields) | rcc::pllcfgr(pll.m, pll.n, pll.p, pll.q, hse);

  // Flash wait states before the clock rises (and the caches and prefetch on); read back, as RM0090
  // §3.5.1 asks, so the core never runs faster than the flash.
  FlashRegisters& fl = flash_regs();
  fl.acr = kFlashWaitStates | flash::kAcrPrften | flash::kAcrIcen | flash::kAcrDcen;
  ClockTreeResult result;
  if ((fl.acr & flash::kAcrLatencyMask) != kFlashWaitStates) return result;

  // AHB /1 = 168 MHz, APB1 /4 = 42 MHz (its maximum), APB2 /2 = 84 MHz (its maximum).
  // cppcheck-suppress badBitmaskCheck ; HPRE /1 is the field's zero value, named so every prescaler is stated
  rcc.cfgr = (rcc.cfgr & ~rcc::kCfgrPrescalerMask) | rcc::kCfgrHpreDiv1 | rcc::kCfgrPpre1Div4 | rcc::kCfgrPpre2Div2;

  rcc.cr |= rcc::kCrPllOn;
  if (!wait_for(rcc.cr, rcc::kCrPllRdy, rcc::kCrPllRdy, kPllLockCycles)) return result;
  rcc.cfgr = (rcc.cfgr & ~rcc::kCfgrSwMask) | rcc::kCfgrSwPll;
  if (!wait_for(rcc.cfgr, rcc::kCfgrSwsMask, rcc::kCfgrSwsPll, kSwitchCycles)) return result;

  if (hse) rcc.cr |= rcc::kCrCssOn;
  result.source = hse ? ClockSource::Hse : ClockSource::Hsi;
  return result;
}

}  // namespace sixdof::stm32f4
