// hal::Watchdog on the independent watchdog (IWDG), clocked by the LSI RC oscillator: nominally 32 kHz,
// but 17..47 kHz over chips and temperature (STM32F407 datasheet), so a timeout of T ms resets after
// 0.68 T .. 1.88 T. Once started it cannot be stopped (only a reset does); it is frozen while a debugger
// halts the core (DBGMCU), so a breakpoint does not reset the board.
#pragma once

#include <cstdint>

#include "hal/watchdog.hpp"

namespace sixdof::stm32f4 {

constexpr uint32_t kLsiNominalHz = 32000;

/// The prescaler (PR: 0 = /4 .. 6 = /256) and reload (RLR, 12 bits) for a timeout at the nominal LSI:
/// the smallest prescaler that fits, for the finest step. timeout = 4·2^PR · (RLR + 1) / 32 kHz.
struct IwdgSetting {
  bool valid = false;
  uint8_t prescaler = 0;
  uint16_t reload = 0;
};
constexpr uint32_t kIwdgMaxTimeoutMs = 256u * 4096u * 1000u / kLsiNominalHz;  // 32,768 ms
constexpr IwdgSetting iwdg_setting(uint32_t timeout_ms) {
  IwdgSetting s;
  if (timeout_ms == 0 || timeout_ms > kIwdgMaxTimeoutMs) return s;
  for (uint8_t pr = 0; pr <= 6; ++pr) {
    const uint64_t divider = uint64_t{4} << pr;
    const uint64_t counts = (uint64_t(timeout_ms) * kLsiNominalHz + 500u * divider) / (1000u * divider);  // rounded
    if (counts >= 1 && counts <= 4096) {
      s.valid = true;
      s.prescaler = pr;
      s.reload = uint16_t(counts - 1);
      return s;
    }
  }
  return s;
}
constexpr uint32_t iwdg_timeout_us(IwdgSetting s) {
  return uint32_t(uint64_t(4u << s.prescaler) * (s.reload + 1u) * 1000000u / kLsiNominalHz);
}
static_assert(iwdg_setting(50).valid && iwdg_setting(50).prescaler == 0 && iwdg_setting(50).reload == 399);
static_assert(iwdg_timeout_us(iwdg_setting(50)) == 50000);
static_assert(iwdg_setting(32768).valid && iwdg_setting(32768).prescaler == 6 && iwdg_setting(32768).reload == 4095);
static_assert(!iwdg_setting(32769).valid && !iwdg_setting(0).valid);

class IwdgWatchdog final : public hal::Watchdog {
 public:
  /// Starts the IWDG with the timeout (at the nominal LSI); false if it is out of range (0 or above
  /// 32,768 ms) or the registers did not take the setting. The App calls it once, from start().
  bool start(uint32_t timeout_ms) override;
  void kick() override;
  uint32_t timeout_ms() const { return timeout_ms_; }  ///< 0 until started

 private:
  uint32_t timeout_ms_ = 0;
};

}  // namespace sixdof::stm32f4
