// The QEMU Cortex-M4 image (mps2-an386): the firmware App with the real default image on the simulated
// platform (ports/sim: plant, in-memory CAN bus, six CiA 402 drives), through the scripted scenario of
// ports/sim/board_scenario.hpp, its lines written by semihosting, the instructions of every App::poll +
// App::tick counted with SysTick. Run:
//   qemu-system-arm -M mps2-an386 -nographic -semihosting-config enable=on,target=native
//                   -icount shift=0 -kernel sixdof-mps2-an386.elf
// With -icount shift=0 one instruction takes 1 ns of virtual time and SysTick, on the 25 MHz processor
// clock, counts one tick per 40 instructions (DESIGN §7): the resolution of the figure.
#include <cstdint>

#include "firmware/default_image.hpp"
#include "ports/mps2-an386/semihosting.hpp"
#include "ports/sim/board_scenario.hpp"

namespace {

// SysTick (ARMv7-M System Control Space): a 24-bit down-counter on the processor clock.
struct SysTick {
  // cppcheck-suppress unusedStructMember ; calib is part of the register block's layout
  volatile uint32_t ctrl, load, val, calib;
};
SysTick& systick() { return *reinterpret_cast<SysTick*>(0xE000E010u); }

/// SysTick as a 32-bit up-count: read often enough (every cycle, far more often than the 0.67 s of
/// virtual time it takes to wrap) to extend its 24 bits.
uint32_t ticks() {
  static uint32_t last = 0, high = 0;
  const uint32_t now = (0xFFFFFFu - systick().val) & 0xFFFFFFu;
  if (now < last) high += 0x1000000u;
  last = now;
  return high + now;
}

sixdof::sim::SimBoard board(sixdof::default_image());  // static storage: constructed before main()

}  // namespace

int main() {
  systick().load = 0xFFFFFFu;
  systick().val = 0;
  systick().ctrl = 0x5u;  // enable, processor clock, no interrupt
  sixdof::sim::ScenarioHooks hooks;
  hooks.print = [](const char* line) {
    sixdof::mps2::write(line);
    sixdof::mps2::write("\n");
  };
  hooks.counter = ticks;
  hooks.per_count = 40;
  sixdof::mps2::exit(sixdof::sim::run_board_scenario(board, hooks));
}
