#include "ports/stm32f4/fault_record.hpp"

#include <cstddef>

#include "ports/stm32f4/registers.hpp"

namespace sixdof::stm32f4 {

namespace {

// Not zeroed, not loaded: the linker script puts .noinit in CCM RAM as NOLOAD.
__attribute__((section(".noinit"))) FaultRecord fault_record;

constexpr size_t kCheckedWords = offsetof(FaultRecord, check) / 4;

uint32_t record_check(const FaultRecord& r) {
  const uint32_t* w = reinterpret_cast<const uint32_t*>(&r);
  uint32_t c = 0x5A5A5A5Au;
  for (size_t i = 0; i < kCheckedWords; ++i) c = (c << 5 | c >> 27) ^ w[i];  // a word moved is detected too
  return c;
}

// The frame may only be read where RAM is: a fault with a corrupt stack pointer must not fault again
// (a fault in the HardFault handler locks the core up; the watchdog would then reset it, unrecorded).
bool in_ram(uint32_t address, uint32_t bytes) {
  const auto within = [&](uint32_t base, uint32_t size) { return address >= base && address - base <= size - bytes; };
  return within(0x10000000u, 64u * 1024u) || within(0x20000000u, 128u * 1024u);
}

uint32_t ipsr() {
  uint32_t v = 0;
  __asm__ volatile("mrs %0, ipsr" : "=r"(v));
  return v;
}

}  // namespace

const char* to_string(FaultKind k) {
  switch (k) {
    case FaultKind::None:
      return "none";
    case FaultKind::HardFault:
      return "hard_fault";
    case FaultKind::ClockSecurity:
      return "hse_failed";
    case FaultKind::UnexpectedException:
      return "unexpected_exception";
  }
  return "unknown";
}

bool take_fault_record(FaultRecord* out) {
  FaultRecord& r = fault_record;
  const bool valid = r.magic == kFaultRecordMagic && r.check == record_check(r);
  if (valid) *out = r;
  r.magic = 0;
  r.check = 0;
  return valid;
}

void record_fault_and_reset(FaultKind kind, const uint32_t* frame, uint32_t exc_return) {
  FaultRecord& r = fault_record;
  const ScbRegisters& scb = scb_regs();
  r.magic = kFaultRecordMagic;
  r.kind = kind;
  r.exception = ipsr() & 0x1FFu;
  r.exc_return = exc_return;
  const uint32_t sp = uint32_t(reinterpret_cast<uintptr_t>(frame));
  const bool readable = frame != nullptr && in_ram(sp, 32);
  r.frame_sp = readable ? sp : 0;
  uint32_t* stacked[8] = {&r.r0, &r.r1, &r.r2, &r.r3, &r.r12, &r.lr, &r.pc, &r.xpsr};
  for (int i = 0; i < 8; ++i) *stacked[i] = readable ? frame[i] : 0;
  r.cfsr = scb.cfsr;
  r.hfsr = scb.hfsr;
  r.mmfar = scb.mmfar;
  r.bfar = scb.bfar;
  r.check = record_check(r);
  // The record must be in RAM before the reset request; then the reset, keeping the priority grouping.
  __asm__ volatile("dsb" ::: "memory");
  scb_regs().aircr = scb::kAircrVectKey | (scb_regs().aircr & scb::kAircrPrigroupMask) | scb::kAircrSysResetReq;
  __asm__ volatile("dsb" ::: "memory");
  for (;;) {
  }
}

}  // namespace sixdof::stm32f4

extern "C" {

// Called from the shim below with the stacked frame and EXC_RETURN.
[[noreturn]] __attribute__((used)) void sixdof_stm32f4_hard_fault(const uint32_t* frame, uint32_t exc_return) {
  sixdof::stm32f4::record_fault_and_reset(sixdof::stm32f4::FaultKind::HardFault, frame, exc_return);
}

// Naked: no prologue may touch the stack before we know which one holds the frame. EXC_RETURN bit 2
// says: 0, the exception stacked on the MSP; 1, on the PSP.
__attribute__((naked)) void HardFault_Handler(void) {
  __asm__ volatile(
      "tst lr, #4\n\t"
      "ite eq\n\t"
      "mrseq r0, msp\n\t"
      "mrsne r0, psp\n\t"
      "mov r1, lr\n\t"
      "b sixdof_stm32f4_hard_fault\n\t");
}

// The only NMI source enabled is the clock security system (RCC CIR CSSF). Recorded as such; after the
// reset the crystal does not start and the clock tree comes up on the HSI through the PLL.
void NMI_Handler(void) {
  using namespace sixdof::stm32f4;
  RccRegisters& rcc = rcc_regs();
  const bool css = (rcc.cir & rcc::kCirCssf) != 0;
  rcc.cir |= rcc::kCirCssc;
  record_fault_and_reset(css ? FaultKind::ClockSecurity : FaultKind::UnexpectedException, nullptr, 0);
}

void sixdof_stm32f4_unexpected_exception(void) {
  sixdof::stm32f4::record_fault_and_reset(sixdof::stm32f4::FaultKind::UnexpectedException, nullptr, 0);
}

}  // extern "C"
