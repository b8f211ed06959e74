// The STM32F4 port's bxCAN1 driver (ports/stm32f4/bxcan) on the host: bit timing against RM0090's
// formula, and the driver's own code on a fake register block that answers like the hardware
// (tests/support/fake_bxcan.hpp): start-up and its timeouts, frames bit-exact in the mailboxes,
// the transmit queue's order and Full, a TX interrupt preempting send(), reception in order with time
// stamps, ring and FIFO overruns, the acceptance filters decided by the fake from the bank registers
// (exact, masked, extended, merged when they do not fit), priority filters on FIFO 1 and their own ring
// (an E-stop overtakes a flood that fills the other), the error states and bus-off recovery.
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "ports/stm32f4/bxcan.hpp"
#include "ports/stm32f4/bxcan_timing.hpp"
#include "tests/support/fake_bxcan.hpp"

#include <CppUTest/TestHarness.h>

using namespace sixdof;
using namespace sixdof::stm32f4;
using hal::CanBusState;
using hal::CanFilter;
using hal::CanFrame;
using hal::CanResult;
using test::FakeBxCan;

namespace {

constexpr uint32_t kPclk = 42000000;
constexpr BitTiming k1M = can_bit_timing(kPclk, 1000000);

// What the board asserts.
static_assert(k1M.prescaler != 0 && bit_rate(k1M, kPclk) == 1000000, "1 Mbit/s exact at 42 MHz");
static_assert(sample_point_permille(k1M) >= 850 && sample_point_permille(k1M) <= 900, "sample point");
static_assert(std::is_base_of_v<hal::CanBus, BxCan>, "BxCan is a hal::CanBus");

using Can = BasicBxCan<test::FakeBxCanRegisters>;

struct FakeClock final : hal::Clock {
  uint64_t t = 0;
  uint64_t now_us() const override { return t; }
};

CanFrame frame(uint32_t id, uint8_t dlc, bool extended = false, bool rtr = false, uint8_t seed = 0x10) {
  CanFrame f;
  f.id = id;
  f.dlc = dlc;
  f.extended = extended;
  f.rtr = rtr;
  for (int i = 0; i < 8; ++i) f.data[i] = uint8_t(seed + 0x11 * i);
  return f;
}

// Same frame on the wire: id, format, RTR, DLC and the data bytes the DLC covers (none for RTR).
void check_same(const CanFrame& expected, const CanFrame& actual) {
  CHECK_EQUAL(expected.id, actual.id);
  CHECK_EQUAL(expected.extended, actual.extended);
  CHECK_EQUAL(expected.rtr, actual.rtr);
  CHECK_EQUAL(int(expected.dlc), int(actual.dlc));
  if (!expected.rtr) {
    for (int i = 0; i < expected.dlc; ++i) CHECK_EQUAL(int(expected.data[i]), int(actual.data[i]));
  }
}

uint32_t rm0090_baud(uint32_t btr, uint32_t pclk) {
  const uint32_t brp = btr & 0x3FFu, ts1 = (btr >> 16) & 0xFu, ts2 = (btr >> 20) & 0x7u;
  const uint32_t divider = (brp + 1) * (1 + (ts1 + 1) + (ts2 + 1));
  return pclk % divider == 0 ? pclk / divider : 0;
}

}  // namespace

// ---- bit timing --------------------------------------------------------------------------------------

TEST_GROUP(BxCanTiming){};

TEST(BxCanTiming, BtrAt42MHzMeetsRm0090Formula) {
  struct Case {
    uint32_t rate, btr, sample_permille;
  };
  // 125k: 21 × 16 tq (TS1 13, TS2 2); 250k: 21 × 8 tq (6, 1); 500k: 6 × 14 tq (11, 2); 1M: 3 × 14 tq (11, 2).
  const Case cases[] = {
      {125000, 0x001C0014u, 875}, {250000, 0x00050014u, 875}, {500000, 0x001A0005u, 857}, {1000000, 0x001A0002u, 857}};
  for (const Case& c : cases) {
    const BitTiming t = can_bit_timing(kPclk, c.rate);
    CHECK_EQUAL(c.btr, btr_value(t));
    CHECK_EQUAL(c.rate, rm0090_baud(btr_value(t), kPclk));
    CHECK_EQUAL(c.rate, bit_rate(t, kPclk));
    CHECK_EQUAL(c.sample_permille, sample_point_permille(t));
    CHECK(((btr_value(t) >> 24) & 3u) <= ((btr_value(t) >> 20) & 7u));  // SJW ≤ TS2
    CHECK_EQUAL(0u, btr_value(t) & (bxcan::BTR_LBKM | bxcan::BTR_SILM));
  }
}

TEST(BxCanTiming, OneMegabitAt42MHzPicksTheNearestSamplePoint) {
  // 42 clocks per bit: 7, 14 or 21 quanta. 14 with TS1 = 11, TS2 = 2 gives 12/14; 13/14 and 21 quanta are further.
  CHECK_EQUAL(3, k1M.prescaler);
  CHECK_EQUAL(11, k1M.ts1);
  CHECK_EQUAL(2, k1M.ts2);
  CHECK_EQUAL(1, k1M.sjw);
}

TEST(BxCanTiming, UnreachableRatesGivePrescalerZero) {
  const BitTiming a = can_bit_timing(kPclk, 800000);  // 52.5 clocks per bit
  CHECK_EQUAL(0, a.prescaler);
  CHECK_EQUAL(0u, bit_rate(a, kPclk));
  CHECK_EQUAL(0u, btr_value(a));
  CHECK_EQUAL(0u, sample_point_permille(a));
  CHECK_EQUAL(0, can_bit_timing(kPclk, 1000).prescaler);  // would need a prescaler above 1024
  CHECK_EQUAL(0, can_bit_timing(kPclk, 0).prescaler);
  CHECK_EQUAL(0, can_bit_timing(0, 500000).prescaler);
}

TEST(BxCanTiming, OtherClocks) {
  const BitTiming t16 = can_bit_timing(16000000, 500000);  // 32 clocks: 16 tq at 87.5 % (ties with 8 tq)
  CHECK_EQUAL(2, t16.prescaler);
  CHECK_EQUAL(13, t16.ts1);
  CHECK_EQUAL(2, t16.ts2);
  CHECK_EQUAL(875u, sample_point_permille(t16));
  for (uint32_t pclk : {36000000u, 45000000u, 48000000u}) {
    for (uint32_t rate : {125000u, 250000u, 500000u, 1000000u}) {
      const BitTiming t = can_bit_timing(pclk, rate);
      if (t.prescaler == 0) continue;
      CHECK_EQUAL(rate, rm0090_baud(btr_value(t), pclk));
      CHECK(sample_point_permille(t) >= 800 && sample_point_permille(t) <= 900);
    }
  }
}

// ---- the driver on the fake ----------------------------------------------------------------------------

TEST_GROUP(BxCan) {
  FakeBxCan fake;
  FakeClock clock;
  Can can{fake.regs, k1M, &clock};

  void teardown() override {
    std::string all;
    for (const std::string& v : fake.violations) all += v + "; ";
    CHECK_TEXT(fake.violations.empty(), all.c_str());
  }
  void start() { CHECK(can.start() == CanResult::Ok); }
  // Runs the handlers of whatever interrupt the fake has pending, as the NVIC would.
  void interrupts() {
    for (int i = 0; i < 100; ++i) {
      if (fake.rx_interrupt_pending(0)) {
        can.on_rx0_interrupt();
      } else if (fake.rx_interrupt_pending(1)) {
        can.on_rx1_interrupt();
      } else if (fake.tx_interrupt_pending()) {
        can.on_tx_interrupt();
      } else if (fake.error_interrupt_pending()) {
        can.on_error_interrupt();
      } else {
        return;
      }
    }
    FAIL("an interrupt stays pending");
  }
  // Transmits everything queued, one frame per step, with the TX interrupt after each.
  void drain_tx() {
    for (int i = 0; i < 1000 && fake.transmit(1) == 1; ++i) interrupts();
  }
  std::vector<CanFrame> received() {
    std::vector<CanFrame> out;
    CanFrame f;
    while (can.receive(&f) == CanResult::Ok) out.push_back(f);
    return out;
  }
  // Standard data frames 0..0x7FF the fake's filters accept.
  std::vector<uint32_t> accepted_standard_ids() {
    std::vector<uint32_t> ids;
    for (uint32_t id = 0; id <= 0x7FF; ++id) {
      if (fake.accepts(frame(id, 0)) == FakeBxCan::Delivery::Fifo0) ids.push_back(id);
    }
    return ids;
  }
};

TEST(BxCan, StartConfiguresTheController) {
  CHECK(can.status().state == CanBusState::Stopped);
  start();
  CHECK(can.started());
  CHECK(fake.on_bus());
  CHECK(fake.mcr & bxcan::MCR_TXFP);
  CHECK_FALSE(fake.mcr & bxcan::MCR_ABOM);
  CHECK_FALSE(fake.mcr & bxcan::MCR_NART);
  CHECK_FALSE(fake.mcr & (bxcan::MCR_INRQ | bxcan::MCR_SLEEP | bxcan::MCR_TTCM | bxcan::MCR_AWUM));
  CHECK(fake.mcr & bxcan::MCR_DBF);  // kept from reset
  CHECK_EQUAL(0x001A0002u, fake.btr);
  using namespace bxcan;
  CHECK_EQUAL(IER_FMPIE0 | IER_FOVIE0 | IER_FMPIE1 | IER_FOVIE1 | IER_TMEIE | IER_ERRIE | IER_EWGIE | IER_EPVIE |
                  IER_BOFIE | IER_LECIE,
              fake.ier);
  CHECK_EQUAL(0u, fake.ffa1r);  // accept-all: everything to FIFO 0
  CHECK_FALSE(fake.filters_initializing());
  CHECK_EQUAL(14u, fake.can1_banks());  // CAN2SB untouched
  CHECK(can.status().state == CanBusState::ErrorActive);
  CHECK_EQUAL(0u, can.status().rx_overruns);
}

TEST(BxCan, StartFailsWhenInitializationIsNeverAcknowledged) {
  fake.acknowledge_init = false;
  CHECK(can.start() == CanResult::Error);
  CHECK_FALSE(can.started());
  CHECK(can.status().state == CanBusState::Stopped);
  CHECK(can.send(frame(0x100, 1)) == CanResult::Error);
  CHECK(fake.accesses >= Can::kWaitPolls);  // it did wait, boundedly
}

TEST(BxCan, StartFailsWhenNormalModeIsNeverReached) {
  fake.acknowledge_normal = false;
  CHECK(can.start() == CanResult::Error);
  CHECK(can.status().state == CanBusState::Stopped);
  CHECK(fake.mcr & bxcan::MCR_INRQ);  // left in initialization mode
  CHECK_EQUAL(0u, fake.ier);
  fake.acknowledge_normal = true;
  CHECK(can.recover() == CanResult::Ok);  // not started: recover() starts
  CHECK(fake.on_bus());
  CHECK(can.status().state == CanBusState::ErrorActive);
}

TEST(BxCan, InvalidTimingIsRefused) {
  Can bad{fake.regs, can_bit_timing(kPclk, 800000)};
  CHECK(bad.start() == CanResult::Invalid);
  CHECK_EQUAL(0u, fake.accesses);
}

TEST(BxCan, TheMcuClassTimesOutOnAControllerThatNeverAnswers) {
  static BxCanRegisters plain{};  // memory that never sets INAK: the MCU code, on the host
  BxCan bus(plain, k1M);
  CHECK(bus.start() == CanResult::Error);
  CHECK(bus.status().state == CanBusState::Stopped);
  CHECK_EQUAL(bxcan::MCR_INRQ, plain.MCR & (bxcan::MCR_INRQ | bxcan::MCR_SLEEP));
}

TEST(BxCan, StandardFrameIsBitExactInTheMailbox) {
  start();
  CanFrame f = frame(0x123, 8);
  for (int i = 0; i < 8; ++i) f.data[i] = uint8_t(i + 1);
  CHECK(can.send(f) == CanResult::Ok);
  const FakeBxCan::Mailbox& m = fake.mailbox[0];
  CHECK(m.pending);
  CHECK_EQUAL(0x123u << 21, m.tir);  // STID in 31..21, IDE = RTR = 0
  CHECK_EQUAL(8u, m.tdtr);
  CHECK_EQUAL(0x04030201u, m.tdlr);  // data[0] in bits 7..0
  CHECK_EQUAL(0x08070605u, m.tdhr);
  CHECK_EQUAL(1u, fake.transmit());
  CHECK_EQUAL(1u, fake.transmitted.size());
  check_same(f, fake.transmitted[0]);
  interrupts();
  CHECK_EQUAL(1u, can.counters().sent);
  CHECK_FALSE(fake.tx_interrupt_pending());  // RQCP cleared
}

TEST(BxCan, ExtendedAndRemoteFramesAreCarried) {
  start();
  const CanFrame ext = frame(0x1ABCDE12, 3, true);
  const CanFrame rtr = frame(0x701, 1, false, true);
  const CanFrame ext_rtr = frame(0x00000001, 0, true, true);
  CHECK(can.send(ext) == CanResult::Ok);
  CHECK(can.send(rtr) == CanResult::Ok);
  CHECK(can.send(ext_rtr) == CanResult::Ok);
  CHECK_EQUAL((0x1ABCDE12u << 3) | 4u, fake.mailbox[0].tir);
  CHECK_EQUAL(3u, fake.mailbox[0].tdtr);
  CHECK_EQUAL((0x701u << 21) | 2u, fake.mailbox[1].tir);
  CHECK_EQUAL((1u << 3) | 4u | 2u, fake.mailbox[2].tir);
  drain_tx();
  CHECK_EQUAL(3u, fake.transmitted.size());
  check_same(ext, fake.transmitted[0]);
  check_same(rtr, fake.transmitted[1]);
  check_same(ext_rtr, fake.transmitted[2]);
}

TEST(BxCan, MalformedFramesAreInvalid) {
  start();
  CHECK(can.send(frame(0x100, 9)) == CanResult::Invalid);
  CHECK(can.send(frame(0x800, 1)) == CanResult::Invalid);
  CHECK(can.send(frame(0x20000000, 1, true)) == CanResult::Invalid);
  CHECK(can.send(frame(0x1FFFFFFF, 8, true)) == CanResult::Ok);
  CHECK(can.send(frame(0x7FF, 0)) == CanResult::Ok);
  drain_tx();
  CHECK_EQUAL(2u, fake.transmitted.size());
  CanFrame* none = nullptr;
  CHECK(can.receive(none) == CanResult::Invalid);
}

TEST(BxCan, QueuedFramesDrainInOrderThroughTheTxInterrupt) {
  start();
  // Falling identifiers: priority by identifier (TXFP = 0) would send the later ones first.
  std::vector<CanFrame> sent;
  for (int i = 0; i < 20; ++i) {
    sent.push_back(frame(uint32_t(0x700 - i), uint8_t(i % 9), false, false, uint8_t(i)));
    CHECK(can.send(sent.back()) == CanResult::Ok);
  }
  // Two at a time, so that the hardware always holds more than one request.
  for (int i = 0; i < 100 && fake.transmit(2) > 0; ++i) interrupts();
  CHECK_EQUAL(sent.size(), fake.transmitted.size());
  for (size_t i = 0; i < sent.size(); ++i) check_same(sent[i], fake.transmitted[i]);
  CHECK_EQUAL(20u, can.counters().sent);
}

TEST(BxCan, FullWhenTheMailboxesAndTheQueueAreFull) {
  start();
  const size_t capacity = 3 + Can::kTxQueueCapacity;
  for (size_t i = 0; i < capacity; ++i) CHECK(can.send(frame(uint32_t(i), 1)) == CanResult::Ok);
  CHECK(can.send(frame(0x7FF, 1)) == CanResult::Full);
  CHECK_EQUAL(1u, can.counters().tx_full);
  CHECK_EQUAL(1u, fake.transmit(1));
  // Full still holds a completed mailbox until the TX interrupt has run... or send() finds it free.
  CHECK(can.send(frame(0x400, 1)) == CanResult::Ok);
  CHECK(can.send(frame(0x401, 1)) == CanResult::Full);
  interrupts();
  drain_tx();
  CHECK_EQUAL(capacity + 1, fake.transmitted.size());
  for (size_t i = 0; i < capacity; ++i) CHECK_EQUAL(uint32_t(i), fake.transmitted[i].id);
  CHECK_EQUAL(0x400u, fake.transmitted[capacity].id);
}

TEST(BxCan, TxInterruptPreemptingSendKeepsEveryFrameInOrder) {
  start();
  std::vector<uint32_t> ids;
  for (uint32_t i = 0; i < 6; ++i) {
    ids.push_back(0x200 + i);
    CHECK(can.send(frame(ids.back(), 2)) == CanResult::Ok);  // 3 in mailboxes, 3 queued
  }
  CHECK_EQUAL(2u, fake.transmit(2));  // mailboxes 0 and 1 free, their interrupt not yet taken
  // The interrupt comes right after send()'s pump has read TSR.
  bool armed = true;
  fake.on_access = [&](const FakeBxCan::Access& a) {
    if (armed && !a.write && a.offset == 0x008) {
      armed = false;
      can.on_tx_interrupt();
    }
  };
  ids.push_back(0x300);
  CHECK(can.send(frame(0x300, 2)) == CanResult::Ok);
  CHECK_FALSE(armed);
  fake.on_access = nullptr;
  interrupts();
  drain_tx();
  CHECK_EQUAL(ids.size(), fake.transmitted.size());
  for (size_t i = 0; i < ids.size(); ++i) CHECK_EQUAL(ids[i], fake.transmitted[i].id);
}

TEST(BxCan, ReceptionInOrderWithTimestamps) {
  start();
  const CanFrame a = frame(0x181, 8, false, false, 0x01);
  const CanFrame b = frame(0x18FF1234, 5, true, false, 0x40);
  const CanFrame c = frame(0x701, 0, false, true);
  clock.t = 1000;
  CHECK(fake.deliver(a) == FakeBxCan::Delivery::Fifo0);
  interrupts();
  clock.t = 2500;
  CHECK(fake.deliver(b) == FakeBxCan::Delivery::Fifo0);
  CHECK(fake.deliver(c) == FakeBxCan::Delivery::Fifo0);
  clock.t = 2600;
  interrupts();
  CHECK(fake.rx[0].messages.empty());
  const std::vector<CanFrame> got = received();
  CHECK_EQUAL(3u, got.size());
  check_same(a, got[0]);
  check_same(b, got[1]);
  check_same(c, got[2]);
  CHECK_EQUAL(1000u, got[0].timestamp_us);
  CHECK_EQUAL(2600u, got[1].timestamp_us);  // stamped in the interrupt
  CHECK_EQUAL(0, int(got[1].data[5]));      // past the DLC
  CHECK_EQUAL(0x40, int(got[1].data[0]));
  CHECK_EQUAL(0x84, int(got[1].data[4]));
  CanFrame f;
  CHECK(can.receive(&f) == CanResult::Empty);
  CHECK_EQUAL(3u, can.counters().received);
}

TEST(BxCan, RingOverflowIsCountedAsOverruns) {
  start();
  const uint32_t total = Can::kRxCapacity + 6;
  for (uint32_t i = 0; i < total; ++i) {
    CHECK(fake.deliver(frame(i & 0x7FF, 1)) == FakeBxCan::Delivery::Fifo0);
    if (i % 2 == 1) interrupts();
  }
  interrupts();
  CHECK_EQUAL(6u, can.status().rx_overruns);
  CHECK_EQUAL(6u, can.counters().ring_drops);
  const std::vector<CanFrame> got = received();
  CHECK_EQUAL(Can::kRxCapacity, got.size());
  for (uint32_t i = 0; i < got.size(); ++i) CHECK_EQUAL(i, got[i].id);  // the oldest kept
  CHECK(fake.deliver(frame(0x555, 1)) == FakeBxCan::Delivery::Fifo0);
  interrupts();
  CanFrame f;
  CHECK(can.receive(&f) == CanResult::Ok);
  CHECK_EQUAL(0x555u, f.id);
  CHECK_EQUAL(6u, can.status().rx_overruns);
}

TEST(BxCan, FifoOverrunIsCounted) {
  start();
  for (uint32_t i = 1; i <= 5; ++i) fake.deliver(frame(i, 1));  // no interrupt taken: 3 fit
  CHECK(fake.rx[0].overrun);
  interrupts();
  CHECK_FALSE(fake.rx[0].overrun);
  CHECK_FALSE(fake.rx[0].full);
  CHECK_EQUAL(1u, can.status().rx_overruns);  // FOVR0 is one flag for both lost frames
  const std::vector<CanFrame> got = received();
  CHECK_EQUAL(3u, got.size());
  CHECK_EQUAL(1u, got[0].id);
  CHECK_EQUAL(2u, got[1].id);
  CHECK_EQUAL(5u, got[2].id);  // RFLM = 0: the newest overwrote the last
}

TEST(BxCan, NoFiltersAcceptEverything) {
  start();
  CHECK(can.set_filters(nullptr, 0) == CanResult::Ok);
  CHECK_EQUAL(2048u, accepted_standard_ids().size());
  CHECK(fake.deliver(frame(0x1FFFFFFF, 1, true)) == FakeBxCan::Delivery::Fifo0);
  CHECK(fake.deliver(frame(0x123, 0, false, true)) == FakeBxCan::Delivery::Fifo0);
  CHECK(fake.deliver(frame(0x0, 0, true, true)) == FakeBxCan::Delivery::Fifo0);
}

TEST(BxCan, FiltersPassOnlyTheAskedIdentifiers) {
  start();
  const CanFilter filters[] = {{0x181, 0x7FF}, {0x700, 0x780}};
  CHECK(can.set_filters(filters, 2) == CanResult::Ok);
  CHECK_EQUAL(0u, can.filter_plan().merges);
  CHECK_FALSE(fake.filters_initializing());
  const std::vector<uint32_t> ids = accepted_standard_ids();
  CHECK_EQUAL(1u + 128u, ids.size());
  for (uint32_t id : ids) CHECK(id == 0x181 || (id & 0x780) == 0x700);
  CHECK(fake.accepts(frame(0x181, 1, true)) == FakeBxCan::Delivery::Rejected);         // extended
  CHECK(fake.accepts(frame(0x181, 0, false, true)) == FakeBxCan::Delivery::Rejected);  // remote
  // the masked filter too: an extended frame whose top 11 bits are 0x705, and a remote 0x705
  CHECK(fake.accepts(frame(0x705u << 18, 1, true)) == FakeBxCan::Delivery::Rejected);
  CHECK(fake.accepts(frame(0x705, 0, false, true)) == FakeBxCan::Delivery::Rejected);
  CHECK(fake.accepts(frame(0x705, 0)) == FakeBxCan::Delivery::Fifo0);
  CHECK(fake.deliver(frame(0x182, 1)) == FakeBxCan::Delivery::Rejected);
  CHECK(fake.deliver(frame(0x77F, 1)) == FakeBxCan::Delivery::Fifo0);
  interrupts();
  CanFrame f;
  CHECK(can.receive(&f) == CanResult::Ok);
  CHECK_EQUAL(0x77Fu, f.id);
}

TEST(BxCan, TheFirmwaresFiltersFitExactly) {
  start();
  // 16 protocol identifiers + 6 drives × (EMCY, TPDO1, TPDO2, SDO response, heartbeat): all exact.
  std::vector<CanFilter> filters;
  for (uint32_t i = 0; i < 16; ++i) filters.push_back({0x020 + i, 0x7FF});
  for (uint32_t node = 1; node <= 6; ++node) {
    for (uint32_t base : {0x080u, 0x180u, 0x280u, 0x580u, 0x700u}) filters.push_back({base + node, 0x7FF});
  }
  CHECK(can.set_filters(filters.data(), filters.size()) == CanResult::Ok);
  CHECK_EQUAL(0u, can.filter_plan().merges);
  CHECK_EQUAL(12u, can.filter_plan().banks);  // 46 identifiers, four per bank
  const std::vector<uint32_t> ids = accepted_standard_ids();
  CHECK_EQUAL(filters.size(), ids.size());
  for (const CanFilter& f : filters) {
    bool found = false;
    for (uint32_t id : ids) found = found || id == f.id;
    CHECK_TEXT(found, std::to_string(f.id).c_str());
  }
}

TEST(BxCan, FiltersThatDoNotFitAreMergedIntoASuperset) {
  start();
  // 30 masked filters of 4 identifiers each: 15 banks, one too many.
  std::vector<CanFilter> filters;
  for (uint32_t k = 0; k < 30; ++k) filters.push_back({(0x013 * k * 4 + 0x100) & 0x7FC, 0x7FC});
  CHECK(can.set_filters(filters.data(), filters.size()) == CanResult::Ok);
  CHECK(can.filter_plan().merges >= 1);
  CHECK(can.filter_plan().banks <= 14);
  const std::vector<uint32_t> ids = accepted_standard_ids();
  size_t asked = 0;
  for (uint32_t id = 0; id <= 0x7FF; ++id) {
    bool wanted = false;
    for (const CanFilter& f : filters) wanted = wanted || (id & f.mask) == (f.id & f.mask);
    if (!wanted) continue;
    ++asked;
    CHECK_TEXT(fake.accepts(frame(id, 0)) == FakeBxCan::Delivery::Fifo0, std::to_string(id).c_str());
  }
  CHECK_EQUAL(120u, asked);
  CHECK(ids.size() >= asked);
  CHECK(ids.size() <= asked + 16);  // a merge of the closest pair, not accept-all
}

TEST(BxCan, SixtyFourExactIdentifiersAreMerged) {
  start();
  std::vector<CanFilter> filters;
  uint32_t x = 12345;
  while (filters.size() < kMaxCanFilters) {
    x = x * 1103515245u + 12345u;
    const uint32_t id = (x >> 16) & 0x7FF;
    bool dup = false;
    for (const CanFilter& f : filters) dup = dup || f.id == id;
    if (!dup) filters.push_back({id, 0x7FF});
  }
  CHECK(can.set_filters(filters.data(), filters.size()) == CanResult::Ok);  // 16 banks in list mode
  CHECK(can.filter_plan().merges >= 1);
  CHECK(can.filter_plan().banks <= 14);
  for (const CanFilter& f : filters) {
    CHECK_TEXT(fake.accepts(frame(f.id, 0)) == FakeBxCan::Delivery::Fifo0, std::to_string(f.id).c_str());
  }
  const size_t accepted = accepted_standard_ids().size();
  CHECK(accepted >= 64 && accepted < 2048);
}

TEST(BxCan, ExtendedFilters) {
  start();
  const CanFilter filters[] = {{0x1234567, 0x1FFFFFFF}, {0x18FF0000, 0x1FFF0000}, {0x100, 0x7FF}};
  CHECK(can.set_filters(filters, 3) == CanResult::Ok);
  CHECK(fake.accepts(frame(0x1234567, 8, true)) == FakeBxCan::Delivery::Fifo0);
  CHECK(fake.accepts(frame(0x1234566, 8, true)) == FakeBxCan::Delivery::Rejected);
  CHECK(fake.accepts(frame(0x567, 8)) == FakeBxCan::Delivery::Rejected);
  CHECK(fake.accepts(frame(0x18FFABCD, 8, true)) == FakeBxCan::Delivery::Fifo0);
  CHECK(fake.accepts(frame(0x18FEABCD, 8, true)) == FakeBxCan::Delivery::Rejected);
  CHECK(fake.accepts(frame(0x18FFABCD, 0, true, true)) == FakeBxCan::Delivery::Rejected);
  CHECK(fake.accepts(frame(0x100, 8)) == FakeBxCan::Delivery::Fifo0);
  CHECK(fake.accepts(frame(0x100, 8, true)) == FakeBxCan::Delivery::Rejected);
}

TEST(BxCan, BadFilterArgumentsAreInvalidAndKeepTheFilters) {
  start();
  const CanFilter one[] = {{0x181, 0x7FF}};
  CHECK(can.set_filters(one, 1) == CanResult::Ok);
  CanFilter many[kMaxCanFilters + 1] = {};
  CHECK(can.set_filters(many, kMaxCanFilters + 1) == CanResult::Invalid);
  CHECK(can.set_filters(nullptr, 3) == CanResult::Invalid);
  const CanFilter wide[] = {{0x20000000, 0}};
  CHECK(can.set_filters(wide, 1) == CanResult::Invalid);
  CHECK_EQUAL(1u, accepted_standard_ids().size());
}

TEST(BxCan, FiltersSetBeforeStartAreKept) {
  const CanFilter one[] = {{0x181, 0x7FF}};
  CHECK(can.set_filters(one, 1) == CanResult::Ok);
  start();
  const std::vector<uint32_t> ids = accepted_standard_ids();
  CHECK_EQUAL(1u, ids.size());
  CHECK_EQUAL(0x181u, ids[0]);
}

// ---- priority filters: FIFO 1 and the priority ring ---------------------------------------------------

// The App's filters (firmware/app.cpp): the E-stop a priority filter, the other 7 command identifiers and
// 6 drives × (EMCY, TPDO1, TPDO2, SDO response, heartbeat) ordinary ones.
std::vector<CanFilter> app_like_filters() {
  std::vector<CanFilter> filters{{0x010, 0x7FF, true}};
  for (uint32_t id : {0x018u, 0x019u, 0x020u, 0x028u, 0x029u, 0x02Au, 0x02Bu}) filters.push_back({id, 0x7FF});
  for (uint32_t node = 1; node <= 6; ++node) {
    for (uint32_t base : {0x080u, 0x180u, 0x280u, 0x580u, 0x700u}) filters.push_back({base + node, 0x7FF});
  }
  return filters;
}

TEST(BxCan, APriorityFilterGetsABankOnFifo1AndTheOthersFifo0) {
  start();
  const std::vector<CanFilter> filters = app_like_filters();
  CHECK(can.set_filters(filters.data(), filters.size()) == CanResult::Ok);
  const FilterPlan& plan = can.filter_plan();
  CHECK_EQUAL(0u, plan.merges);
  CHECK_EQUAL(11u, plan.banks);  // 1 for the E-stop alone + 37 exact identifiers, four per bank
  CHECK_EQUAL(1u, plan.ffa1r);   // bank 0 to FIFO 1, banks 1..10 to FIFO 0
  CHECK_EQUAL(1u, fake.ffa1r);
  CHECK(fake.accepts(frame(0x010, 1)) == FakeBxCan::Delivery::Fifo1);
  for (size_t i = 1; i < filters.size(); ++i) {
    CHECK_TEXT(fake.accepts(frame(filters[i].id, 1)) == FakeBxCan::Delivery::Fifo0,
               std::to_string(filters[i].id).c_str());
  }
  size_t fifo0 = 0, fifo1 = 0;
  for (uint32_t id = 0; id <= 0x7FF; ++id) {
    const FakeBxCan::Delivery d = fake.accepts(frame(id, 0));
    fifo0 += d == FakeBxCan::Delivery::Fifo0 ? 1 : 0;
    fifo1 += d == FakeBxCan::Delivery::Fifo1 ? 1 : 0;
  }
  CHECK_EQUAL(filters.size() - 1, fifo0);
  CHECK_EQUAL(1u, fifo1);
  CHECK(fake.accepts(frame(0x010, 1, true)) == FakeBxCan::Delivery::Rejected);  // extended: not an E-stop
}

TEST(BxCan, MergesKeepPriorityAndOrdinaryFiltersApart) {
  start();
  // One priority exact filter and 27 masked ordinary ones (0x000/0x700, and 26 of the 29 below: three
  // lie inside it): 1 + 14 banks, one too many, so ordinary ones are merged, never with the priority
  // one; and the ordinary filter over the priority identifier does not take its frames.
  std::vector<CanFilter> filters{{0x010, 0x7FF, true}, {0x000, 0x700}};
  for (uint32_t k = 1; k < 30; ++k) filters.push_back({(0x013 * k * 4 + 0x100) & 0x7FC, 0x7FC});
  CHECK(can.set_filters(filters.data(), filters.size()) == CanResult::Ok);
  CHECK(can.filter_plan().merges >= 1);
  CHECK(can.filter_plan().banks <= 14);
  CHECK_EQUAL(1u, can.filter_plan().ffa1r);
  size_t fifo1 = 0;
  for (uint32_t id = 0; id <= 0x7FF; ++id) fifo1 += fake.accepts(frame(id, 0)) == FakeBxCan::Delivery::Fifo1 ? 1 : 0;
  CHECK_EQUAL(1u, fifo1);
  CHECK(fake.accepts(frame(0x010, 0)) == FakeBxCan::Delivery::Fifo1);
  CHECK(fake.accepts(frame(0x011, 0)) == FakeBxCan::Delivery::Fifo0);  // the ordinary 0x000/0x700
}

// The threat model's flood: more frames on accepted ordinary identifiers than the ring holds, not
// received, then one E-stop. The single ring of before dropped it; now it comes first.
TEST(BxCan, AnEStopOvertakesAFloodThatFillsTheRing) {
  start();
  const std::vector<CanFilter> filters = app_like_filters();
  CHECK(can.set_filters(filters.data(), filters.size()) == CanResult::Ok);
  const uint32_t flood = Can::kRxCapacity + 21;  // 85: a saturated 1 Mbit/s bus in one 4 ms period
  for (uint32_t i = 0; i < flood; ++i) {
    CHECK(fake.deliver(frame(i % 2 == 0 ? 0x020 : 0x181, 1, false, false, uint8_t(i))) == FakeBxCan::Delivery::Fifo0);
    interrupts();  // the hardware FIFO never overruns: the ring does
  }
  CHECK(fake.deliver(frame(0x010, 0)) == FakeBxCan::Delivery::Fifo1);
  interrupts();
  const std::vector<CanFrame> got = received();
  CHECK_EQUAL(1u + Can::kRxCapacity, got.size());
  CHECK_EQUAL(0x010u, got[0].id);
  for (uint32_t i = 0; i < Can::kRxCapacity; ++i) {  // then the oldest ordinary frames, in order
    CHECK_EQUAL(i % 2 == 0 ? 0x020u : 0x181u, got[1 + i].id);
    CHECK_EQUAL(int(uint8_t(i)), int(got[1 + i].data[0]));
  }
  const Can::Counters c = can.counters();
  CHECK_EQUAL(Can::kRxCapacity, c.received);
  CHECK_EQUAL(21u, c.ring_drops);
  CHECK_EQUAL(0u, c.fifo_overruns);
  CHECK_EQUAL(1u, c.priority_received);
  CHECK_EQUAL(0u, c.priority_ring_drops);
  CHECK_EQUAL(0u, c.priority_fifo_overruns);
  CHECK_EQUAL(21u, can.status().rx_overruns);
}

TEST(BxCan, PriorityDropsAreCountedApartAndInTheOverruns) {
  start();
  const CanFilter filters[] = {{0x010, 0x7FF, true}, {0x181, 0x7FF}};
  CHECK(can.set_filters(filters, 2) == CanResult::Ok);
  CHECK(fake.deliver(frame(0x181, 1)) == FakeBxCan::Delivery::Fifo0);
  const uint32_t estops = Can::kPriorityRxCapacity + 3;
  for (uint32_t i = 0; i < estops; ++i) {
    CHECK(fake.deliver(frame(0x010, 1, false, false, uint8_t(i))) == FakeBxCan::Delivery::Fifo1);
    interrupts();
  }
  for (uint32_t i = 1; i <= 5; ++i) fake.deliver(frame(0x010, 1, false, false, uint8_t(0x80 + i)));  // 3 fit
  CHECK(fake.rx[1].overrun);
  Can::Counters c = can.counters();
  CHECK_EQUAL(Can::kPriorityRxCapacity, c.priority_received);
  CHECK_EQUAL(3u, c.priority_ring_drops);
  CHECK_EQUAL(0u, c.ring_drops);
  CHECK_EQUAL(3u, can.status().rx_overruns);
  interrupts();  // FOVR1 seen, the three frames left in FIFO 1 dropped at the full ring
  CHECK_FALSE(fake.rx[1].overrun);
  CHECK(fake.rx[1].messages.empty());
  c = can.counters();
  CHECK_EQUAL(1u, c.priority_fifo_overruns);
  CHECK_EQUAL(6u, c.priority_ring_drops);
  CHECK_EQUAL(7u, can.status().rx_overruns);
  const std::vector<CanFrame> got = received();
  CHECK_EQUAL(Can::kPriorityRxCapacity + 1, got.size());
  for (uint32_t i = 0; i < Can::kPriorityRxCapacity; ++i) {
    CHECK_EQUAL(0x010u, got[i].id);
    CHECK_EQUAL(int(i), int(got[i].data[0]));  // the first eight kept, in order
  }
  CHECK_EQUAL(0x181u, got.back().id);  // the ordinary frame that came first, after them
}

TEST(BxCan, ErrorWarningAndErrorPassive) {
  start();
  fake.set_error_counters(100, 5);
  CHECK(fake.error_interrupt_pending());
  interrupts();
  CHECK_FALSE(fake.error_interrupt_pending());  // ERRI cleared
  hal::CanBusStatus s = can.status();
  CHECK(s.state == CanBusState::ErrorWarning);
  CHECK_EQUAL(100, int(s.tx_errors));
  CHECK_EQUAL(5, int(s.rx_errors));
  fake.set_error_counters(20, 130);
  interrupts();
  s = can.status();
  CHECK(s.state == CanBusState::ErrorPassive);
  CHECK_EQUAL(130, int(s.rx_errors));
  fake.set_error_counters(0, 0);
  CHECK(can.status().state == CanBusState::ErrorActive);
  CHECK_EQUAL(2u, can.counters().error_interrupts);
}

TEST(BxCan, BusErrorsAreCountedByTheirCode) {
  start();
  fake.bus_error(3);  // acknowledgment error
  interrupts();
  CHECK_EQUAL(1u, can.counters().bus_errors);
  CHECK_EQUAL(3, int(can.counters().last_error_code));
  CHECK_EQUAL(7u, fake.lec);  // re-armed to see the next one
  fake.bus_error(6);
  interrupts();
  CHECK_EQUAL(2u, can.counters().bus_errors);
  CHECK_EQUAL(6, int(can.counters().last_error_code));
}

TEST(BxCan, BusOffRefusesSendingUntilRecoveredAndTheHardwareClearsIt) {
  start();
  for (uint32_t i = 0; i < 5; ++i) CHECK(can.send(frame(0x300 + i, 1)) == CanResult::Ok);  // 3 + 2 queued
  fake.go_bus_off();
  interrupts();
  CHECK(can.status().state == CanBusState::BusOff);
  CHECK(can.send(frame(0x310, 1)) == CanResult::BusOff);
  CHECK_EQUAL(2u, can.counters().tx_flushed);
  for (const FakeBxCan::Mailbox& m : fake.mailbox) CHECK_FALSE(m.pending);  // aborted
  interrupts();
  CHECK_EQUAL(3u, can.counters().tx_aborted);
  CHECK_FALSE(fake.recessive_bits_passed());  // ABOM = 0: no recovery by itself
  CHECK(can.status().state == CanBusState::BusOff);
  CHECK(can.recover() == CanResult::Ok);
  CHECK(fake.on_bus());
  CHECK(can.status().state == CanBusState::BusOff);  // 128 × 11 recessive bits still to come
  CHECK(can.send(frame(0x311, 1)) == CanResult::BusOff);
  CHECK(fake.recessive_bits_passed());
  CHECK(can.status().state == CanBusState::ErrorActive);
  CHECK_EQUAL(0, int(can.status().tx_errors));
  CHECK(can.send(frame(0x312, 1)) == CanResult::Ok);
  drain_tx();
  CHECK_EQUAL(1u, fake.transmitted.size());  // nothing stale went out
  CHECK_EQUAL(0x312u, fake.transmitted[0].id);
}

TEST(BxCan, RecoverOnAHealthyBusDoesNothing) {
  start();
  const unsigned before = fake.accesses;
  CHECK(can.recover() == CanResult::Ok);
  CHECK(fake.accesses - before <= 1);  // one ESR read
  CHECK(fake.on_bus());
}
