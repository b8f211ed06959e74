// A fake bxCAN (RM0090) for the host tests of ports/stm32f4/bxcan: a register block of the driver's
// layout whose registers answer like the hardware for what the driver uses. Every access goes to
// FakeBxCan::read()/write() by its RM0090 offset, so a register at a wrong offset, a bit in the wrong
// place, a write-1-to-clear register written with read-modify-write, or a register written when the
// hardware ignores it (BTR outside initialization mode, a pending mailbox, filter registers outside
// filter-init mode) shows: the first as wrong behaviour, the others in `violations`.
//
// Modelled: initialization/sleep/normal modes (INAK, SLAK), with switches for a controller that never
// acknowledges; three transmit mailboxes (TME, RQCP, TXOK, TXRQ, ABRQ, CODE) and a transmit step that
// completes the requested mailboxes in request order (TXFP = 1) or by identifier (TXFP = 0); receive
// FIFOs 0 and 1 (three messages each, FMP, FULL, FOVR, RFOM, RFLM); the acceptance filters as RM0090 describes
// them (16-/32-bit scale, mask/list mode, FIFO assignment, activation, FINIT, CAN2SB); ESR (error
// counters, EWGF/EPVF/BOFF, LEC) with ERRI; bus-off and its recovery (ABOM, or leaving initialization
// mode), completed when the test says 128 × 11 recessive bits have passed. Time stamps, time-triggered
// mode, sleep wake-up and loop-back are not modelled.
//
// The tests are single-threaded: an interrupt is the test calling the driver's handler, and
// `on_access` lets a test run one in the middle of the driver's own register accesses (preemption).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <functional>
#include <string>
#include <vector>

#include "hal/can_bus.hpp"
#include "ports/stm32f4/bxcan_registers.hpp"

namespace sixdof::test {

class FakeBxCan;

/// One register of the fake block: 4 bytes, like the hardware's, so that the block has its layout.
struct FakeReg {
  uint32_t storage_;  // unused: the value lives in FakeBxCan
  FakeReg() = default;
  FakeReg(const FakeReg&) = delete;
  FakeReg& operator=(const FakeReg&) = delete;
  operator uint32_t() const;
  FakeReg& operator=(uint32_t value);
};
static_assert(sizeof(FakeReg) == 4, "a fake register has the size of a hardware one");

using FakeBxCanRegisters = stm32f4::BxCanRegisterBlock<FakeReg>;
static_assert(sizeof(FakeBxCanRegisters) == sizeof(stm32f4::BxCanRegisters), "same layout");

class FakeBxCan {
 public:
  enum class Delivery { NotOnBus, Rejected, Fifo0, Fifo1, Overrun };

  struct Mailbox {
    uint32_t tir = 0, tdtr = 0, tdlr = 0, tdhr = 0;
    bool pending = false, rqcp = false, txok = false;
    uint64_t order = 0;  // request order
  };
  struct RxMessage {
    uint32_t rir = 0, rdtr = 0, rdlr = 0, rdhr = 0;
  };
  /// A receive FIFO: its three messages and the FULL and FOVR flags of its RFxR.
  struct RxFifo {
    std::deque<RxMessage> messages;
    bool full = false, overrun = false;
  };
  struct Access {
    uint32_t offset;
    bool write;
    uint32_t value;
  };

  FakeBxCanRegisters regs;  ///< what the driver is given

  // Switches.
  bool acknowledge_init = true;    ///< INAK sets when INRQ is set
  bool acknowledge_normal = true;  ///< INAK clears when INRQ clears (the bus was seen idle)
  /// Called after every register access the driver makes (not while it runs: no recursion).
  std::function<void(const Access&)> on_access;

  // Hardware state (tests may read it; write it only through the methods below).
  uint32_t mcr = 0x00010002u;  // reset value: SLEEP, DBF
  bool inak = false, slak = true;
  uint32_t msr_flags = 0;  // ERRI, WKUI, SLAKI
  Mailbox mailbox[3];
  RxFifo rx[2];  ///< FIFO 0 and FIFO 1
  uint32_t ier = 0;
  uint32_t btr = 0x01230000u;
  unsigned tec = 0, rec = 0, lec = 0;
  bool bus_off = false, recovery_requested = false;
  uint32_t fmr = 0x2A1C0E01u;  // FINIT, CAN2SB = 14
  uint32_t fm1r = 0, fs1r = 0, ffa1r = 0, fa1r = 0;
  uint32_t fr[28][2] = {};

  // Records.
  std::vector<hal::CanFrame> transmitted;  ///< decoded by the fake from the mailbox registers
  std::vector<Mailbox> transmitted_raw;
  std::vector<std::string> violations;
  unsigned accesses = 0;

  FakeBxCan() {
    previous_ = current();
    current() = this;
  }
  ~FakeBxCan() { current() = previous_; }
  FakeBxCan(const FakeBxCan&) = delete;
  FakeBxCan& operator=(const FakeBxCan&) = delete;

  static FakeBxCan*& current() {
    static FakeBxCan* fake = nullptr;
    return fake;
  }

  bool on_bus() const { return !inak && !slak; }
  bool filters_initializing() const { return (fmr & 1u) != 0; }
  unsigned can1_banks() const {
    const unsigned sb = (fmr >> 8) & 0x3Fu;
    return sb > 28 ? 28 : sb;
  }

  // ---- the bus side -------------------------------------------------------------------------------

  /// Completes up to `n` requested mailboxes as a successful transmission each, in the order the
  /// hardware would pick them; returns how many. Nothing goes out off the bus or in bus-off.
  size_t transmit(size_t n = 3) {
    size_t done = 0;
    while (done < n && on_bus() && !bus_off) {
      int pick = -1;
      for (int m = 0; m < 3; ++m) {
        if (!mailbox[m].pending) continue;
        if (pick < 0 || before(mailbox[m], mailbox[pick])) pick = m;
      }
      if (pick < 0) break;
      Mailbox& mb = mailbox[pick];
      transmitted.push_back(decode_tx(mb));
      transmitted_raw.push_back(mb);
      mb.pending = false;
      mb.tir &= ~1u;
      mb.rqcp = mb.txok = true;
      ++done;
    }
    return done;
  }

  /// Which FIFO the filters send `frame` to (Rejected when none accepts it), without receiving it.
  Delivery accepts(const hal::CanFrame& f) const {
    if (!on_bus() || filters_initializing()) return Delivery::NotOnBus;
    const uint32_t w32 = f.extended ? (f.id << 3) | 4u | (f.rtr ? 2u : 0u) : (f.id << 21) | (f.rtr ? 2u : 0u);
    const uint32_t w16 = f.extended ? (((f.id >> 18) & 0x7FFu) << 5) | (f.rtr ? 0x10u : 0u) | 8u | ((f.id >> 15) & 7u)
                                    : (f.id << 5) | (f.rtr ? 0x10u : 0u);
    for (unsigned b = 0; b < can1_banks(); ++b) {
      if (!(fa1r & (1u << b))) continue;
      const bool list = fm1r & (1u << b), scale32 = fs1r & (1u << b);
      const uint32_t r1 = fr[b][0], r2 = fr[b][1];
      bool match = false;
      if (scale32) {
        match = list ? (((w32 ^ r1) & ~1u) == 0 || ((w32 ^ r2) & ~1u) == 0) : ((w32 ^ r1) & r2 & ~1u) == 0;
      } else if (list) {
        match = w16 == (r1 & 0xFFFFu) || w16 == (r1 >> 16) || w16 == (r2 & 0xFFFFu) || w16 == (r2 >> 16);
      } else {
        match = ((w16 ^ r1) & (r1 >> 16) & 0xFFFFu) == 0 || ((w16 ^ r2) & (r2 >> 16) & 0xFFFFu) == 0;
      }
      if (match) return (ffa1r & (1u << b)) ? Delivery::Fifo1 : Delivery::Fifo0;
    }
    return Delivery::Rejected;
  }

  /// A frame on the bus: filtered, then stored in its FIFO (or lost to an overrun).
  Delivery deliver(const hal::CanFrame& f) {
    const Delivery d = accepts(f);
    if (d != Delivery::Fifo0 && d != Delivery::Fifo1) return d;
    RxFifo& fifo = rx[d == Delivery::Fifo1 ? 1 : 0];
    RxMessage m;
    m.rir = f.extended ? (f.id << 3) | 4u : f.id << 21;
    if (f.rtr) m.rir |= 2u;
    m.rdtr = f.dlc & 0xFu;
    for (int i = 0; i < 4; ++i) m.rdlr |= uint32_t(f.data[i]) << (8 * i);
    for (int i = 0; i < 4; ++i) m.rdhr |= uint32_t(f.data[4 + i]) << (8 * i);
    if (fifo.messages.size() == 3) {
      fifo.overrun = true;
      if (!(mcr & 8u)) fifo.messages.back() = m;  // RFLM = 0: the last message is overwritten
      return Delivery::Overrun;
    }
    fifo.messages.push_back(m);
    if (fifo.messages.size() == 3) fifo.full = true;
    return d;
  }

  /// Sets the error counters as the bus would; flags and ERRI follow.
  void set_error_counters(unsigned transmit_errors, unsigned receive_errors) {
    const uint32_t before = esr_flags();
    tec = transmit_errors;
    rec = receive_errors;
    raise_errors(before);
  }
  /// TEC passed 255.
  void go_bus_off() {
    const uint32_t before = esr_flags();
    bus_off = true;
    recovery_requested = false;
    tec = 255;
    raise_errors(before);
  }
  /// 128 × 11 recessive bits have passed: a bus-off controller whose recovery was started (ABOM, or
  /// initialization mode entered and left) becomes error-active. True when it did.
  bool recessive_bits_passed() {
    if (!bus_off || !(recovery_requested || (mcr & 0x40u)) || !on_bus()) return false;
    bus_off = false;
    tec = rec = 0;
    return true;
  }
  /// An error on the bus with last error code `code` (1..6).
  void bus_error(unsigned code) {
    lec = code & 7u;
    if (ier & (1u << 11)) msr_flags |= 4u;  // LECIE → ERRI
  }

  /// FIFO `n`'s interrupt (CAN1_RX0 or CAN1_RX1): FMPIEn, FFIEn, FOVIEn at IER bits 1-3 (n = 0), 4-6 (n = 1).
  bool rx_interrupt_pending(int n) const {
    const RxFifo& f = rx[n];
    const uint32_t e = ier >> (3 * n);
    return ((e & 2u) && !f.messages.empty()) || ((e & 4u) && f.full) || ((e & 8u) && f.overrun);
  }
  bool tx_interrupt_pending() const {
    if (!(ier & 1u)) return false;
    for (const Mailbox& m : mailbox) {
      if (m.rqcp) return true;
    }
    return false;
  }
  bool error_interrupt_pending() const { return (ier & (1u << 15)) && (msr_flags & 4u); }

  // ---- register accesses --------------------------------------------------------------------------

  uint32_t offset_of(const FakeReg* r) const {
    return uint32_t(reinterpret_cast<const char*>(r) - reinterpret_cast<const char*>(&regs));
  }

  uint32_t read(uint32_t offset) {
    const uint32_t v = read_register(offset);
    after_access(Access{offset, false, v});
    return v;
  }
  void write(uint32_t offset, uint32_t value) {
    write_register(offset, value);
    after_access(Access{offset, true, value});
  }

 private:
  FakeBxCan* previous_ = nullptr;
  uint64_t requests_ = 0;
  bool in_hook_ = false;

  void after_access(const Access& a) {
    ++accesses;
    if (on_access && !in_hook_) {
      in_hook_ = true;
      on_access(a);
      in_hook_ = false;
    }
  }

  void violation(const std::string& what) { violations.push_back(what); }

  static std::string hex(uint32_t v) {
    char b[16];
    std::snprintf(b, sizeof b, "0x%03X", v);
    return b;
  }

  bool before(const Mailbox& a, const Mailbox& b) const {
    if (mcr & 4u) return a.order < b.order;  // TXFP: request order
    // by identifier: the lower identifier first (as on the bus), then the lower mailbox number
    const uint32_t ia = (a.tir & 4u) ? a.tir >> 3 : (a.tir >> 21) << 18;
    const uint32_t ib = (b.tir & 4u) ? b.tir >> 3 : (b.tir >> 21) << 18;
    return ia < ib;
  }

  static hal::CanFrame decode_tx(const Mailbox& m) {
    hal::CanFrame f;
    f.extended = (m.tir & 4u) != 0;
    f.rtr = (m.tir & 2u) != 0;
    f.id = f.extended ? m.tir >> 3 : m.tir >> 21;
    f.dlc = uint8_t(m.tdtr & 0xFu);
    for (int i = 0; i < 4; ++i) f.data[i] = uint8_t(m.tdlr >> (8 * i));
    for (int i = 0; i < 4; ++i) f.data[4 + i] = uint8_t(m.tdhr >> (8 * i));
    return f;
  }

  uint32_t esr_flags() const {
    uint32_t f = 0;
    if (tec >= 96 || rec >= 96) f |= 1u;
    if (tec > 127 || rec > 127) f |= 2u;
    if (bus_off) f |= 4u | 2u | 1u;
    return f;
  }
  void raise_errors(uint32_t before) {
    const uint32_t rising = esr_flags() & ~before;
    if (((rising & 1u) && (ier & (1u << 8))) || ((rising & 2u) && (ier & (1u << 9))) ||
        ((rising & 4u) && (ier & (1u << 10)))) {
      msr_flags |= 4u;  // ERRI
    }
  }

  void update_mode() {
    const bool inrq = mcr & 1u, sleep = mcr & 2u;
    if (inrq) {
      if (acknowledge_init) {
        inak = true;
        slak = false;
      }
    } else if (sleep) {
      inak = false;
      slak = true;
    } else if (acknowledge_normal) {
      if (inak && bus_off) recovery_requested = true;  // left initialization mode in bus-off
      inak = false;
      slak = false;
    }
  }

  uint32_t read_register(uint32_t o) {
    if (o == 0x000) return mcr;
    if (o == 0x004) return (inak ? 1u : 0u) | (slak ? 2u : 0u) | msr_flags | (1u << 11);
    if (o == 0x008) return tsr();
    if (o == 0x00C || o == 0x010) {  // RF0R, RF1R
      const RxFifo& f = rx[(o - 0x00C) / 4];
      return uint32_t(f.messages.size()) | (f.full ? 8u : 0u) | (f.overrun ? 16u : 0u);
    }
    if (o == 0x014) return ier;
    if (o == 0x018) return esr_flags() | (lec << 4) | ((tec > 255 ? 255 : tec) << 16) | ((rec > 255 ? 255 : rec) << 24);
    if (o == 0x01C) return btr;
    if (o >= 0x180 && o < 0x1B0) {
      const Mailbox& m = mailbox[(o - 0x180) / 16];
      const uint32_t r = o & 0xFu;
      return r == 0 ? (m.tir & ~1u) | (m.pending ? 1u : 0u) : r == 4 ? m.tdtr : r == 8 ? m.tdlr : m.tdhr;
    }
    if (o >= 0x1B0 && o < 0x1D0) {  // the output mailboxes of FIFO 0 and FIFO 1
      const unsigned n = (o - 0x1B0) / 16;
      if (rx[n].messages.empty()) {
        violation("FIFO " + std::to_string(n) + " mailbox read while FIFO " + std::to_string(n) + " is empty");
        return 0xDEADBEEFu;
      }
      const RxMessage& m = rx[n].messages.front();
      const uint32_t r = o & 0xFu;
      return r == 0 ? m.rir : r == 4 ? m.rdtr : r == 8 ? m.rdlr : m.rdhr;
    }
    if (o == 0x200) return fmr;
    if (o == 0x204) return fm1r;
    if (o == 0x20C) return fs1r;
    if (o == 0x214) return ffa1r;
    if (o == 0x21C) return fa1r;
    if (o >= 0x240 && o < 0x320) return fr[(o - 0x240) / 8][(o / 4) & 1u];
    violation("read of unused offset " + hex(o));
    return 0;
  }

  uint32_t tsr() const {
    uint32_t v = 0;
    int code = -1;
    for (unsigned m = 0; m < 3; ++m) {
      const Mailbox& mb = mailbox[m];
      if (mb.rqcp) v |= 1u << (8 * m);
      if (mb.txok) v |= 2u << (8 * m);
      if (!mb.pending) {
        v |= 1u << (26 + m);
        if (code < 0) code = int(m);
      }
    }
    return v | (uint32_t(code < 0 ? 0 : code) << 24);
  }

  void write_register(uint32_t o, uint32_t v) {
    if (o == 0x000) {
      if (v & (1u << 15)) violation("MCR.RESET written");
      mcr = v & 0x000100FFu;
      update_mode();
    } else if (o == 0x004) {
      msr_flags &= ~(v & 0x1Cu);  // ERRI, WKUI, SLAKI: write 1 to clear
    } else if (o == 0x008) {
      for (unsigned m = 0; m < 3; ++m) {
        Mailbox& mb = mailbox[m];
        if (v & (1u << (8 * m))) mb.rqcp = mb.txok = false;
        if ((v & (0x80u << (8 * m))) && mb.pending) {  // ABRQ
          mb.pending = false;
          mb.tir &= ~1u;
          mb.rqcp = true;
          mb.txok = false;
        }
      }
    } else if (o == 0x00C || o == 0x010) {  // RF0R, RF1R
      RxFifo& f = rx[(o - 0x00C) / 4];
      if (v & 8u) f.full = false;
      if (v & 16u) f.overrun = false;
      if ((v & 32u) && !f.messages.empty())
        f.messages.pop_front();  // RFOM: released at once (FULL stays until cleared)
    } else if (o == 0x014) {
      ier = v;
    } else if (o == 0x018) {
      if (v & ~0x70u) violation("ESR: read-only bits written");
      lec = (v >> 4) & 7u;
    } else if (o == 0x01C) {
      if (!inak) violation("BTR written outside initialization mode");
      btr = v;
    } else if (o >= 0x180 && o < 0x1B0) {
      Mailbox& m = mailbox[(o - 0x180) / 16];
      if (m.pending) {
        violation("write to pending mailbox " + std::to_string((o - 0x180) / 16) + " at " + hex(o));
        return;
      }
      const uint32_t r = o & 0xFu;
      if (r == 0) {
        m.tir = v & ~1u;
        if (v & 1u) {
          m.pending = true;
          m.rqcp = m.txok = false;  // a new request
          m.order = ++requests_;
        }
      } else if (r == 4) {
        m.tdtr = v;
      } else if (r == 8) {
        m.tdlr = v;
      } else {
        m.tdhr = v;
      }
    } else if (o == 0x200) {
      fmr = (v & 0x3F01u) | 0x2A1C0E00u;
    } else if (o == 0x204 || o == 0x20C || o == 0x214) {
      if (!filters_initializing()) violation("filter mode/scale/FIFO written outside filter-init mode");
      (o == 0x204 ? fm1r : o == 0x20C ? fs1r : ffa1r) = v & 0x0FFFFFFFu;
    } else if (o == 0x21C) {
      fa1r = v & 0x0FFFFFFFu;
    } else if (o >= 0x240 && o < 0x320) {
      const unsigned b = (o - 0x240) / 8;
      if ((fa1r & (1u << b)) && !filters_initializing())
        violation("active filter bank written outside filter-init mode");
      fr[b][(o / 4) & 1u] = v;
    } else {
      violation("write of offset " + hex(o));
    }
  }
};

inline FakeReg::operator uint32_t() const {
  FakeBxCan* f = FakeBxCan::current();
  return f->read(f->offset_of(this));
}
inline FakeReg& FakeReg::operator=(uint32_t value) {
  FakeBxCan* f = FakeBxCan::current();
  f->write(f->offset_of(this), value);
  return *this;
}

}  // namespace sixdof::test
