// The App's receive filters (firmware/app.cpp, set_receive_filters()): the E-stop's is the one priority
// filter (hal::CanFilter::priority), and the STM32F4 port's bxCAN planner (ports/stm32f4/bxcan) fits
// them into CAN1's 14 banks without a merge, with the E-stop's bank alone on FIFO 1.
#include <cstdint>

#include "firmware/app.hpp"
#include "firmware/default_image.hpp"
#include "firmware/protocol/protocol.hpp"
#include "ports/stm32f4/bxcan.hpp"

#include "tests/support/scripted_bus.hpp"

#include <CppUTest/TestHarness.h>

using namespace sixdof;
using hal::CanFilter;
using hal::CanResult;

TEST_GROUP(AppFilters) {
  test::ScriptedBus bus;
  App app{bus, default_image()};  // the App keeps a copy of the image
  void setup() override { app.start(0); }
};

TEST(AppFilters, TheEStopsFilterIsTheOnlyPriorityOne) {
  CHECK_EQUAL(44u, bus.filters.size());  // 14 command identifiers + 6 drives × 5
  size_t priority = 0;
  for (const CanFilter& f : bus.filters) {
    if (!f.priority) continue;
    ++priority;
    CHECK_EQUAL(protocol::kIdEStop, f.id);
    CHECK_EQUAL(0x7FFu, f.mask);
  }
  CHECK_EQUAL(1u, priority);
}

TEST(AppFilters, OnTheBxCanTheEStopHasFifo1ToItself) {
  stm32f4::FilterPlan plan;
  CHECK(stm32f4::plan_filters(bus.filters.data(), bus.filters.size(), &plan) == CanResult::Ok);
  CHECK_EQUAL(0u, plan.merges);
  CHECK_EQUAL(12u, plan.banks);     // the E-stop's + 43 exact identifiers four to a bank (of CAN1's 14)
  CHECK_EQUAL(1u, plan.ffa1r);      // bank 0 to FIFO 1, the others to FIFO 0
  CHECK_EQUAL(1u, plan.fm1r & 1u);  // 16-bit list mode: the E-stop's identifier in all four slots
  const uint32_t slot = protocol::kIdEStop << stm32f4::bxcan::F16_STID_SHIFT;
  CHECK_EQUAL(slot | (slot << 16), plan.fr[0][0]);
  CHECK_EQUAL(slot | (slot << 16), plan.fr[0][1]);
}
