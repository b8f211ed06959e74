// hal::CanBus on the STM32F407's bxCAN1 (RM0090, chapter "Controller area network (bxCAN)"),
// interrupt-driven, no heap, fixed capacities. Pins (PB8/PB9, PD0/PD1, ...), the CAN1 clock enable
// in RCC, the APB1 frequency and the NVIC (priorities, enabling CAN1_TX, CAN1_RX0, CAN1_RX1, CAN1_SCE)
// are the board's business: construct the driver once the CAN1 clock runs (the constructor touches no
// register), then call start(), then enable the four interrupts, whose handlers call
// on_tx_interrupt(), on_rx0_interrupt(), on_rx1_interrupt() and on_error_interrupt().
//
// Contexts and who owns what:
// - Thread mode (the context of App::poll()/tick()): every hal::CanBus method and start(). It owns the
//   two receive rings' tails, the transmit queue's head, the filter plan and the started flag.
// - CAN1_RX0 (on_rx0_interrupt): drains hardware FIFO 0 (the ordinary filters' frames) into the
//   receive ring, stamps each frame with the clock, and counts hardware overruns (FOVR0) and ring-full
//   drops; it owns the ring's head and those counters. Ring: kRxCapacity frames, single producer (this
//   interrupt), single consumer (receive()), lock-free with acquire/release indices.
// - CAN1_RX1 (on_rx1_interrupt): the same for hardware FIFO 1 (the priority filters' frames) and the
//   priority ring of kPriorityRxCapacity frames, with counters of its own (FOVR1, its ring's drops).
//   receive() empties the priority ring before it takes from the other.
// - CAN1_TX (on_tx_interrupt): clears RQCPx and moves queued frames into free mailboxes. The mailboxes
//   and the transmit queue's tail belong to whichever context "pumps": send() pumps too, so a thread
//   pump raises a flag, and a TX interrupt that preempts it leaves its pump to the thread, which runs
//   again after it (no interrupt masking, no lock; the interrupt never waits).
// - CAN1_SCE (on_error_interrupt): reads ESR (counts bus errors by LEC), clears ERRI/WKUI/SLAKI.
//
// Behaviour:
// - Bit timing: bxcan_timing.hpp, computed at compile time from the APB1 clock.
// - MCR: TXFP = 1 (mailboxes go out in request order, so frames leave in the order send() queued
//   them), ABOM = 0 (no automatic bus-off recovery), NART = 0 (automatic retransmission), RFLM = 0.
// - Filters: set_filters() programs CAN1's 14 banks (0..13; FMR.CAN2SB is left at its reset value,
//   14) inside filter-init mode (FMR.FINIT). Priority filters (hal::CanFilter::priority) get banks of
//   their own, assigned to FIFO 1 (FFA1R), the lowest-numbered ones; every other bank goes to FIFO 0.
//   A priority and an ordinary filter are never merged nor share a bank; where they overlap, RM0090's
//   filter order decides (32-bit before 16-bit scale, list before mask mode, then the lower bank,
//   i.e. the priority one among equals). 11-bit filters match standard data frames, others (id or
//   mask above 0x7FF) extended data frames, as in the SocketCAN port; exact identifiers (mask 0x7FF)
//   go four to a bank (16-bit list mode), masked ones two (16-bit mask mode); extended ones two exact
//   or one masked (32-bit). Count 0 accepts everything, RTR and extended
//   frames included. When the filters need more than 14 banks they are merged, never refused: the
//   pair whose merge (mask = m1 & m2 & ~(id1 ^ id2)) frees a bank and lets the fewest extra
//   identifiers through is merged first, again until they fit, so the hardware accepts a superset of
//   what was asked and the firmware ignores the rest (plan_filters(), FilterPlan::merges); merges stay
//   within one FIFO's filters.
// - Transmit: three mailboxes plus a queue of kTxQueueCapacity frames; send() returns Full when both
//   are full.
// - Bus state from ESR: BOFF → BusOff, EPVF → ErrorPassive, EWGF → ErrorWarning, else ErrorActive;
//   Stopped before a successful start(). TEC/REC from ESR, in the same reading.
// - Bus-off (chosen): send() returns BusOff and drops the software queue and aborts the pending
//   mailboxes (ABRQ): what was queued before bus-off is stale by the time the bus is back. recover()
//   then requests initialization mode and leaves it, after which the controller waits for 128 × 11
//   recessive bits; status() says BusOff (and send() refuses) until the hardware has cleared BOFF.
//   recover() when not started runs start().
// - Receive overruns (CanBusStatus::rx_overruns) = FOVR0 and FOVR1 events + both rings' full drops.
//   FOVRx is a flag, not a count: frames lost while it was already set count once (FOVIEx makes the
//   interrupt come at the first one).
//
// The driver is a template over the register block's type (BasicBxCan<Regs>): BxCan is it on the
// MCU's volatile block (bxcan.cpp instantiates it), and the host tests run the same code on a fake
// block whose registers answer like the hardware (tests/support/fake_bxcan.hpp). The bounded waits
// (INAK, SLAK, RFOMx) count register polls (kWaitPolls), so they need no clock.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <initializer_list>

#include "hal/can_bus.hpp"
#include "hal/clock.hpp"
#include "ports/stm32f4/bxcan_registers.hpp"
#include "ports/stm32f4/bxcan_timing.hpp"

namespace sixdof::stm32f4 {

constexpr unsigned kCan1FilterBanks = 14;  ///< banks 0..13 (FMR.CAN2SB = 14, the reset value)
constexpr size_t kMaxCanFilters = 64;      ///< set_filters() takes at most this many (Invalid above)

/// A transmit mailbox's registers, ready to be copied (TIR without TXRQ).
struct TxImage {
  uint32_t tir = 0, tdtr = 0, tdlr = 0, tdhr = 0;
};
/// A receive mailbox's registers as read in the interrupt, with the receive time.
struct RxImage {
  uint32_t rir = 0, rdtr = 0, rdlr = 0, rdhr = 0;
  uint64_t timestamp_us = 0;
};

/// The filter registers for CAN1's banks; the default accepts everything (bank 0, 32-bit mask 0).
struct FilterPlan {
  uint32_t fm1r = 0;   ///< list mode bits (banks 0..13)
  uint32_t fs1r = 1;   ///< 32-bit scale bits
  uint32_t ffa1r = 0;  ///< banks assigned to FIFO 1 (the priority filters')
  uint32_t fa1r = 1;   ///< active banks
  uint32_t fr[kCan1FilterBanks][2] = {};
  uint8_t banks = 1;   ///< banks in use
  uint8_t merges = 0;  ///< filters merged to fit (0: the hardware accepts exactly what was asked)
};

bool valid_frame(const hal::CanFrame& frame);  ///< dlc ≤ 8, id ≤ 0x7FF (0x1FFFFFFF when extended)
TxImage encode_frame(const hal::CanFrame& frame);
hal::CanFrame decode_frame(const RxImage& r);  ///< DLC above 8 reads as 8; bytes past the DLC are 0
/// The bank registers for `filters` (count 0: accept all); Invalid for count > kMaxCanFilters, a null
/// array with count > 0 or an id above 29 bits.
hal::CanResult plan_filters(const hal::CanFilter* filters, size_t count, FilterPlan* plan);
hal::CanBusState state_from_esr(uint32_t esr);

template <class Regs>
class BasicBxCan : public hal::CanBus {
 public:
  static constexpr size_t kRxCapacity = 64;         ///< receive ring (FIFO 0), frames (a power of two)
  static constexpr size_t kPriorityRxCapacity = 8;  ///< priority receive ring (FIFO 1), frames (a power of two)
  static constexpr size_t kTxQueueCapacity = 32;    ///< software transmit queue, frames (a power of two)
  static constexpr uint32_t kWaitPolls = 100000;    ///< bounded waits on INAK/SLAK: register reads (~ms)
  static constexpr uint32_t kReleasePolls = 256;    ///< bounded wait for RFOMx to clear
  static constexpr unsigned kRxDrainLimit = 16;     ///< frames per receive interrupt (it comes again)
  static_assert((kTxQueueCapacity & (kTxQueueCapacity - 1)) == 0, "capacities are powers of two");

  static constexpr uint32_t kInterrupts = bxcan::IER_FMPIE0 | bxcan::IER_FOVIE0 | bxcan::IER_FMPIE1 |
                                          bxcan::IER_FOVIE1 | bxcan::IER_TMEIE | bxcan::IER_ERRIE | bxcan::IER_EWGIE |
                                          bxcan::IER_EPVIE | bxcan::IER_BOFIE | bxcan::IER_LECIE;

  /// What happened since start(); each counter has one writer (the context named).
  struct Counters {
    uint32_t sent = 0;                    ///< TX interrupt: mailboxes completed with TXOK
    uint32_t tx_aborted = 0;              ///< TX interrupt: mailboxes completed without TXOK (aborted)
    uint32_t tx_full = 0;                 ///< thread: send() returned Full
    uint32_t tx_flushed = 0;              ///< thread: queued frames dropped at bus-off
    uint32_t received = 0;                ///< RX0 interrupt: frames put into the ring
    uint32_t fifo_overruns = 0;           ///< RX0 interrupt: FOVR0 seen
    uint32_t ring_drops = 0;              ///< RX0 interrupt: frames dropped because the ring was full
    uint32_t priority_received = 0;       ///< RX1 interrupt: frames put into the priority ring
    uint32_t priority_fifo_overruns = 0;  ///< RX1 interrupt: FOVR1 seen
    uint32_t priority_ring_drops = 0;     ///< RX1 interrupt: frames dropped because the priority ring was full
    uint32_t bus_errors = 0;              ///< SCE interrupt: a new error code in ESR.LEC
    uint32_t error_interrupts = 0;        ///< SCE interrupt: calls
    uint8_t last_error_code = 0;          ///< SCE interrupt: the last LEC (1 stuff … 6 CRC)
  };

  BasicBxCan(Regs& regs, BitTiming timing, const hal::Clock* clock = nullptr)
      : regs_(&regs), timing_(timing), clock_(clock) {}
  BasicBxCan(const BasicBxCan&) = delete;
  BasicBxCan& operator=(const BasicBxCan&) = delete;
  ~BasicBxCan() = default;

  /// Leaves sleep, enters initialization mode (bounded wait on INAK), sets MCR (TXFP, no ABOM, no
  /// NART) and BTR, programs the filters (those of an earlier set_filters(), else accept all), enables
  /// the interrupts and enters normal mode (bounded wait). Error on a timeout (the controller is left
  /// in initialization mode), Invalid for an invalid timing.
  hal::CanResult start() {
    using namespace bxcan;
    if (!valid(timing_)) return hal::CanResult::Invalid;
    started_ = false;
    regs_->IER = 0u;
    if (!request_init()) return hal::CanResult::Error;
    regs_->MCR = (uint32_t(regs_->MCR) & MCR_DBF) | MCR_INRQ | MCR_TXFP;
    regs_->BTR = btr_value(timing_);
    regs_->TSR = TSR_ABRQ(0) | TSR_ABRQ(1) | TSR_ABRQ(2) | TSR_RQCP_ALL;  // nothing of an earlier run
    regs_->RF0R = RFR_FULL | RFR_FOVR;
    regs_->RF1R = RFR_FULL | RFR_FOVR;
    rx_.clear();
    priority_rx_.clear();
    tx_head_.store(0, std::memory_order_relaxed);
    tx_tail_.store(0, std::memory_order_relaxed);
    pumping_.store(false);
    pump_deferred_.store(false);
    counters_.reset();
    write_filters(plan_);
    regs_->IER = kInterrupts;
    if (!leave_init()) {
      regs_->IER = 0u;
      regs_->MCR = uint32_t(regs_->MCR) | MCR_INRQ;
      return hal::CanResult::Error;
    }
    started_ = true;
    return hal::CanResult::Ok;
  }

  /// CAN1_RX0_IRQHandler: FIFO 0 into the receive ring.
  void on_rx0_interrupt() {
    drain(regs_->RF0R, regs_->rx[0], rx_, counters_.fifo_overruns, counters_.ring_drops, counters_.received);
  }
  /// CAN1_RX1_IRQHandler: FIFO 1 (the priority filters') into the priority ring.
  void on_rx1_interrupt() {
    drain(regs_->RF1R, regs_->rx[1], priority_rx_, counters_.priority_fifo_overruns, counters_.priority_ring_drops,
          counters_.priority_received);
  }

  /// CAN1_TX_IRQHandler.
  void on_tx_interrupt() {
    using namespace bxcan;
    const uint32_t tsr = regs_->TSR;
    const uint32_t done = tsr & TSR_RQCP_ALL;
    if (done != 0) {
      regs_->TSR = done;  // write 1 to clear: RQCPx, TXOKx, ALSTx, TERRx of those mailboxes only
      for (unsigned m = 0; m < 3; ++m) {
        if ((tsr & TSR_RQCP(m)) == 0) continue;
        bump((tsr & TSR_TXOK(m)) != 0 ? counters_.sent : counters_.tx_aborted);
      }
    }
    if (pumping_.load()) {
      pump_deferred_.store(true);  // the thread is loading mailboxes; it pumps again when done
    } else {
      pump();
    }
  }

  /// CAN1_SCE_IRQHandler.
  void on_error_interrupt() {
    using namespace bxcan;
    const uint32_t esr = regs_->ESR;
    bump(counters_.error_interrupts);
    const uint32_t lec = (esr & ESR_LEC_MASK) >> ESR_LEC_SHIFT;
    if (lec >= 1 && lec <= 6) {
      bump(counters_.bus_errors);
      counters_.last_error_code.store(uint8_t(lec), std::memory_order_relaxed);
      regs_->ESR = ESR_LEC_MASK;  // LEC = 7: the hardware overwrites it at the next error (or success)
    }
    regs_->MSR = MSR_ERRI | MSR_WKUI | MSR_SLAKI;  // write 1 to clear
  }

  hal::CanResult send(const hal::CanFrame& frame) override {
    if (!valid_frame(frame)) return hal::CanResult::Invalid;
    if (!started_) return hal::CanResult::Error;
    if ((uint32_t(regs_->ESR) & bxcan::ESR_BOFF) != 0) {
      flush_tx();
      return hal::CanResult::BusOff;
    }
    const uint32_t head = tx_head_.load(std::memory_order_relaxed);
    if (head - tx_tail_.load(std::memory_order_acquire) >= kTxQueueCapacity) {
      pump_from_thread();  // a mailbox may have completed without its interrupt having run yet
      if (head - tx_tail_.load(std::memory_order_acquire) >= kTxQueueCapacity) {
        bump(counters_.tx_full);
        return hal::CanResult::Full;
      }
    }
    txq_[head & (kTxQueueCapacity - 1)] = encode_frame(frame);
    tx_head_.store(head + 1, std::memory_order_release);
    pump_from_thread();
    return hal::CanResult::Ok;
  }

  /// The priority ring's frames first, then the other ring's.
  hal::CanResult receive(hal::CanFrame* frame) override {
    if (frame == nullptr) return hal::CanResult::Invalid;
    RxImage image;
    if (!priority_rx_.take(&image) && !rx_.take(&image)) return hal::CanResult::Empty;
    *frame = decode_frame(image);
    return hal::CanResult::Ok;
  }

  hal::CanBusStatus status() const override {
    const uint32_t esr = regs_->ESR;
    hal::CanBusStatus s;
    s.state = started_ ? state_from_esr(esr) : hal::CanBusState::Stopped;
    s.tx_errors = uint8_t(esr >> bxcan::ESR_TEC_SHIFT);
    s.rx_errors = uint8_t(esr >> bxcan::ESR_REC_SHIFT);
    s.rx_overruns = 0;
    for (const std::atomic<uint32_t>* c : {&counters_.fifo_overruns, &counters_.ring_drops,
                                           &counters_.priority_fifo_overruns, &counters_.priority_ring_drops}) {
      s.rx_overruns += c->load(std::memory_order_relaxed);
    }
    return s;
  }

  /// Programs the banks now (the CAN1 clock must run) and keeps them for start().
  hal::CanResult set_filters(const hal::CanFilter* filters, size_t count) override {
    FilterPlan plan;
    const hal::CanResult r = plan_filters(filters, count, &plan);
    if (r != hal::CanResult::Ok) return r;
    plan_ = plan;
    write_filters(plan_);
    return hal::CanResult::Ok;
  }

  /// Bus-off: flushes the transmit side, enters and leaves initialization mode (the controller then
  /// waits for 128 × 11 recessive bits before BOFF clears). Not bus-off: Ok, nothing done. Not started:
  /// start().
  hal::CanResult recover() override {
    if (!started_) return start();
    if ((uint32_t(regs_->ESR) & bxcan::ESR_BOFF) == 0) return hal::CanResult::Ok;
    flush_tx();
    if (!request_init() || !leave_init()) return hal::CanResult::Error;
    return hal::CanResult::Ok;
  }

  Counters counters() const {
    Counters c;
    c.sent = counters_.sent.load(std::memory_order_relaxed);
    c.tx_aborted = counters_.tx_aborted.load(std::memory_order_relaxed);
    c.tx_full = counters_.tx_full.load(std::memory_order_relaxed);
    c.tx_flushed = counters_.tx_flushed.load(std::memory_order_relaxed);
    c.received = counters_.received.load(std::memory_order_relaxed);
    c.fifo_overruns = counters_.fifo_overruns.load(std::memory_order_relaxed);
    c.ring_drops = counters_.ring_drops.load(std::memory_order_relaxed);
    c.priority_received = counters_.priority_received.load(std::memory_order_relaxed);
    c.priority_fifo_overruns = counters_.priority_fifo_overruns.load(std::memory_order_relaxed);
    c.priority_ring_drops = counters_.priority_ring_drops.load(std::memory_order_relaxed);
    c.bus_errors = counters_.bus_errors.load(std::memory_order_relaxed);
    c.error_interrupts = counters_.error_interrupts.load(std::memory_order_relaxed);
    c.last_error_code = counters_.last_error_code.load(std::memory_order_relaxed);
    return c;
  }
  const FilterPlan& filter_plan() const { return plan_; }
  const BitTiming& timing() const { return timing_; }
  bool started() const { return started_; }

 private:
  struct AtomicCounters {
    std::atomic<uint32_t> sent{0}, tx_aborted{0}, tx_full{0}, tx_flushed{0}, received{0}, fifo_overruns{0},
        ring_drops{0}, priority_received{0}, priority_fifo_overruns{0}, priority_ring_drops{0}, bus_errors{0},
        error_interrupts{0};
    std::atomic<uint8_t> last_error_code{0};
    void reset() {
      for (std::atomic<uint32_t>* c :
           {&sent, &tx_aborted, &tx_full, &tx_flushed, &received, &fifo_overruns, &ring_drops, &priority_received,
            &priority_fifo_overruns, &priority_ring_drops, &bus_errors, &error_interrupts}) {
        c->store(0, std::memory_order_relaxed);
      }
      last_error_code.store(0, std::memory_order_relaxed);
    }
  };

  // A receive ring: head written by its RX interrupt, tail by receive(); free-running indices.
  template <size_t N>
  struct RxRing {
    static_assert((N & (N - 1)) == 0, "a power of two");
    std::atomic<uint32_t> head{0}, tail{0};
    RxImage slot[N];
    void clear() {
      head.store(0, std::memory_order_relaxed);
      tail.store(0, std::memory_order_relaxed);
    }
    bool put(const RxImage& image) {  // the interrupt
      const uint32_t h = head.load(std::memory_order_relaxed);
      if (h - tail.load(std::memory_order_acquire) >= N) return false;
      slot[h & (N - 1)] = image;
      head.store(h + 1, std::memory_order_release);
      return true;
    }
    bool take(RxImage* image) {  // the thread
      const uint32_t t = tail.load(std::memory_order_relaxed);
      if (t == head.load(std::memory_order_acquire)) return false;
      *image = slot[t & (N - 1)];
      tail.store(t + 1, std::memory_order_release);
      return true;
    }
  };

  // One receive interrupt: moves up to kRxDrainLimit frames from a hardware FIFO (its RFxR and output
  // mailbox) into `ring`, stamped with the clock; counts FOVRx and the frames the full ring drops.
  template <class Rfr, class Mailbox, size_t N>
  void drain(Rfr& rfr, Mailbox& mailbox, RxRing<N>& ring, std::atomic<uint32_t>& overruns, std::atomic<uint32_t>& drops,
             std::atomic<uint32_t>& received) {
    using namespace bxcan;
    for (unsigned i = 0; i < kRxDrainLimit; ++i) {
      const uint32_t rf = rfr;
      const uint32_t flags = rf & (RFR_FULL | RFR_FOVR);
      if (rf & RFR_FOVR) bump(overruns);
      if ((rf & RFR_FMP_MASK) == 0) {
        if (flags != 0) rfr = flags;
        return;
      }
      RxImage image;
      image.rir = mailbox.RIR;
      image.rdtr = mailbox.RDTR;
      image.rdlr = mailbox.RDLR;
      image.rdhr = mailbox.RDHR;
      image.timestamp_us = clock_ != nullptr ? clock_->now_us() : 0u;
      bump(ring.put(image) ? received : drops);
      rfr = RFR_RFOM | flags;  // release the output mailbox (FULLx/FOVRx cleared with it)
      uint32_t polls = 0;
      while ((uint32_t(rfr) & RFR_RFOM) != 0) {
        if (++polls >= kReleasePolls) return;  // not released yet: the pending interrupt brings us back
      }
    }
  }

  // One writer per counter: a load and a store, no read-modify-write instruction needed.
  static void bump(std::atomic<uint32_t>& c) {
    c.store(c.load(std::memory_order_relaxed) + 1u, std::memory_order_relaxed);
  }

  // Requests initialization mode (and leaves sleep): INAK = 1, SLAK = 0 within kWaitPolls reads.
  bool request_init() {
    using namespace bxcan;
    regs_->MCR = (uint32_t(regs_->MCR) & ~MCR_SLEEP) | MCR_INRQ;
    return wait_msr(MSR_INAK);
  }
  // Requests normal mode: INAK = 0 once the controller has seen 11 recessive bits.
  bool leave_init() {
    using namespace bxcan;
    regs_->MCR = uint32_t(regs_->MCR) & ~(MCR_INRQ | MCR_SLEEP);
    return wait_msr(0u);
  }
  bool wait_msr(uint32_t expected) const {
    for (uint32_t i = 0; i < kWaitPolls; ++i) {
      if ((uint32_t(regs_->MSR) & (bxcan::MSR_INAK | bxcan::MSR_SLAK)) == expected) return true;
    }
    return false;
  }

  void write_filters(const FilterPlan& plan) {
    using namespace bxcan;
    constexpr uint32_t ours = (1u << kCan1FilterBanks) - 1u;
    regs_->FMR = uint32_t(regs_->FMR) | FMR_FINIT;
    regs_->FA1R = uint32_t(regs_->FA1R) & ~ours;
    regs_->FM1R = (uint32_t(regs_->FM1R) & ~ours) | plan.fm1r;
    regs_->FS1R = (uint32_t(regs_->FS1R) & ~ours) | plan.fs1r;
    regs_->FFA1R = (uint32_t(regs_->FFA1R) & ~ours) | plan.ffa1r;  // priority banks to FIFO 1
    for (unsigned b = 0; b < plan.banks && b < kCan1FilterBanks; ++b) {
      regs_->bank[b].FR1 = plan.fr[b][0];
      regs_->bank[b].FR2 = plan.fr[b][1];
    }
    regs_->FA1R = (uint32_t(regs_->FA1R) & ~ours) | plan.fa1r;
    regs_->FMR = uint32_t(regs_->FMR) & ~FMR_FINIT;
  }

  // Loads queued frames into the free mailboxes, oldest first. Runs in one context at a time: the TX
  // interrupt, or the thread with pumping_ raised.
  void pump() {
    using namespace bxcan;
    uint32_t tail = tx_tail_.load(std::memory_order_relaxed);
    const uint32_t head = tx_head_.load(std::memory_order_acquire);
    if (tail == head) return;
    if ((uint32_t(regs_->ESR) & ESR_BOFF) != 0) return;  // send() or recover() drops them
    const uint32_t tsr = regs_->TSR;
    for (unsigned m = 0; m < 3 && tail != head; ++m) {
      if ((tsr & TSR_TME(m)) == 0) continue;
      const TxImage& image = txq_[tail & (kTxQueueCapacity - 1)];
      auto& mailbox = regs_->tx[m];
      mailbox.TDTR = image.tdtr;
      mailbox.TDLR = image.tdlr;
      mailbox.TDHR = image.tdhr;
      mailbox.TIR = image.tir | IR_TXRQ;  // last: the request
      ++tail;
    }
    tx_tail_.store(tail, std::memory_order_release);
  }

  void pump_from_thread() {
    do {
      pumping_.store(true);
      pump();
      pumping_.store(false);
    } while (pump_deferred_.exchange(false));
  }

  // Bus-off: drops the queue and aborts the pending mailboxes (thread).
  void flush_tx() {
    using namespace bxcan;
    pumping_.store(true);
    const uint32_t head = tx_head_.load(std::memory_order_relaxed);
    const uint32_t tail = tx_tail_.load(std::memory_order_relaxed);
    if (head != tail) {
      counters_.tx_flushed.store(counters_.tx_flushed.load(std::memory_order_relaxed) + (head - tail),
                                 std::memory_order_relaxed);
      tx_tail_.store(head, std::memory_order_release);
    }
    const uint32_t tsr = regs_->TSR;
    uint32_t abort = 0;
    for (unsigned m = 0; m < 3; ++m) {
      if ((tsr & TSR_TME(m)) == 0) abort |= TSR_ABRQ(m);
    }
    if (abort != 0) regs_->TSR = abort;
    pumping_.store(false);
    pump_deferred_.store(false);  // the queue is empty: nothing left to pump
  }

  Regs* regs_;
  BitTiming timing_;
  const hal::Clock* clock_;
  bool started_ = false;  // thread
  FilterPlan plan_;       // thread

  RxRing<kRxCapacity> rx_;                   // FIFO 0's frames
  RxRing<kPriorityRxCapacity> priority_rx_;  // FIFO 1's frames: the priority filters'

  // Transmit queue: head written by send(), tail by the pumping context.
  std::atomic<uint32_t> tx_head_{0}, tx_tail_{0};
  TxImage txq_[kTxQueueCapacity];
  std::atomic<bool> pumping_{false};        // the thread is in pump() or flush_tx()
  std::atomic<bool> pump_deferred_{false};  // a TX interrupt came meanwhile and left its pump to the thread
  AtomicCounters counters_;
};

/// bxCAN1 of the MCU: `BxCan can1(*reinterpret_cast<BxCanRegisters*>(kCan1Base), timing, &clock);`
class BxCan final : public BasicBxCan<BxCanRegisters> {
 public:
  BxCan(BxCanRegisters& regs, BitTiming timing, const hal::Clock* clock = nullptr)
      : BasicBxCan<BxCanRegisters>(regs, timing, clock) {}
};

extern template class BasicBxCan<BxCanRegisters>;  // bxcan.cpp

}  // namespace sixdof::stm32f4
