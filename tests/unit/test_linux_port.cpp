// The Linux port (ports/linux) without a CAN kernel: error frames mapped to the bus state and counters,
// SocketCanBus before and after a failed open (on a kernel without AF_CAN and on one with it), the
// 100 ms pacing of rejoin_if_down, candump log lines as can-utils prints them, the candump log file,
// and the period histogram.
#include <linux/can.h>
#include <linux/can/error.h>
#include <unistd.h>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "ports/linux/candump_log.hpp"
#include "ports/linux/period_stats.hpp"
#include "ports/linux/socketcan_bus.hpp"

#include <CppUTest/TestHarness.h>

using namespace sixdof;
using namespace sixdof::linux_port;
using hal::CanBusState;
using hal::CanBusStatus;
using hal::CanFrame;
using hal::CanResult;

namespace {

CanBusStatus after(uint32_t classes, uint8_t controller = 0, uint8_t tec = 0, uint8_t rec = 0,
                   CanBusStatus s = CanBusStatus{}) {
  uint8_t data[8] = {0, controller, 0, 0, 0, 0, tec, rec};
  apply_error_frame(CAN_ERR_FLAG | classes, data, &s);
  return s;
}

CanBusStatus in_state(CanBusState state, uint8_t tec = 0, uint8_t rec = 0) {
  CanBusStatus s;
  s.state = state;
  s.tx_errors = tec;
  s.rx_errors = rec;
  return s;
}

CanFrame frame(uint32_t id, uint8_t dlc, bool extended = false, bool rtr = false) {
  CanFrame f;
  f.id = id;
  f.dlc = dlc;
  f.extended = extended;
  f.rtr = rtr;
  for (int i = 0; i < 8; ++i) f.data[i] = uint8_t(0x11 * i);  // 00 11 22 … 77
  return f;
}

std::string line(const CanFrame& f, uint64_t unix_us, const char* interface = "vcan0") {
  char out[kCandumpLineBytes];
  const int n = format_candump_line(out, f, unix_us, interface);
  CHECK_EQUAL(int(std::strlen(out)), n);
  return out;
}

/// A path in /tmp that is removed at the end (the port suite links no host-tool code, so not test::ScratchFile).
struct TempPath {
  std::string path;
  TempPath() {
    char name[] = "/tmp/sixdof-linux-port-XXXXXX";
    const int fd = mkstemp(name);
    if (fd >= 0) ::close(fd);
    path = name;
  }
  ~TempPath() { std::remove(path.c_str()); }
  std::string text() const {
    std::ifstream f(path);
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
  }
};

bool contains(const char* text, const char* part) { return std::strstr(text, part) != nullptr; }

}  // namespace

// --- apply_error_frame ---------------------------------------------------------------------------

TEST_GROUP(ErrorFrame){};

TEST(ErrorFrame, CountersComeFromData6And7OnlyWithCanErrCnt) {
  CanBusStatus s = after(CAN_ERR_CNT, 0, 97, 12);
  CHECK_EQUAL(97, s.tx_errors);
  CHECK_EQUAL(12, s.rx_errors);
  CHECK_TRUE(s.state == CanBusState::ErrorActive);  // counters alone do not change the state
  s = after(CAN_ERR_PROT | CAN_ERR_ACK, 0, 200, 201, in_state(CanBusState::ErrorActive, 5, 6));
  CHECK_EQUAL(5, s.tx_errors);
  CHECK_EQUAL(6, s.rx_errors);
  CHECK_TRUE(s.state == CanBusState::ErrorActive);
  CHECK_EQUAL(0u, s.rx_overruns);
}

TEST(ErrorFrame, ControllerWarningPassiveAndBackToActive) {
  CHECK_TRUE(after(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_WARNING).state == CanBusState::ErrorWarning);
  CHECK_TRUE(after(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_WARNING).state == CanBusState::ErrorWarning);
  CHECK_TRUE(after(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE).state == CanBusState::ErrorPassive);
  CHECK_TRUE(after(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_PASSIVE).state == CanBusState::ErrorPassive);
  // Passive wins over warning in one frame; the counters of the same frame are taken too.
  const CanBusStatus s = after(CAN_ERR_CRTL | CAN_ERR_CNT, CAN_ERR_CRTL_TX_WARNING | CAN_ERR_CRTL_RX_PASSIVE, 100, 130);
  CHECK_TRUE(s.state == CanBusState::ErrorPassive);
  CHECK_EQUAL(100, s.tx_errors);
  CHECK_EQUAL(130, s.rx_errors);
  CHECK_TRUE(after(CAN_ERR_CRTL, CAN_ERR_CRTL_ACTIVE, 0, 0, in_state(CanBusState::ErrorPassive)).state ==
             CanBusState::ErrorActive);
  CHECK_TRUE(after(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_WARNING, 0, 0, in_state(CanBusState::ErrorPassive)).state ==
             CanBusState::ErrorWarning);  // down from passive
}

TEST(ErrorFrame, ReceiveOverflowIsCountedAndLeavesTheState) {
  CanBusStatus s = in_state(CanBusState::ErrorWarning);
  s = after(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_OVERFLOW, 0, 0, s);
  s = after(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_OVERFLOW, 0, 0, s);
  CHECK_EQUAL(2u, s.rx_overruns);
  CHECK_TRUE(s.state == CanBusState::ErrorWarning);
  s = after(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_OVERFLOW, 0, 0, s);  // a transmit overflow is not a lost frame
  CHECK_EQUAL(2u, s.rx_overruns);
  s = after(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_RX_PASSIVE, 0, 0, s);
  CHECK_EQUAL(3u, s.rx_overruns);
  CHECK_TRUE(s.state == CanBusState::ErrorPassive);
}

TEST(ErrorFrame, BusOffAndRestarted) {
  CanBusStatus s = after(CAN_ERR_BUSOFF | CAN_ERR_CNT, 0, 255, 40, in_state(CanBusState::ErrorPassive));
  CHECK_TRUE(s.state == CanBusState::BusOff);
  CHECK_EQUAL(255, s.tx_errors);
  s = after(CAN_ERR_RESTARTED, 0, 0, 0, s);
  CHECK_TRUE(s.state == CanBusState::ErrorActive);
  CHECK_EQUAL(0, s.tx_errors);
  CHECK_EQUAL(0, s.rx_errors);
  CHECK_TRUE(after(CAN_ERR_BUSOFF | CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE).state == CanBusState::BusOff);
}

// --- SocketCanBus without an interface -----------------------------------------------------------

TEST_GROUP(SocketCanBus) { SocketCanBus bus; };

TEST(SocketCanBus, UnopenedBusIsStoppedAndRefusesEveryCall) {
  CHECK_EQUAL(-1, bus.fd());
  CHECK_TRUE(bus.status().state == CanBusState::Stopped);
  // Malformed frames are Invalid before the bus is even looked at; well-formed ones are an Error.
  CHECK_TRUE(bus.send(frame(0x181, 9)) == CanResult::Invalid);
  CHECK_TRUE(bus.send(frame(0x800, 8)) == CanResult::Invalid);
  CHECK_TRUE(bus.send(frame(0x20000000, 8, true)) == CanResult::Invalid);
  CHECK_TRUE(bus.send(frame(0x7FF, 8)) == CanResult::Error);
  CHECK_TRUE(bus.send(frame(0x1FFFFFFF, 0, true)) == CanResult::Error);
  CHECK_TRUE(bus.send(frame(0x123, 0, false, true)) == CanResult::Error);
  CanFrame f;
  CHECK_TRUE(bus.receive(&f) == CanResult::Error);
  CHECK_EQUAL(0u, bus.counters().sent);
  CHECK_EQUAL(0u, bus.counters().received);
}

TEST(SocketCanBus, FiltersBeyondTheCapacityAreInvalid) {
  static hal::CanFilter filters[SocketCanBus::kMaxFilters + 1];
  CHECK_TRUE(bus.set_filters(filters, SocketCanBus::kMaxFilters + 1) == CanResult::Invalid);
  CHECK_TRUE(bus.set_filters(nullptr, 1) == CanResult::Invalid);
  // Within the capacity they are kept for the next open, but there is no socket to give them to.
  CHECK_TRUE(bus.set_filters(filters, SocketCanBus::kMaxFilters) == CanResult::Error);
  CHECK_TRUE(bus.set_filters(nullptr, 0) == CanResult::Error);
}

TEST(SocketCanBus, OpenOfAMissingInterfaceFailsNamingIt) {
  CHECK_FALSE(bus.open("sixdof-nosuch0"));
  STRCMP_EQUAL("sixdof-nosuch0", bus.interface());
  // This kernel has no AF_CAN at all; one with CAN has no such interface. Either says which interface.
  CHECK_TEXT(contains(bus.error(), "sixdof-nosuch0: no CAN sockets on this kernel") ||
                 contains(bus.error(), "sixdof-nosuch0: no such interface"),
             bus.error());
  CHECK_EQUAL(-1, bus.fd());
  CHECK_TRUE(bus.status().state == CanBusState::Stopped);
  CHECK_TRUE(bus.send(frame(0x181, 8)) == CanResult::Error);
}

TEST(SocketCanBus, NamesOf16CharactersOrMoreAreRefused) {
  CHECK_FALSE(bus.open("sixdof-nosuch-16"));  // 16 characters: IFNAMSIZ with its terminator is 16
  STRCMP_EQUAL("sixdof-nosuch-16: interface name too long", bus.error());
  STRCMP_EQUAL("", bus.interface());
  CHECK_FALSE(bus.open("sixdof-nosuch15"));  // 15 fit: refused for another reason
  CHECK_FALSE(contains(bus.error(), "too long"));
  STRCMP_EQUAL("sixdof-nosuch15", bus.interface());
}

TEST(SocketCanBus, RejoinIfDownTriesAtMostEvery100ms) {
  CHECK_FALSE(bus.open("sixdof-nosuch0"));
  uint64_t last_try = 0;
  CHECK_FALSE(rejoin_if_down(bus, 99999, &last_try));  // too soon after t = 0
  CHECK_EQUAL(0u, bus.counters().failures);
  CHECK_EQUAL(0u, last_try);
  CHECK_FALSE(rejoin_if_down(bus, 100000, &last_try));  // a try (recover() fails: still no interface)
  CHECK_EQUAL(1u, bus.counters().failures);
  CHECK_EQUAL(100000u, last_try);
  CHECK_TRUE(contains(bus.error(), "sixdof-nosuch0: rejoin:"));
  CHECK_FALSE(rejoin_if_down(bus, 150000, &last_try));
  CHECK_FALSE(rejoin_if_down(bus, 199999, &last_try));
  CHECK_EQUAL(1u, bus.counters().failures);
  CHECK_FALSE(rejoin_if_down(bus, 200000, &last_try));
  CHECK_EQUAL(2u, bus.counters().failures);
  CHECK_EQUAL(200000u, last_try);
  CHECK_TRUE(bus.status().state == CanBusState::Stopped);
}

// --- candump log -----------------------------------------------------------------------------------

TEST_GROUP(CandumpLine){};

TEST(CandumpLine, DataFramesAsCandumpDashLPrintsThem) {
  STRCMP_EQUAL("(1734567890.123456) vcan0 181#0011223344556677", line(frame(0x181, 8), 1734567890123456u).c_str());
  STRCMP_EQUAL("(1734567890.000001) can0 005#001122", line(frame(0x5, 3), 1734567890000001u, "can0").c_str());
  STRCMP_EQUAL("(1700000000.000000) vcan0 080#", line(frame(0x80, 0), 1700000000000000u).c_str());  // SYNC
  STRCMP_EQUAL("(1700000000.999999) vcan0 7FF#00", line(frame(0x7FF, 1), 1700000000999999u).c_str());
  CanFrame f = frame(0x1ABCDE0, 2, true);
  f.data[0] = 0xab;
  f.data[1] = 0xcd;
  STRCMP_EQUAL("(1700000000.500000) vcan0 01ABCDE0#ABCD", line(f, 1700000000500000u).c_str());  // uppercase
  STRCMP_EQUAL("(1700000000.500000) vcan0 1FFFFFFF#0011223344556677",
               line(frame(0x1FFFFFFF, 8, true), 1700000000500000u).c_str());
  // The longest line: extended, 8 bytes, a 15-character interface.
  CHECK_TRUE(line(frame(0x1FFFFFFF, 8, true), UINT64_MAX, "abcdefghijklmno").size() < 90);
}

TEST(CandumpLine, RemoteFramesAreRWithTheirLengthWhenNotZero) {
  // can-utils lib.c sprint_canframe: "R" and the DLC digit when it is not 0; no data.
  STRCMP_EQUAL("(1734567890.123456) vcan0 123#R", line(frame(0x123, 0, false, true), 1734567890123456u).c_str());
  STRCMP_EQUAL("(1734567890.123456) vcan0 123#R5", line(frame(0x123, 5, false, true), 1734567890123456u).c_str());
  STRCMP_EQUAL("(1734567890.123456) vcan0 12345678#R8",
               line(frame(0x12345678, 8, true, true), 1734567890123456u).c_str());
  // candump prints the seconds as %010lu: a time before 2001-09-09 is zero-padded.
  STRCMP_EQUAL("(0000000005.000001) vcan0 181#00", line(frame(0x181, 1), 5000001u).c_str());
}

TEST_GROUP(CandumpLog){};

TEST(CandumpLog, WritesOneLinePerFrameAndTruncatesOnOpen) {
  TempPath file;
  CandumpLog log;
  CHECK_TRUE(log.open(file.path.c_str(), "vcan0"));
  CHECK_TRUE(log.is_open());
  log.write(frame(0x181, 8), 1734567890123456u);
  log.write(frame(0x123, 2, false, true), 1734567890123457u);
  log.write(frame(0x80, 0), 1734567891000000u);
  CHECK_EQUAL(3u, log.lines());
  log.close();
  CHECK_FALSE(log.is_open());
  CHECK_FALSE(log.failed());
  STRCMP_EQUAL(
      "(1734567890.123456) vcan0 181#0011223344556677\n"
      "(1734567890.123457) vcan0 123#R2\n"
      "(1734567891.000000) vcan0 080#\n",
      file.text().c_str());
  CHECK_TRUE(log.open(file.path.c_str(), "can1"));  // again: an empty file, a new count
  CHECK_EQUAL(0u, log.lines());
  log.write(frame(0x701, 1), 1734567892000000u);
  log.flush();
  STRCMP_EQUAL("(1734567892.000000) can1 701#00\n", file.text().c_str());
}

// What is on the disk before a flush (what kill -9 leaves) is always whole lines: the buffer goes out
// only as complete lines, and everything written before the last flush is there.
TEST(CandumpLog, BetweenFlushesTheFileHoldsWholeLinesOnly) {
  TempPath file;
  CandumpLog log;
  CHECK_TRUE(log.open(file.path.c_str(), "vcan0"));
  size_t seen = 0;
  int grew = 0;
  for (int i = 0; i < 3000; ++i) {
    log.write(frame(0x181 + (i % 6), uint8_t(i % 9)), 1734567890000000u + uint64_t(i) * 250u);
    const std::string t = file.text();
    if (t.size() != seen) {
      ++grew;
      seen = t.size();
      CHECK_EQUAL('\n', t.back());
    }
  }
  CHECK_TRUE(grew >= 2);  // the buffer filled and went out more than once, before any flush
  const size_t before_flush = seen;
  log.flush();
  const std::string t = file.text();
  CHECK_TRUE(t.size() > before_flush);
  CHECK_EQUAL(3000, int(std::count(t.begin(), t.end(), '\n')));
  log.close();
  CHECK_FALSE(log.failed());
}

TEST(CandumpLog, AFullDiskIsAFailure) {
  CandumpLog log;
  CHECK_TRUE(log.open("/dev/full", "vcan0"));
  log.write(frame(0x181, 8), 1734567890123456u);
  CHECK_FALSE(log.failed());  // still in the buffer
  log.flush();
  CHECK_TRUE(log.failed());
}

TEST(CandumpLog, AnUnwritablePathIsRefused) {
  CandumpLog log;
  CHECK_FALSE(log.open("/nonexistent-sixdof-dir/bus.log", "vcan0"));
  CHECK_FALSE(log.is_open());
  log.write(frame(0x181, 8), 1734567890123456u);  // ignored
  CHECK_EQUAL(0u, log.lines());
}

// --- PeriodStats -----------------------------------------------------------------------------------

TEST_GROUP(PeriodStats) {
  std::unique_ptr<PeriodStats> stats = std::make_unique<PeriodStats>();  // ~80 KB: not on the stack
};

TEST(PeriodStats, EmptyIsAllZero) {
  CHECK_EQUAL(0u, stats->count());
  CHECK_EQUAL(0u, stats->quantile(0.5));
  CHECK_EQUAL(0u, stats->count_above(0));
  CHECK_EQUAL(0u, stats->max_us());
  CHECK_EQUAL(0u, stats->min_us());
  DOUBLES_EQUAL(0.0, stats->mean_us(), 0);
}

TEST(PeriodStats, QuantilesMinMaxMeanAndCountAbove) {
  for (uint64_t us = 4100; us > 4000; --us) stats->add(us);  // 4001..4100 in reverse order
  CHECK_EQUAL(100u, stats->count());
  CHECK_EQUAL(4001u, stats->min_us());
  CHECK_EQUAL(4100u, stats->max_us());
  DOUBLES_EQUAL(4050.5, stats->mean_us(), 1e-9);
  CHECK_EQUAL(4050u, stats->quantile(0.5));
  CHECK_EQUAL(4099u, stats->quantile(0.99));
  CHECK_EQUAL(4100u, stats->quantile(1.0));
  CHECK_EQUAL(4001u, stats->quantile(0.01));
  CHECK_EQUAL(4091u, stats->quantile(0.905));  // rank 90.5 → the 91st
  CHECK_EQUAL(50u, stats->count_above(4050));
  CHECK_EQUAL(100u, stats->count_above(4000));
  CHECK_EQUAL(0u, stats->count_above(4100));
  stats->add(3000);
  CHECK_EQUAL(3000u, stats->min_us());
  CHECK_EQUAL(3000u, stats->quantile(0.0099));
}

TEST(PeriodStats, PeriodsPastTheHistogramGoToTheOverflowBinTheirMaximumKept) {
  for (int i = 0; i < 98; ++i) stats->add(4000);
  stats->add(PeriodStats::kBins + 5000);
  stats->add(PeriodStats::kBins + 10000);
  CHECK_EQUAL(100u, stats->count());
  CHECK_EQUAL(4000u, stats->quantile(0.98));
  CHECK_EQUAL(30000u, stats->quantile(0.99));  // in the overflow bin: the maximum, exactly
  CHECK_EQUAL(30000u, stats->max_us());
  DOUBLES_EQUAL((98 * 4000 + 25000 + 30000) / 100.0, stats->mean_us(), 1e-9);  // the true sum, not the bin
  CHECK_EQUAL(2u, stats->count_above(PeriodStats::kBins - 1));
  CHECK_EQUAL(2u, stats->count_above(6000));
  CHECK_EQUAL(0u, stats->count_above(30000));
}

TEST(PeriodStats, WiderBinsSpanALongPeriod) {
  // 10 Hz: 25 µs bins span 500 ms, so "longer than 1.5 periods" (150 ms) is counted, not capped at one.
  stats->set_bin_us(25);
  for (int i = 0; i < 90; ++i) stats->add(100000);
  for (int i = 0; i < 10; ++i) stats->add(175000);
  CHECK_EQUAL(10u, stats->count_above(150000));
  CHECK_EQUAL(100u, stats->count_above(99974));  // the bins wholly above: 100000's bin starts at 100000
  CHECK_EQUAL(100024u, stats->quantile(0.5));    // the upper edge of 100000's bin
  CHECK_EQUAL(175000u, stats->max_us());
}
