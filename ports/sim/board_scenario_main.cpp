// sixdof-board-scenario: the host twin of the QEMU Cortex-M4 image (ports/mps2-an386): the same
// scenario (ports/sim/board_scenario.hpp) on the same sim board, built for x86, printing the same lines.
// tests/target/compare_scenario.py runs both and compares them. Exit 0 when every phase ended as
// scripted.
#include <cstdio>

#include "firmware/default_image.hpp"
#include "ports/sim/board_scenario.hpp"

namespace {
sixdof::sim::SimBoard* board_storage() {
  static sixdof::sim::SimBoard board(sixdof::default_image());  // large: static storage, as on the target
  return &board;
}
}  // namespace

int main() {
  sixdof::sim::ScenarioHooks hooks;
  hooks.print = [](const char* line) { std::puts(line); };
  return sixdof::sim::run_board_scenario(*board_storage(), hooks) ? 0 : 1;
}
