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
#include "ports/mps2-an386/systick.hpp"
#include "ports/sim/board_scenario.hpp"

namespace {

sixdof::sim::SimBoard board(sixdof::default_image());  // static storage: constructed before main()

}  // namespace

int main() {
  sixdof::mps2::start_ticks();
  sixdof::sim::ScenarioHooks hooks;
  hooks.print = [](const char* line) {
    sixdof::mps2::write(line);
    sixdof::mps2::write("\n");
  };
  hooks.counter = sixdof::mps2::ticks;
  hooks.per_count = 40;
  sixdof::mps2::exit(sixdof::sim::run_board_scenario(board, hooks));
}
