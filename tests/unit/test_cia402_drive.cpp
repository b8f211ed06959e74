// The simulated CiA 402 drive against hand-made master frames: boot-up, NMT,
// SDO commands and aborts, PDO remapping rules, the 402 state machine, SYNC
// with TPDOs and RPDO application, event-driven TPDOs (on change, on entering
// operational, by the event timer), heartbeat producer and consumer, faults
// with EMCY, the test switches; and the simulated platform (six drives on the plant).
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "platform/geometry.hpp"
#include "ports/sim/can_network.hpp"
#include "ports/sim/cia402_drive.hpp"
#include "ports/sim/simulated_platform.hpp"

#include <CppUTest/TestHarness.h>

using namespace sixdof;
using hal::CanFrame;
using hal::CanResult;
using sim::Cia402Drive;
using sim::Cia402State;
using sim::NmtState;
namespace abort_code = sim::sdo_abort;

namespace {

CanFrame make(uint32_t id, std::initializer_list<uint8_t> bytes) {
  CanFrame f;
  f.id = id;
  f.dlc = uint8_t(bytes.size());
  int i = 0;
  for (uint8_t b : bytes) f.data[i++] = b;
  return f;
}

uint16_t u16(const uint8_t* p) { return uint16_t(p[0] | (p[1] << 8)); }
uint32_t u32(const uint8_t* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

/// A leg with a scripted measurement that records its commands.
class FakeAxis final : public sim::DriveAxis {
 public:
  Sample sync(uint64_t time_us) override {
    syncs.push_back(time_us);
    return sample;
  }
  void command(double v) override { commands.push_back(v); }
  double last_command() const { return commands.empty() ? 0.0 : commands.back(); }
  Sample sample;
  std::vector<uint64_t> syncs;
  std::vector<double> commands;
};

/// The master's side: an endpoint, a clock, and helpers that build frames by hand.
class Master {
 public:
  virtual ~Master() = default;
  /// Lets the simulated side run up to `t` (network and drives).
  virtual void pump(uint64_t t) = 0;

  hal::CanBus* bus = nullptr;
  uint64_t now = 0;
  std::vector<CanFrame> log;  ///< everything received, in order

  void advance(uint64_t dt_us) {
    now += dt_us;
    pump(now);
    collect();
  }
  void collect() {
    CanFrame f;
    while (bus->receive(&f) == CanResult::Ok) {
      log.push_back(f);
      if ((f.id & 0x780) == 0x280 && f.dlc >= 2) statusword[f.id & 0x7F] = u16(f.data);
    }
  }
  /// The statusword of each node's last TPDO2 (the contract's statusword PDO).
  uint16_t statusword[128] = {};
  void send(const CanFrame& f) {
    CHECK_EQUAL(int(CanResult::Ok), int(bus->send(f)));
    pump(now);
    collect();
  }
  int count(uint32_t id) const {
    int n = 0;
    for (const CanFrame& f : log)
      if (f.id == id) ++n;
    return n;
  }
  const CanFrame* last(uint32_t id) const {
    for (size_t i = log.size(); i-- > 0;)
      if (log[i].id == id) return &log[i];
    return nullptr;
  }
  void nmt(uint8_t command, uint8_t node) { send(make(0x000, {command, node})); }
  void sync() { send(make(0x080, {})); }
  /// Sends an SDO request and returns the answer (nullptr when none came).
  const CanFrame* sdo(uint8_t node, std::initializer_list<uint8_t> bytes) {
    log.clear();
    send(make(0x600 + node, bytes));
    return last(0x580 + node);
  }
  const CanFrame* sdo_download(uint8_t node, uint16_t index, uint8_t sub, uint32_t value, uint8_t size) {
    const uint8_t cs = uint8_t(0x23 | ((4 - size) << 2));
    return sdo(node, {cs, uint8_t(index), uint8_t(index >> 8), sub, uint8_t(value), uint8_t(value >> 8),
                      uint8_t(value >> 16), uint8_t(value >> 24)});
  }
  const CanFrame* sdo_upload(uint8_t node, uint16_t index, uint8_t sub) {
    return sdo(node, {0x40, uint8_t(index), uint8_t(index >> 8), sub, 0, 0, 0, 0});
  }
  /// The abort code of a download (0 = confirmed, 0xFFFFFFFF = no answer).
  uint32_t write(uint8_t node, uint16_t index, uint8_t sub, uint32_t value, uint8_t size) {
    const CanFrame* r = sdo_download(node, index, sub, value, size);
    if (r == nullptr) return 0xFFFFFFFFu;
    if (r->data[0] == 0x80) return u32(r->data + 4);
    CHECK_EQUAL(0x60, r->data[0]);
    CHECK_EQUAL(index, u16(r->data + 1));
    CHECK_EQUAL(sub, r->data[3]);
    return 0;
  }
  uint32_t read(uint8_t node, uint16_t index, uint8_t sub, uint32_t* value = nullptr) {
    const CanFrame* r = sdo_upload(node, index, sub);
    if (r == nullptr) return 0xFFFFFFFFu;
    if (r->data[0] == 0x80) return u32(r->data + 4);
    if (value != nullptr) *value = u32(r->data + 4);
    return 0;
  }
  /// The abort code of an SDO answer (0 when it is none).
  static uint32_t abort_of(const CanFrame* r) { return r != nullptr && r->data[0] == 0x80 ? u32(r->data + 4) : 0; }
  /// A segmented upload after its initiate was answered 0x41: segment requests with the toggle
  /// alternating from 0 until the c bit; checks every segment's command byte. Returns the bytes.
  std::string upload_segments(uint8_t node, uint32_t size, int* segments = nullptr) {
    std::string out;
    uint8_t toggle = 0;
    int n = 0;
    for (;;) {
      const CanFrame* r = sdo(node, {uint8_t(0x60 | toggle << 4), 0, 0, 0, 0, 0, 0, 0});
      CHECK(r != nullptr);
      CHECK_EQUAL(8, r->dlc);
      CHECK_EQUAL(0, r->data[0] >> 5);             // scs 0: upload segment
      CHECK_EQUAL(toggle, (r->data[0] >> 4) & 1);  // the request's toggle
      const int unused = (r->data[0] >> 1) & 7;
      const bool last = (r->data[0] & 1) != 0;
      out.append(reinterpret_cast<const char*>(r->data + 1), size_t(7 - unused));
      ++n;
      if (last) break;
      CHECK_EQUAL(0, unused);  // only the last segment is short
      CHECK(n < 64);
      toggle ^= 1;
    }
    CHECK_EQUAL(size, out.size());
    if (segments != nullptr) *segments = n;
    return out;
  }
  /// A whole segmented upload; "" on an abort.
  std::string upload_string(uint8_t node, uint16_t index, uint8_t sub = 0) {
    const CanFrame* r = sdo_upload(node, index, sub);
    CHECK(r != nullptr);
    if (r->data[0] != 0x41) return "";
    CHECK_EQUAL(index, u16(r->data + 1));
    CHECK_EQUAL(sub, r->data[3]);
    return upload_segments(node, u32(r->data + 4));
  }
  /// Initiates a segmented download (with the size when `size` is not 0); returns the answer.
  const CanFrame* initiate_segmented(uint8_t node, uint16_t index, uint8_t sub, uint32_t size) {
    return sdo(node, {uint8_t(size != 0 ? 0x21 : 0x20), uint8_t(index), uint8_t(index >> 8), sub, uint8_t(size),
                      uint8_t(size >> 8), uint8_t(size >> 16), uint8_t(size >> 24)});
  }
  /// A download segment of `bytes` (at most 7) with toggle `t` and last-segment bit `c`.
  const CanFrame* download_segment(uint8_t node, int t, bool c, std::initializer_list<uint8_t> bytes) {
    uint8_t d[8] = {uint8_t(t << 4 | (7 - int(bytes.size())) << 1 | (c ? 1 : 0))};
    int i = 1;
    for (uint8_t b : bytes) d[i++] = b;
    return sdo(node, {d[0], d[1], d[2], d[3], d[4], d[5], d[6], d[7]});
  }
  /// The README's configuration by SDO: mode; RPDO1 controlword + target velocity (SYNC); TPDO1 position +
  /// velocity actual (every SYNC); TPDO2 statusword (event-driven, event timer); heartbeat. With `legacy`,
  /// the earlier draft's TPDOs instead (TPDO1 statusword + position, TPDO2 velocity, both every SYNC).
  void configure(uint8_t n, int8_t mode = 9, uint16_t heartbeat_ms = 50, bool legacy = false,
                 uint16_t event_timer_ms = 100) {
    CHECK_EQUAL(0u, write(n, 0x6060, 0, uint8_t(mode), 1));
    struct Pdo {
      uint16_t comm, map;
      uint32_t cob;
      uint8_t type;
      uint32_t entries[2];
      uint8_t count;
    };
    const Pdo contract[] = {{0x1400, 0x1600, 0x200u + n, 1, {0x60400010, 0x60FF0020}, 2},
                            {0x1800, 0x1A00, 0x180u + n, 1, {0x60640020, 0x606C0020}, 2},
                            {0x1801, 0x1A01, 0x280u + n, 255, {0x60410010, 0}, 1}};
    const Pdo draft[] = {{0x1400, 0x1600, 0x200u + n, 1, {0x60400010, 0x60FF0020}, 2},
                         {0x1800, 0x1A00, 0x180u + n, 1, {0x60410010, 0x60640020}, 2},
                         {0x1801, 0x1A01, 0x280u + n, 1, {0x606C0020, 0}, 1}};
    for (const Pdo& p : legacy ? draft : contract) {
      CHECK_EQUAL(0u, write(n, p.comm, 1, p.cob | 0x80000000u, 4));
      CHECK_EQUAL(0u, write(n, p.map, 0, 0, 1));
      for (uint8_t i = 0; i < p.count; ++i) CHECK_EQUAL(0u, write(n, p.map, uint8_t(i + 1), p.entries[i], 4));
      CHECK_EQUAL(0u, write(n, p.map, 0, p.count, 1));
      CHECK_EQUAL(0u, write(n, p.comm, 2, p.type, 1));
      if (p.type == 255) CHECK_EQUAL(0u, write(n, p.comm, 5, event_timer_ms, 2));
      CHECK_EQUAL(0u, write(n, p.comm, 1, p.cob, 4));
    }
    CHECK_EQUAL(0u, write(n, 0x1017, 0, heartbeat_ms, 2));
  }
  void rpdo(uint8_t node, uint16_t cw, int32_t target) {
    const uint32_t t = uint32_t(target);
    send(make(0x200 + node,
              {uint8_t(cw), uint8_t(cw >> 8), uint8_t(t), uint8_t(t >> 8), uint8_t(t >> 16), uint8_t(t >> 24)}));
  }
  /// RPDO then SYNC; returns the statusword last reported by TPDO2 (which goes out when the SYNC changes it).
  uint16_t step_controlword(uint8_t node, uint16_t cw, uint32_t period_us = 10000) {
    rpdo(node, cw, 0);
    advance(period_us);
    sync();  // applied here; a changed statusword follows at once
    return statusword[node];
  }
};

constexpr uint8_t kNode = 3;
constexpr uint8_t kMasterNode = 0x20;                                   ///< the heartbeat producer the drive consumes
constexpr uint32_t kConsumerEntry = uint32_t(kMasterNode) << 16 | 150;  ///< 0x1016:01: 150 ms

class DriveMaster final : public Master {
 public:
  sim::SimCanNetwork* net = nullptr;
  Cia402Drive* drive = nullptr;
  void pump(uint64_t t) override {
    net->advance_to(t);
    drive->poll(t);
  }
};

}  // namespace

TEST_GROUP(Cia402Drive) {
  sim::SimCanNetwork net;
  FakeAxis axis;
  Cia402Drive drive;
  DriveMaster m;
  sim::SimCanEndpoint* drive_ep = nullptr;

  void setup() override {
    m.bus = net.attach();
    drive_ep = net.attach();
    m.net = &net;
    m.drive = &drive;
    sim::Cia402DriveConfig c;
    c.node_id = kNode;
    c.counts_per_metre = 1e6;
    c.position_offset_m = 0.4;
    c.max_acceleration = 4.0;
    c.boot_delay_us = 2000;
    drive.configure(c, drive_ep, &axis);
    drive.power_on(0);
  }
  void boot() { m.advance(2000); }
  void operational(int8_t mode = 9) {
    boot();
    m.configure(kNode, mode);
    m.nmt(0x01, kNode);
  }
  void enabled(int8_t mode = 9) {
    operational(mode);
    CHECK_EQUAL(0x0231, m.step_controlword(kNode, 0x06));
    CHECK_EQUAL(0x0233, m.step_controlword(kNode, 0x07));
    CHECK_EQUAL(0x0237, m.step_controlword(kNode, 0x0F));
  }
  // Heartbeat consumer helpers.
  void heartbeat(uint8_t node = kMasterNode) { m.send(make(0x700u + node, {0x05})); }
  /// `cycles` × 10 ms of RPDO (enable, `target`) + SYNC, with a heartbeat of `hb_node` every 50 ms (0: none).
  void run(int cycles, int32_t target, uint8_t hb_node = kMasterNode) {
    for (int i = 0; i < cycles; ++i) {
      if (hb_node != 0 && i % 5 == 0) heartbeat(hb_node);
      m.rpdo(kNode, 0x0F, target);
      m.advance(10000);
      m.sync();
    }
  }
  int emcys(uint16_t code) const {
    int n = 0;
    for (const CanFrame& f : m.log)
      if (f.id == 0x083 && u16(f.data) == code) ++n;
    return n;
  }
  /// Advances in 1 ms steps without sending (the master is gone) until `state` or `limit_us`; returns the time.
  uint64_t silent_until(Cia402State state, uint64_t limit_us) {
    const uint64_t end = m.now + limit_us;
    while (m.now < end && drive.state() != state) m.advance(1000);
    return m.now;
  }
};

TEST(Cia402Drive, SendsBootUpAfterTheBootDelayAndEntersPreOperational) {
  m.advance(1999);
  CHECK_EQUAL(0u, m.log.size());
  CHECK_EQUAL(int(NmtState::Initialising), int(drive.nmt_state()));
  m.advance(1);
  CHECK_EQUAL(1u, m.log.size());
  CHECK_EQUAL(0x703u, m.log[0].id);
  CHECK_EQUAL(1, m.log[0].dlc);
  CHECK_EQUAL(0x00, m.log[0].data[0]);
  CHECK_EQUAL(int(NmtState::PreOperational), int(drive.nmt_state()));
  CHECK_EQUAL(int(Cia402State::SwitchOnDisabled), int(drive.state()));
  CHECK_EQUAL(0x0240, drive.statusword());
  m.advance(1000000);  // heartbeat producer off by default
  CHECK_EQUAL(1u, m.log.size());
}

TEST(Cia402Drive, IgnoresFramesBeforeBootUp) {
  m.sdo_upload(kNode, 0x1000, 0);
  CHECK_EQUAL(0, m.count(0x583));
}

TEST(Cia402Drive, NmtCommandsChangeTheState) {
  boot();
  CHECK_EQUAL(0u, m.write(kNode, 0x1017, 0, 10, 2));
  m.nmt(0x01, kNode);
  CHECK_EQUAL(int(NmtState::Operational), int(drive.nmt_state()));
  m.advance(10000);
  CHECK_EQUAL(0x05, m.last(0x703)->data[0]);
  m.nmt(0x02, 0);  // all nodes
  CHECK_EQUAL(int(NmtState::Stopped), int(drive.nmt_state()));
  m.advance(10000);
  CHECK_EQUAL(0x04, m.last(0x703)->data[0]);
  CHECK(m.sdo_upload(kNode, 0x1000, 0) == nullptr);  // no SDO while stopped
  m.nmt(0x80, 4);                                    // another node: ignored
  CHECK_EQUAL(int(NmtState::Stopped), int(drive.nmt_state()));
  m.nmt(0x80, kNode);
  CHECK_EQUAL(int(NmtState::PreOperational), int(drive.nmt_state()));
  m.advance(10000);
  CHECK_EQUAL(0x7F, m.last(0x703)->data[0]);
  // reset communication: boot-up again, 0x1017 back to its power-on value, mode kept
  CHECK_EQUAL(0u, m.write(kNode, 0x6060, 0, 3, 1));
  m.log.clear();
  m.nmt(0x82, kNode);
  m.advance(2000);
  CHECK_EQUAL(1, m.count(0x703));
  CHECK_EQUAL(0x00, m.last(0x703)->data[0]);
  CHECK_EQUAL(0, drive.heartbeat_ms());
  CHECK_EQUAL(3, drive.mode());
  // reset node: the application objects too
  m.nmt(0x81, 0);
  CHECK_EQUAL(int(NmtState::Initialising), int(drive.nmt_state()));
  m.advance(2000);
  CHECK_EQUAL(int(NmtState::PreOperational), int(drive.nmt_state()));
  CHECK_EQUAL(0, drive.mode());
}

TEST(Cia402Drive, SdoUploadAnswersWithTheObjectSize) {
  boot();
  const CanFrame* r = m.sdo_upload(kNode, 0x1000, 0);
  CHECK(r != nullptr);
  CHECK_EQUAL(0x583u, r->id);
  CHECK_EQUAL(8, r->dlc);
  CHECK_EQUAL(0x43, r->data[0]);
  CHECK_EQUAL(0x1000, u16(r->data + 1));
  CHECK_EQUAL(0x00020192u, u32(r->data + 4));
  r = m.sdo_upload(kNode, 0x6041, 0);
  CHECK_EQUAL(0x4B, r->data[0]);
  CHECK_EQUAL(0x0240, u16(r->data + 4));
  r = m.sdo_upload(kNode, 0x6061, 0);
  CHECK_EQUAL(0x4F, r->data[0]);
  uint32_t v = 0;
  CHECK_EQUAL(0u, m.read(kNode, 0x6502, 0, &v));
  CHECK_EQUAL(0x104u, v);
  CHECK_EQUAL(0u, m.read(kNode, 0x1800, 1, &v));
  CHECK_EQUAL(0x183u, v);
  CHECK_EQUAL(0u, m.read(kNode, 0x1400, 1, &v));
  CHECK_EQUAL(0x203u, v);
  CHECK_EQUAL(0u, m.read(kNode, 0x1400, 0, &v));
  CHECK_EQUAL(2u, v & 0xFF);
  CHECK_EQUAL(0u, m.read(kNode, 0x1801, 0, &v));
  CHECK_EQUAL(5u, v & 0xFF);  // TPDOs go up to the event timer
  r = m.sdo_upload(kNode, 0x1801, 5);
  CHECK_EQUAL(0x4B, r->data[0]);  // u16
  CHECK_EQUAL(0u, u32(r->data + 4));
  CHECK_EQUAL(0u, m.read(kNode, 0x1A00, 1, &v));
  CHECK_EQUAL(0x60410010u, v);  // power-on mapping: statusword only
  CHECK_EQUAL(0u, m.read(kNode, 0x1A01, 0, &v));
  CHECK_EQUAL(0u, v & 0xFF);
}

TEST(Cia402Drive, SdoDownloadConfirmsAndStores) {
  boot();
  CHECK_EQUAL(0u, m.write(kNode, 0x6060, 0, 9, 1));
  uint32_t v = 0;
  m.read(kNode, 0x6061, 0, &v);
  CHECK_EQUAL(9u, v & 0xFF);  // the display echoes the mode
  CHECK_EQUAL(0u, m.write(kNode, 0x60FF, 0, uint32_t(-1234), 4));
  CHECK_EQUAL(-1234, drive.target_velocity());
  // expedited without size indication (0x22)
  const CanFrame* r = m.sdo(kNode, {0x22, 0x17, 0x10, 0x00, 100, 0, 0, 0});
  CHECK_EQUAL(0x60, r->data[0]);
  CHECK_EQUAL(100, drive.heartbeat_ms());
  // an abort from the client is not answered
  CHECK(m.sdo(kNode, {0x80, 0x00, 0x10, 0x00, 0, 0, 0, 0}) == nullptr);
}

TEST(Cia402Drive, SdoAbortCodes) {
  boot();
  CHECK_EQUAL(abort_code::kNoObject, m.read(kNode, 0x2000, 0));
  CHECK_EQUAL(abort_code::kNoObject, m.write(kNode, 0x2000, 0, 1, 1));
  CHECK_EQUAL(abort_code::kNoSubindex, m.read(kNode, 0x1000, 1));
  CHECK_EQUAL(abort_code::kNoSubindex, m.read(kNode, 0x1800, 3));
  CHECK_EQUAL(abort_code::kNoSubindex, m.read(kNode, 0x1A00, 9));
  CHECK_EQUAL(abort_code::kReadOnly, m.write(kNode, 0x1000, 0, 0, 4));
  CHECK_EQUAL(abort_code::kReadOnly, m.write(kNode, 0x6041, 0, 0, 2));
  CHECK_EQUAL(abort_code::kReadOnly, m.write(kNode, 0x6064, 0, 0, 4));
  CHECK_EQUAL(abort_code::kReadOnly, m.write(kNode, 0x1800, 0, 2, 1));
  CHECK_EQUAL(abort_code::kValueRange, m.write(kNode, 0x6060, 0, 5, 1));
  CHECK_EQUAL(abort_code::kSizeMismatch, m.write(kNode, 0x6060, 0, 9, 2));
  CHECK_EQUAL(abort_code::kSizeMismatch, m.write(kNode, 0x1017, 0, 9, 4));
  CHECK_EQUAL(abort_code::kSizeMismatch, m.write(kNode, 0x1801, 5, 100, 4));  // event timer is u16
  CHECK_EQUAL(abort_code::kNoSubindex, m.read(kNode, 0x1400, 5));             // no RPDO event timer
  CHECK_EQUAL(abort_code::kNoSubindex, m.write(kNode, 0x1801, 3, 0, 2));      // no inhibit time
  // a segmented download to a read-only object; block upload and download are refused; an upload
  // segment with no transfer in progress
  const CanFrame* r = m.sdo(kNode, {0x21, 0x00, 0x10, 0x00, 4, 0, 0, 0});
  CHECK_EQUAL(0x80, r->data[0]);
  CHECK_EQUAL(0x1000, u16(r->data + 1));
  CHECK_EQUAL(abort_code::kReadOnly, u32(r->data + 4));
  r = m.sdo(kNode, {0xA0, 0x00, 0x10, 0x00, 0, 0, 0, 0});
  CHECK_EQUAL(abort_code::kUnknownCommand, u32(r->data + 4));
  r = m.sdo(kNode, {0xC2, 0xFF, 0x60, 0x00, 4, 0, 0, 0});
  CHECK_EQUAL(0x60FF, u16(r->data + 1));
  CHECK_EQUAL(abort_code::kUnknownCommand, u32(r->data + 4));
  r = m.sdo(kNode, {0x60, 0x00, 0x10, 0x00, 0, 0, 0, 0});
  CHECK_EQUAL(abort_code::kUnknownCommand, u32(r->data + 4));
  CHECK_EQUAL(19u, drive.stats().sdo_aborts);
}

TEST(Cia402Drive, UnknownObjectAnswersNoSuchObjectInEveryTransfer) {
  boot();
  CHECK_EQUAL(abort_code::kNoObject, m.read(kNode, 0x2000, 0));
  CHECK_EQUAL(abort_code::kNoObject, m.write(kNode, 0x2000, 0, 1, 4));
  const CanFrame* r = m.initiate_segmented(kNode, 0x2000, 0, 4);
  CHECK_EQUAL(0x2000, u16(r->data + 1));
  CHECK_EQUAL(abort_code::kNoObject, Master::abort_of(r));
  CHECK_EQUAL(abort_code::kNoObject, Master::abort_of(m.initiate_segmented(kNode, 0x5FFF, 0, 0)));
  CHECK_EQUAL(abort_code::kNoSubindex, Master::abort_of(m.initiate_segmented(kNode, 0x1018, 5, 4)));
  CHECK_EQUAL(abort_code::kNoSubindex, m.read(kNode, 0x1008, 1));
}

TEST(Cia402Drive, SegmentedUploadOfTheDeviceName) {
  boot();
  const CanFrame* r = m.sdo_upload(kNode, 0x1008, 0);
  CHECK_EQUAL(0x41, r->data[0]);  // segmented, size indicated
  CHECK_EQUAL(0x1008, u16(r->data + 1));
  CHECK_EQUAL(0, r->data[3]);
  const std::string name = sim::kDeviceName;
  CHECK_EQUAL(30u, name.size());
  CHECK_EQUAL(name.size(), u32(r->data + 4));
  int segments = 0;
  STRCMP_EQUAL(name.c_str(), m.upload_segments(kNode, u32(r->data + 4), &segments).c_str());
  CHECK_EQUAL(5, segments);  // 4 × 7 + 2: toggles 0 1 0 1 0, c on the fifth (n = 5)
  // the transfer is over: one more segment request is out of place
  r = m.sdo(kNode, {0x70, 0, 0, 0, 0, 0, 0, 0});
  CHECK_EQUAL(abort_code::kUnknownCommand, Master::abort_of(r));
  // the version strings too; and the string is constant
  STRCMP_EQUAL(sim::kHardwareVersion, m.upload_string(kNode, 0x1009).c_str());
  STRCMP_EQUAL(sim::kSoftwareVersion, m.upload_string(kNode, 0x100A).c_str());
  CHECK_EQUAL(abort_code::kReadOnly, m.write(kNode, 0x1008, 0, 0x41414141, 4));
  CHECK_EQUAL(abort_code::kReadOnly, Master::abort_of(m.initiate_segmented(kNode, 0x1008, 0, 30)));
}

TEST(Cia402Drive, IdentityObject) {
  boot();
  uint32_t v = 0;
  CHECK_EQUAL(0u, m.read(kNode, 0x1018, 0, &v));
  CHECK_EQUAL(4u, v & 0xFF);
  CHECK_EQUAL(0u, m.read(kNode, 0x1018, 1, &v));
  CHECK_EQUAL(sim::kVendorId, v);
  CHECK_EQUAL(0u, m.read(kNode, 0x1018, 2, &v));
  CHECK_EQUAL(sim::kProductCode, v);
  CHECK_EQUAL(0u, m.read(kNode, 0x1018, 3, &v));
  CHECK_EQUAL(sim::kRevision, v);
  CHECK_EQUAL(0u, m.read(kNode, 0x1018, 4, &v));
  CHECK_EQUAL(uint32_t(kNode), v);  // the serial number is the node-id
  CHECK_EQUAL(abort_code::kReadOnly, m.write(kNode, 0x1018, 4, 7, 4));
}

TEST(Cia402Drive, SegmentedUploadToggleErrorAborts) {
  boot();
  CHECK_EQUAL(0x41, m.sdo_upload(kNode, 0x1008, 0)->data[0]);
  const CanFrame* r = m.sdo(kNode, {0x60, 0, 0, 0, 0, 0, 0, 0});
  CHECK_EQUAL(0x00, r->data[0]);                  // toggle 0, 7 bytes, more to come
  r = m.sdo(kNode, {0x60, 0, 0, 0, 0, 0, 0, 0});  // toggle 0 again
  CHECK_EQUAL(0x80, r->data[0]);
  CHECK_EQUAL(0x1008, u16(r->data + 1));
  CHECK_EQUAL(0, r->data[3]);
  CHECK_EQUAL(abort_code::kToggle, u32(r->data + 4));
  // the abort ended the transfer
  CHECK_EQUAL(abort_code::kUnknownCommand, Master::abort_of(m.sdo(kNode, {0x70, 0, 0, 0, 0, 0, 0, 0})));
  // a toggle of 1 on the first segment is wrong too
  CHECK_EQUAL(0x41, m.sdo_upload(kNode, 0x1008, 0)->data[0]);
  CHECK_EQUAL(abort_code::kToggle, Master::abort_of(m.sdo(kNode, {0x70, 0, 0, 0, 0, 0, 0, 0})));
}

TEST(Cia402Drive, SegmentedDownloadWithSizeIndicated) {
  boot();
  const CanFrame* r = m.initiate_segmented(kNode, 0x60FF, 0, 4);
  CHECK_EQUAL(0x60, r->data[0]);
  CHECK_EQUAL(0x60FF, u16(r->data + 1));
  CHECK_EQUAL(0, r->data[3]);
  CHECK_EQUAL(0, drive.target_velocity());  // written with the last segment
  const uint32_t v = uint32_t(-123456);
  r = m.download_segment(kNode, 0, true, {uint8_t(v), uint8_t(v >> 8), uint8_t(v >> 16), uint8_t(v >> 24)});
  CHECK_EQUAL(0x20, r->data[0]);  // scs 1, toggle 0
  CHECK_EQUAL(0u, u32(r->data + 4));
  CHECK_EQUAL(-123456, drive.target_velocity());
  // 0x1016:01, the u32 entry of an ARRAY
  CHECK_EQUAL(0x60, m.initiate_segmented(kNode, 0x1016, 1, 4)->data[0]);
  CHECK_EQUAL(0x20, m.download_segment(kNode, 0, true, {150, 0, kMasterNode, 0})->data[0]);
  CHECK_EQUAL(kConsumerEntry, drive.heartbeat_consumer());
}

TEST(Cia402Drive, SegmentedDownloadInSegmentsWithoutSize) {
  boot();
  CHECK_EQUAL(0x60, m.initiate_segmented(kNode, 0x1017, 0, 0)->data[0]);
  CHECK_EQUAL(0x20, m.download_segment(kNode, 0, false, {0x2C})->data[0]);  // toggle 0
  CHECK_EQUAL(0, drive.heartbeat_ms());
  CHECK_EQUAL(0x30, m.download_segment(kNode, 1, true, {0x01})->data[0]);  // toggle 1, last
  CHECK_EQUAL(300, drive.heartbeat_ms());
  // four segments of one byte each, toggles 0 1 0 1
  CHECK_EQUAL(0x60, m.initiate_segmented(kNode, 0x60FF, 0, 4)->data[0]);
  CHECK_EQUAL(0x20, m.download_segment(kNode, 0, false, {0x78})->data[0]);
  CHECK_EQUAL(0x30, m.download_segment(kNode, 1, false, {0x56})->data[0]);
  CHECK_EQUAL(0x20, m.download_segment(kNode, 0, false, {0x34})->data[0]);
  CHECK_EQUAL(0x30, m.download_segment(kNode, 1, true, {0x12})->data[0]);
  CHECK_EQUAL(0x12345678, drive.target_velocity());
}

TEST(Cia402Drive, SegmentedDownloadSizeAndValueChecks) {
  boot();
  // indicated size is not the object's (u16)
  const CanFrame* r = m.initiate_segmented(kNode, 0x1017, 0, 4);
  CHECK_EQUAL(0x1017, u16(r->data + 1));
  CHECK_EQUAL(abort_code::kSizeMismatch, Master::abort_of(r));
  // more bytes delivered than the object has: aborted as they come, with the transfer's multiplexer
  CHECK_EQUAL(0x60, m.initiate_segmented(kNode, 0x1017, 0, 0)->data[0]);
  r = m.download_segment(kNode, 0, true, {1, 2, 3, 4});
  CHECK_EQUAL(0x80, r->data[0]);
  CHECK_EQUAL(0x1017, u16(r->data + 1));
  CHECK_EQUAL(abort_code::kSizeMismatch, u32(r->data + 4));
  CHECK_EQUAL(0, drive.heartbeat_ms());
  // fewer: aborted at the last segment
  CHECK_EQUAL(0x60, m.initiate_segmented(kNode, 0x60FF, 0, 0)->data[0]);
  CHECK_EQUAL(abort_code::kSizeMismatch, Master::abort_of(m.download_segment(kNode, 0, true, {1, 2})));
  CHECK_EQUAL(0, drive.target_velocity());
  // the written value goes through the checks of an expedited download
  CHECK_EQUAL(0x60, m.initiate_segmented(kNode, 0x6060, 0, 1)->data[0]);
  CHECK_EQUAL(abort_code::kValueRange, Master::abort_of(m.download_segment(kNode, 0, true, {5})));
  CHECK_EQUAL(0x60, m.initiate_segmented(kNode, 0x6060, 0, 1)->data[0]);
  CHECK_EQUAL(0x20, m.download_segment(kNode, 0, true, {3})->data[0]);
  CHECK_EQUAL(3, drive.mode());
  m.nmt(0x01, kNode);  // PDO parameters only in pre-operational
  CHECK_EQUAL(0x60, m.initiate_segmented(kNode, 0x1800, 5, 2)->data[0]);
  CHECK_EQUAL(abort_code::kDeviceState, Master::abort_of(m.download_segment(kNode, 0, true, {10, 0})));
}

TEST(Cia402Drive, SegmentedDownloadToggleErrorAborts) {
  boot();
  CHECK_EQUAL(0x60, m.initiate_segmented(kNode, 0x60FF, 0, 4)->data[0]);
  const CanFrame* r = m.download_segment(kNode, 1, true, {1, 0, 0, 0});  // the first toggle is 0
  CHECK_EQUAL(0x80, r->data[0]);
  CHECK_EQUAL(0x60FF, u16(r->data + 1));
  CHECK_EQUAL(abort_code::kToggle, u32(r->data + 4));
  CHECK_EQUAL(0, drive.target_velocity());
  // the transfer is gone: the right segment now is out of place
  CHECK_EQUAL(abort_code::kUnknownCommand, Master::abort_of(m.download_segment(kNode, 0, true, {1, 0, 0, 0})));
  // a repeated toggle in the middle
  CHECK_EQUAL(0x60, m.initiate_segmented(kNode, 0x60FF, 0, 4)->data[0]);
  CHECK_EQUAL(0x20, m.download_segment(kNode, 0, false, {1, 0})->data[0]);
  CHECK_EQUAL(abort_code::kToggle, Master::abort_of(m.download_segment(kNode, 0, true, {0, 0})));
  CHECK_EQUAL(0, drive.target_velocity());
}

TEST(Cia402Drive, SegmentedTransferTimesOutAfterOneSecondWithoutASegment) {
  boot();
  CHECK_EQUAL(0x60, m.initiate_segmented(kNode, 0x60FF, 0, 4)->data[0]);
  m.advance(600000);
  CHECK_EQUAL(0x20, m.download_segment(kNode, 0, false, {1, 0})->data[0]);  // restarts the timer
  m.log.clear();
  m.advance(1000000);  // exactly 1 s since that segment: still in time
  CHECK_EQUAL(0, m.count(0x583));
  m.advance(1000);
  CHECK_EQUAL(1, m.count(0x583));
  const CanFrame* r = m.last(0x583);
  CHECK_EQUAL(0x80, r->data[0]);
  CHECK_EQUAL(0x60FF, u16(r->data + 1));
  CHECK_EQUAL(0, r->data[3]);
  CHECK_EQUAL(abort_code::kTimeout, u32(r->data + 4));
  m.advance(5000000);
  CHECK_EQUAL(1, m.count(0x583));  // once
  CHECK_EQUAL(abort_code::kUnknownCommand, Master::abort_of(m.download_segment(kNode, 1, true, {0, 0})));
  CHECK_EQUAL(0, drive.target_velocity());
  // an upload too
  CHECK_EQUAL(0x41, m.sdo_upload(kNode, 0x1008, 0)->data[0]);
  m.log.clear();
  m.advance(1001000);
  CHECK_EQUAL(abort_code::kTimeout, Master::abort_of(m.last(0x583)));
  CHECK_EQUAL(0x1008, u16(m.last(0x583)->data + 1));
}

TEST(Cia402Drive, InitiateClientAbortAndNmtCancelATransfer) {
  boot();
  // a new initiate (here an expedited upload) ends the download in progress
  CHECK_EQUAL(0x60, m.initiate_segmented(kNode, 0x60FF, 0, 4)->data[0]);
  CHECK_EQUAL(0x43, m.sdo_upload(kNode, 0x1000, 0)->data[0]);
  CHECK_EQUAL(abort_code::kUnknownCommand, Master::abort_of(m.download_segment(kNode, 0, true, {1, 0, 0, 0})));
  CHECK_EQUAL(0, drive.target_velocity());
  // one upload replaces another
  CHECK_EQUAL(0x41, m.sdo_upload(kNode, 0x1008, 0)->data[0]);
  CHECK_EQUAL(0x00, m.sdo(kNode, {0x60, 0, 0, 0, 0, 0, 0, 0})->data[0]);
  STRCMP_EQUAL(sim::kSoftwareVersion, m.upload_string(kNode, 0x100A).c_str());
  // a download segment during an upload is out of place, and ends the upload
  CHECK_EQUAL(0x41, m.sdo_upload(kNode, 0x1008, 0)->data[0]);
  const CanFrame* r = m.download_segment(kNode, 0, true, {1});
  CHECK_EQUAL(0x1008, u16(r->data + 1));  // the transfer's multiplexer
  CHECK_EQUAL(abort_code::kUnknownCommand, Master::abort_of(r));
  CHECK_EQUAL(abort_code::kUnknownCommand, Master::abort_of(m.sdo(kNode, {0x60, 0, 0, 0, 0, 0, 0, 0})));
  // an abort from the client: not answered, the transfer is over
  CHECK_EQUAL(0x41, m.sdo_upload(kNode, 0x1008, 0)->data[0]);
  CHECK(m.sdo(kNode, {0x80, 0x08, 0x10, 0x00, 0x00, 0x00, 0x04, 0x05}) == nullptr);
  CHECK_EQUAL(abort_code::kUnknownCommand, Master::abort_of(m.sdo(kNode, {0x60, 0, 0, 0, 0, 0, 0, 0})));
  // NMT stop, and a reset communication
  CHECK_EQUAL(0x41, m.sdo_upload(kNode, 0x1008, 0)->data[0]);
  m.nmt(0x02, kNode);
  m.nmt(0x80, kNode);
  CHECK_EQUAL(abort_code::kUnknownCommand, Master::abort_of(m.sdo(kNode, {0x60, 0, 0, 0, 0, 0, 0, 0})));
  CHECK_EQUAL(0x60, m.initiate_segmented(kNode, 0x60FF, 0, 4)->data[0]);
  m.nmt(0x82, kNode);
  m.advance(2000);  // boot-up again
  CHECK_EQUAL(abort_code::kUnknownCommand, Master::abort_of(m.download_segment(kNode, 0, true, {1, 0, 0, 0})));
  m.log.clear();
  m.advance(2000000);
  CHECK_EQUAL(0, m.count(0x583));  // nothing left to time out
}

TEST(Cia402Drive, PdoMappingIsWritableOnlyWhenDisabledInPreOperational) {
  boot();
  // an enabled PDO's mapping cannot change
  CHECK_EQUAL(abort_code::kDeviceState, m.write(kNode, 0x1A00, 0, 0, 1));
  CHECK_EQUAL(abort_code::kDeviceState, m.write(kNode, 0x1A00, 2, 0x60640020, 4));
  // nor can a valid COB-ID be replaced by another valid one
  CHECK_EQUAL(abort_code::kValueRange, m.write(kNode, 0x1800, 1, 0x190, 4));
  CHECK_EQUAL(abort_code::kValueRange, m.write(kNode, 0x1800, 1, 0x20000183u, 4));  // 29-bit
  CHECK_EQUAL(0u, m.write(kNode, 0x1800, 1, 0x80000183u, 4));                       // disable
  // CiA 301's restricted identifiers are refused (the fuzzer put a TPDO on the drive's SDO answers)
  CHECK_EQUAL(abort_code::kValueRange, m.write(kNode, 0x1800, 1, 0x583, 4));
  CHECK_EQUAL(abort_code::kValueRange, m.write(kNode, 0x1800, 1, 0x703, 4));
  // entries only while the count is 0
  CHECK_EQUAL(abort_code::kDeviceState, m.write(kNode, 0x1A00, 2, 0x60640020, 4));
  CHECK_EQUAL(0u, m.write(kNode, 0x1A00, 0, 0, 1));
  CHECK_EQUAL(abort_code::kNotMappable, m.write(kNode, 0x1A00, 1, 0x60FF0020, 4));  // an RPDO object
  CHECK_EQUAL(abort_code::kNotMappable, m.write(kNode, 0x1A00, 1, 0x60410020, 4));  // wrong length
  CHECK_EQUAL(abort_code::kNotMappable, m.write(kNode, 0x1A00, 1, 0x10000020, 4));
  CHECK_EQUAL(0u, m.write(kNode, 0x1A00, 1, 0x60410010, 4));
  CHECK_EQUAL(0u, m.write(kNode, 0x1A00, 2, 0x60640020, 4));
  CHECK_EQUAL(0u, m.write(kNode, 0x1A00, 3, 0x606C0020, 4));
  CHECK_EQUAL(abort_code::kMappingTooLong, m.write(kNode, 0x1A00, 0, 3, 1));  // 80 bits
  CHECK_EQUAL(abort_code::kValueRange, m.write(kNode, 0x1A00, 0, 9, 1));
  CHECK_EQUAL(abort_code::kNotMappable, m.write(kNode, 0x1A00, 0, 4, 1));  // entry 4 is empty
  CHECK_EQUAL(0u, m.write(kNode, 0x1A00, 0, 2, 1));
  // TPDO: SYNC types 1..240 and event-driven 254/255; not acyclic (0), reserved or RTR-only
  CHECK_EQUAL(abort_code::kValueRange, m.write(kNode, 0x1800, 2, 0, 1));
  CHECK_EQUAL(abort_code::kValueRange, m.write(kNode, 0x1800, 2, 241, 1));
  CHECK_EQUAL(abort_code::kValueRange, m.write(kNode, 0x1800, 2, 253, 1));
  CHECK_EQUAL(0u, m.write(kNode, 0x1800, 2, 254, 1));
  CHECK_EQUAL(0u, m.write(kNode, 0x1800, 2, 255, 1));
  CHECK_EQUAL(0u, m.write(kNode, 0x1800, 5, 250, 2));
  CHECK_EQUAL(0u, m.write(kNode, 0x1800, 2, 1, 1));
  CHECK_EQUAL(abort_code::kValueRange, m.write(kNode, 0x1400, 2, 250, 1));
  CHECK_EQUAL(abort_code::kDeviceState, m.write(kNode, 0x1600, 0, 0, 1));  // RPDO1 still enabled
  CHECK_EQUAL(0u, m.write(kNode, 0x1400, 1, 0x80000203u, 4));
  CHECK_EQUAL(0u, m.write(kNode, 0x1600, 0, 0, 1));
  CHECK_EQUAL(abort_code::kNotMappable, m.write(kNode, 0x1600, 1, 0x60640020, 4));  // a TPDO object
  CHECK_EQUAL(0u, m.write(kNode, 0x1600, 1, 0x60FF0020, 4));
  CHECK_EQUAL(0u, m.write(kNode, 0x1800, 1, 0x183, 4));  // enable again
  uint32_t v = 0;
  m.read(kNode, 0x1A00, 0, &v);
  CHECK_EQUAL(2u, v & 0xFF);
  m.read(kNode, 0x1A00, 2, &v);
  CHECK_EQUAL(0x60640020u, v);
  m.read(kNode, 0x1800, 5, &v);
  CHECK_EQUAL(250u, v & 0xFFFF);
  // in operational every PDO parameter is refused, even of a disabled PDO
  m.nmt(0x01, kNode);
  CHECK_EQUAL(abort_code::kDeviceState, m.write(kNode, 0x1800, 1, 0x80000183u, 4));
  CHECK_EQUAL(abort_code::kDeviceState, m.write(kNode, 0x1A00, 0, 0, 1));
  CHECK_EQUAL(abort_code::kDeviceState, m.write(kNode, 0x1400, 2, 1, 1));
  CHECK_EQUAL(abort_code::kDeviceState, m.write(kNode, 0x1801, 5, 10, 2));
}

TEST(Cia402Drive, PowerOnPdosAreNotTheContractsMapping) {
  operational();
  // Before the remap (drive fresh from reset): TPDO1 statusword only, no TPDO2.
  Cia402Drive fresh;
  sim::SimCanNetwork n;
  hal::CanBus* master = n.attach();
  FakeAxis a;
  fresh.configure(sim::Cia402DriveConfig{}, n.attach(), &a);
  fresh.power_on(0);
  fresh.tick(0);
  CanFrame f = make(0x000, {0x01, 0x01});
  master->send(f);
  fresh.poll(0);
  master->send(make(0x080, {}));
  fresh.poll(0);
  int tpdo1 = 0, tpdo2 = 0;
  while (master->receive(&f) == CanResult::Ok) {
    if (f.id == 0x181) {
      ++tpdo1;
      CHECK_EQUAL(2, f.dlc);
    }
    if (f.id == 0x281) ++tpdo2;
  }
  CHECK_EQUAL(1, tpdo1);
  CHECK_EQUAL(0, tpdo2);
}

TEST(Cia402Drive, EnableSequenceByControlword) {
  operational();
  CHECK_EQUAL(0x0240, drive.statusword());
  // statusword → state by the README's masks
  CHECK_EQUAL(0x21, m.step_controlword(kNode, 0x06) & 0x6F);
  CHECK_EQUAL(0x23, m.step_controlword(kNode, 0x07) & 0x6F);
  CHECK_EQUAL(0x27, m.step_controlword(kNode, 0x0F) & 0x6F);
  CHECK_EQUAL(int(Cia402State::OperationEnabled), int(drive.state()));
  // disable operation, then shutdown from operation enabled, then disable voltage
  CHECK_EQUAL(0x0233, m.step_controlword(kNode, 0x07));
  CHECK_EQUAL(0x0237, m.step_controlword(kNode, 0x0F));
  CHECK_EQUAL(0x0231, m.step_controlword(kNode, 0x06));
  CHECK_EQUAL(0x0240, m.step_controlword(kNode, 0x00));
  // enable from switch on disabled needs shutdown first; 0x0F from ready to switch on goes straight through
  CHECK_EQUAL(0x0240, m.step_controlword(kNode, 0x0F));
  CHECK_EQUAL(0x0231, m.step_controlword(kNode, 0x06));
  CHECK_EQUAL(0x0237, m.step_controlword(kNode, 0x0F));
  // quick stop from a standstill: quick stop active, then switch on disabled once stopped
  m.rpdo(kNode, 0x02, 0);
  m.advance(10000);
  m.sync();
  CHECK_EQUAL(int(Cia402State::SwitchOnDisabled), int(drive.state()));
}

TEST(Cia402Drive, ControlwordAppliesAtSyncAndTheNewStatuswordFollowsTheSyncTpdo) {
  operational();
  m.rpdo(kNode, 0x06, 0);
  m.log.clear();
  m.advance(1000);
  CHECK_EQUAL(int(Cia402State::SwitchOnDisabled), int(drive.state()));  // waits for the SYNC
  CHECK_EQUAL(0, m.count(0x283));
  m.log.clear();
  m.sync();
  CHECK_EQUAL(int(Cia402State::ReadyToSwitchOn), int(drive.state()));
  CHECK_EQUAL(2u, m.log.size());
  CHECK_EQUAL(0x183u, m.log[0].id);  // the SYNC's TPDO1, then the changed statusword
  CHECK_EQUAL(0x283u, m.log[1].id);
  CHECK_EQUAL(2, m.log[1].dlc);
  CHECK_EQUAL(0x0231, u16(m.log[1].data));
}

TEST(Cia402Drive, ASynchronousTpdoShowsTheStatuswordBeforeTheSyncsRpdo) {
  boot();
  m.configure(kNode, 9, 50, true);  // the earlier draft: statusword in the synchronous TPDO1
  m.nmt(0x01, kNode);
  m.rpdo(kNode, 0x06, 0);
  m.advance(1000);
  m.log.clear();
  m.sync();
  CHECK_EQUAL(0x0240, u16(m.last(0x183)->data));
  CHECK_EQUAL(int(Cia402State::ReadyToSwitchOn), int(drive.state()));
  CHECK_EQUAL(1, m.count(0x283));  // synchronous TPDO2 (velocity), no event transmission
}

TEST(Cia402Drive, SyncSendsTpdo1WithScaledPositionAndVelocity) {
  operational();
  axis.sample.position_m = 0.5234567;
  axis.sample.velocity_mps = -0.0123456;
  m.advance(10000);
  m.log.clear();
  m.sync();
  const CanFrame* t1 = m.last(0x183);
  CHECK(t1 != nullptr);
  CHECK_EQUAL(8, t1->dlc);
  CHECK_EQUAL(123457, int32_t(u32(t1->data)));      // (0.5234567 − 0.4) m · 1e6
  CHECK_EQUAL(-12346, int32_t(u32(t1->data + 4)));  // −0.0123456 m/s · 1e6
  CHECK_EQUAL(0, m.count(0x283));                   // the statusword did not change
  CHECK_EQUAL(m.now, axis.syncs.back());            // sampled at the SYNC's time
  // one TPDO1 per SYNC, none without
  m.log.clear();
  for (int i = 0; i < 5; ++i) {
    axis.sample.position_m = 0.4 + 0.001 * i;
    m.advance(4000);
    m.sync();
    CHECK_EQUAL(1000 * i, int32_t(u32(m.last(0x183)->data)));
  }
  m.advance(50000);
  CHECK_EQUAL(5, m.count(0x183));
  uint32_t v = 0;
  m.read(kNode, 0x6064, 0, &v);
  CHECK_EQUAL(4000, int32_t(v));  // the last SYNC's sample
  // no PDOs in pre-operational, but the SYNC still samples the axis
  m.nmt(0x80, kNode);
  m.log.clear();
  const size_t samples = axis.syncs.size();
  m.sync();
  CHECK_EQUAL(0, m.count(0x183));
  CHECK_EQUAL(samples + 1, axis.syncs.size());
}

TEST(Cia402Drive, TpdosPackWhateverIsMappedInOrder) {
  boot();
  m.configure(kNode, 9, 50, true);  // TPDO1 statusword + position (6 bytes), TPDO2 velocity (4 bytes)
  m.nmt(0x01, kNode);
  axis.sample.position_m = 0.5234567;
  axis.sample.velocity_mps = -0.0123456;
  m.advance(10000);
  m.log.clear();
  m.sync();
  const CanFrame* t1 = m.last(0x183);
  const CanFrame* t2 = m.last(0x283);
  CHECK(t1 != nullptr && t2 != nullptr);
  CHECK_EQUAL(6, t1->dlc);
  CHECK_EQUAL(0x0240, u16(t1->data));
  CHECK_EQUAL(123457, int32_t(u32(t1->data + 2)));
  CHECK_EQUAL(4, t2->dlc);
  CHECK_EQUAL(-12346, int32_t(u32(t2->data)));
  // four objects of 1 + 2 + 4 + 1 bytes in one TPDO
  m.nmt(0x80, kNode);
  CHECK_EQUAL(0u, m.write(kNode, 0x1800, 1, 0x80000183u, 4));
  CHECK_EQUAL(0u, m.write(kNode, 0x1A00, 0, 0, 1));
  CHECK_EQUAL(0u, m.write(kNode, 0x1A00, 1, 0x60610008, 4));
  CHECK_EQUAL(0u, m.write(kNode, 0x1A00, 2, 0x603F0010, 4));
  CHECK_EQUAL(0u, m.write(kNode, 0x1A00, 3, 0x60640020, 4));
  CHECK_EQUAL(0u, m.write(kNode, 0x1A00, 4, 0x60610008, 4));
  CHECK_EQUAL(0u, m.write(kNode, 0x1A00, 0, 4, 1));
  CHECK_EQUAL(0u, m.write(kNode, 0x1800, 1, 0x183, 4));
  m.nmt(0x01, kNode);
  m.log.clear();
  m.sync();
  t1 = m.last(0x183);
  CHECK_EQUAL(8, t1->dlc);
  CHECK_EQUAL(9, t1->data[0]);
  CHECK_EQUAL(0, u16(t1->data + 1));
  CHECK_EQUAL(123457, int32_t(u32(t1->data + 3)));
  CHECK_EQUAL(9, t1->data[7]);
}

TEST(Cia402Drive, Tpdo2GoesOutOnceOnEnteringOperational) {
  boot();
  m.configure(kNode);
  m.log.clear();
  m.advance(10000);
  CHECK_EQUAL(0, m.count(0x283));  // no PDOs in pre-operational
  m.nmt(0x01, kNode);
  CHECK_EQUAL(1, m.count(0x283));
  CHECK_EQUAL(0x0240, u16(m.last(0x283)->data));
  CHECK_EQUAL(2, m.last(0x283)->dlc);
  CHECK_EQUAL(0, m.count(0x183));  // TPDO1 only at a SYNC
  m.nmt(0x01, 0);                  // already operational: nothing new
  m.advance(50000);
  CHECK_EQUAL(1, m.count(0x283));
  m.nmt(0x80, kNode);
  m.nmt(0x01, kNode);
  CHECK_EQUAL(2, m.count(0x283));
}

TEST(Cia402Drive, Tpdo2GoesOutWhenTheStatuswordChangesAndOnlyThen) {
  operational();
  m.log.clear();
  for (int i = 0; i < 8; ++i) {  // 80 ms without a change (event timer 100 ms)
    m.advance(10000);
    m.sync();
  }
  CHECK_EQUAL(8, m.count(0x183));
  CHECK_EQUAL(0, m.count(0x283));
  m.step_controlword(kNode, 0x06);
  CHECK_EQUAL(1, m.count(0x283));
  CHECK_EQUAL(0x0231, u16(m.last(0x283)->data));
  m.step_controlword(kNode, 0x06);  // the same command again: no change, no TPDO2
  CHECK_EQUAL(1, m.count(0x283));
  // a change the drive makes by itself: fault reaction active, then fault (at the next tick)
  m.log.clear();
  drive.inject_fault(0x2310);
  m.advance(1000);
  CHECK_EQUAL(3u, m.log.size());
  CHECK_EQUAL(0x083u, m.log[0].id);  // EMCY first
  CHECK_EQUAL(0x283u, m.log[1].id);
  CHECK_EQUAL(0x020F, u16(m.log[1].data));
  CHECK_EQUAL(0x283u, m.log[2].id);
  CHECK_EQUAL(0x0208, u16(m.log[2].data));
}

TEST(Cia402Drive, Tpdo2EventTimerRepeatsTheStatusword) {
  operational();              // event timer 100 ms
  const uint64_t t0 = m.now;  // TPDO2 sent on entering operational
  m.log.clear();
  for (int i = 0; i < 1000; ++i) m.advance(1000);  // 1 s in 1 ms steps, no SYNC
  CHECK_EQUAL(10, m.count(0x283));
  uint64_t previous = t0;
  for (const CanFrame& f : m.log) {
    if (f.id != 0x283) continue;
    CHECK_EQUAL(0x0240, u16(f.data));
    CHECK_EQUAL(100000u, f.timestamp_us - previous);
    previous = f.timestamp_us;
  }
  // a change restarts the period
  m.advance(30000);
  m.rpdo(kNode, 0x06, 0);
  m.sync();
  const uint64_t changed = m.now;
  m.log.clear();
  for (int i = 0; i < 150; ++i) m.advance(1000);
  CHECK_EQUAL(1, m.count(0x283));
  CHECK_EQUAL(changed + 100000, m.last(0x283)->timestamp_us);
  CHECK_EQUAL(0x0231, u16(m.last(0x283)->data));
}

TEST(Cia402Drive, Tpdo2WithoutEventTimerOnlyOnChange) {
  boot();
  m.configure(kNode, 9, 0, false, 0);
  m.nmt(0x01, kNode);
  m.log.clear();
  for (int i = 0; i < 50; ++i) m.advance(10000);
  CHECK_EQUAL(0, m.count(0x283));
  CHECK_EQUAL(0x0231, m.step_controlword(kNode, 0x06));
  CHECK_EQUAL(1, m.count(0x283));
}

TEST(Cia402Drive, TargetVelocityIsAppliedAtTheNextSync) {
  enabled();
  m.rpdo(kNode, 0x0F, 25000);  // 25 mm/s
  m.advance(5000);
  DOUBLES_EQUAL(0.0, axis.last_command(), 0.0);
  m.sync();
  DOUBLES_EQUAL(0.025, axis.last_command(), 1e-12);
  DOUBLES_EQUAL(0.025, drive.velocity_setpoint(), 1e-12);
  // leaving operation enabled commands zero at once
  m.rpdo(kNode, 0x07, 25000);
  m.advance(10000);
  m.sync();
  DOUBLES_EQUAL(0.0, axis.last_command(), 0.0);
}

TEST(Cia402Drive, QuickStopDeceleratesAtTheLimit) {
  enabled();
  m.rpdo(kNode, 0x0F, 200000);  // 0.2 m/s
  m.advance(10000);
  m.sync();
  DOUBLES_EQUAL(0.2, axis.last_command(), 1e-12);
  m.rpdo(kNode, 0x02, 200000);
  m.advance(10000);
  m.log.clear();
  m.sync();  // quick stop applied: 0.2 − 4 m/s² · 10 ms
  CHECK_EQUAL(int(Cia402State::QuickStopActive), int(drive.state()));
  CHECK_EQUAL(0x0217, u16(m.last(0x283)->data));
  DOUBLES_EQUAL(0.16, axis.last_command(), 1e-12);
  m.advance(10000);
  m.sync();
  DOUBLES_EQUAL(0.12, axis.last_command(), 1e-12);
  for (int i = 0; i < 3; ++i) {
    m.advance(10000);
    m.sync();
  }
  DOUBLES_EQUAL(0.0, axis.last_command(), 1e-12);
  CHECK_EQUAL(int(Cia402State::SwitchOnDisabled), int(drive.state()));
  CHECK_EQUAL(0x0240, m.statusword[kNode]);  // reported when the ramp ended
}

TEST(Cia402Drive, ProfileVelocityRampsAtTheAccelerationLimit) {
  enabled(3);
  m.rpdo(kNode, 0x0F, 100000);  // 0.1 m/s
  // applied at the first SYNC, ramped by 4 m/s² over each 10 ms SYNC period
  const double expected[] = {0.04, 0.08, 0.1, 0.1};
  for (double e : expected) {
    m.advance(10000);
    m.sync();
    DOUBLES_EQUAL(e, axis.last_command(), 1e-12);
  }
}

TEST(Cia402Drive, HeartbeatPeriodAndStateByte) {
  boot();
  m.advance(1000);
  CHECK_EQUAL(0u, m.write(kNode, 0x1017, 0, 50, 2));
  const uint64_t t0 = m.now;
  m.log.clear();
  for (int i = 0; i < 1000; ++i) m.advance(1000);  // 1 s in 1 ms steps
  CHECK_EQUAL(20, m.count(0x703));
  std::vector<uint64_t> times;
  for (const CanFrame& f : m.log) {
    if (f.id != 0x703) continue;
    CHECK_EQUAL(1, f.dlc);
    CHECK_EQUAL(0x7F, f.data[0]);
    times.push_back(f.timestamp_us);
  }
  CHECK_EQUAL(t0 + 50000, times.front());
  for (size_t i = 1; i < times.size(); ++i) CHECK_EQUAL(50000u, times[i] - times[i - 1]);
  CHECK_EQUAL(0u, m.write(kNode, 0x1017, 0, 0, 2));
  m.log.clear();
  m.advance(200000);
  CHECK_EQUAL(0, m.count(0x703));
}

TEST(Cia402Drive, InjectedFaultSendsEmcyAndLatchesUntilReset) {
  enabled();
  m.rpdo(kNode, 0x0F, 50000);
  m.advance(10000);
  m.sync();
  m.log.clear();
  drive.inject_fault(0x2310);  // over-current, transient
  CHECK_EQUAL(int(Cia402State::FaultReactionActive), int(drive.state()));
  DOUBLES_EQUAL(0.0, axis.last_command(), 0.0);
  const CanFrame* e = m.last(0x083);
  CHECK(e == nullptr);  // not yet collected: it is on the bus
  m.advance(1000);
  e = m.last(0x083);
  CHECK(e != nullptr);
  CHECK_EQUAL(8, e->dlc);
  CHECK_EQUAL(0x2310, u16(e->data));
  CHECK_EQUAL(0x03, e->data[2]);  // generic + current
  for (int i = 3; i < 8; ++i) CHECK_EQUAL(0, e->data[i]);
  CHECK_EQUAL(int(Cia402State::Fault), int(drive.state()));
  CHECK_EQUAL(0x08, u16(m.last(0x283)->data) & 0x4F);
  uint32_t v = 0;
  m.read(kNode, 0x603F, 0, &v);
  CHECK_EQUAL(0x2310u, v & 0xFFFF);
  // enable commands are ignored in fault; a fault reset (rising edge of bit 7) clears it
  CHECK_EQUAL(0x0208, m.step_controlword(kNode, 0x0F));
  m.rpdo(kNode, 0x80, 0);
  m.advance(10000);
  m.log.clear();
  m.sync();
  m.advance(1000);
  CHECK_EQUAL(int(Cia402State::SwitchOnDisabled), int(drive.state()));
  const CanFrame* cleared = m.last(0x083);
  CHECK(cleared != nullptr);
  CHECK_EQUAL(0x0000, u16(cleared->data));  // EMCY "error reset"
  CHECK_EQUAL(0x00, cleared->data[2]);
  CHECK_EQUAL(0, drive.error_code());
  CHECK_EQUAL(0x0231, m.step_controlword(kNode, 0x06));
}

TEST(Cia402Drive, PersistentFaultNeedsItsCauseGoneBeforeReset) {
  enabled();
  drive.inject_fault(0x7305, true);  // encoder
  m.advance(1000);
  CHECK_EQUAL(0x7305, u16(m.last(0x083)->data));
  CHECK_EQUAL(0x01, m.last(0x083)->data[2]);
  CHECK_EQUAL(0x0208, m.step_controlword(kNode, 0x80));  // cause still there
  drive.clear_fault_cause();
  CHECK_EQUAL(0x0208, m.step_controlword(kNode, 0x80));  // needs a new rising edge: a held bit does nothing
  CHECK_EQUAL(0x0208, m.step_controlword(kNode, 0x00));
  CHECK_EQUAL(0x0240, m.step_controlword(kNode, 0x80));
}

TEST(Cia402Drive, ResetCommunicationKeepsALatchedFault) {
  enabled();
  drive.inject_fault(0x2310);  // transient: the cause is gone, the fault stays latched
  m.advance(1000);
  m.nmt(0x82, kNode);
  m.advance(2000);
  CHECK_EQUAL(int(NmtState::PreOperational), int(drive.nmt_state()));
  CHECK_EQUAL(int(Cia402State::Fault), int(drive.state()));
  CHECK_EQUAL(0x2310, drive.error_code());
  m.configure(kNode);
  m.nmt(0x01, kNode);
  CHECK_EQUAL(0x0208, m.statusword[kNode]);  // reported on entering operational
  CHECK_EQUAL(0x0240, m.step_controlword(kNode, 0x80));
  CHECK_EQUAL(0, drive.error_code());
}

TEST(Cia402Drive, PersistentFaultReappearsAfterResetNode) {
  boot();
  drive.inject_fault(0x7305, true);
  m.log.clear();
  m.nmt(0x81, kNode);
  m.advance(2000);
  CHECK_EQUAL(0x00, m.last(0x703)->data[0]);
  CHECK_EQUAL(0x7305, u16(m.last(0x083)->data));
  CHECK_EQUAL(int(Cia402State::Fault), int(drive.state()));
}

TEST(Cia402Drive, SilentNodeSendsNothingAndIgnoresEverything) {
  enabled();
  drive.stop_heartbeat();  // cable pulled
  m.log.clear();
  for (int i = 0; i < 20; ++i) {
    m.advance(10000);
    m.sync();
  }
  CHECK(m.sdo_upload(kNode, 0x1000, 0) == nullptr);
  m.nmt(0x80, kNode);
  CHECK_EQUAL(0u, m.log.size());
  CHECK_EQUAL(int(NmtState::Operational), int(drive.nmt_state()));
  drive.set_silent(false);
  m.advance(50000);
  CHECK_EQUAL(1, m.count(0x703));
  m.sync();
  CHECK_EQUAL(1, m.count(0x183));
}

TEST(Cia402Drive, DroppedTpdosKeepHeartbeatAndSdo) {
  enabled();
  drive.drop_tpdo(true);
  m.log.clear();
  for (int i = 0; i < 10; ++i) {
    m.advance(10000);
    m.sync();
  }
  CHECK_EQUAL(0, m.count(0x183));
  CHECK_EQUAL(0, m.count(0x283));
  CHECK_EQUAL(2, m.count(0x703));
  CHECK_EQUAL(0u, m.read(kNode, 0x1000, 0));
  // RPDOs are still applied
  m.rpdo(kNode, 0x07, 0);
  m.sync();
  CHECK_EQUAL(int(Cia402State::SwitchedOn), int(drive.state()));
  drive.drop_tpdo(false);
  m.log.clear();
  m.sync();
  CHECK_EQUAL(1, m.count(0x183));
  CHECK_EQUAL(1, m.count(0x283));  // the change made while dropping goes out now
  CHECK_EQUAL(0x0233, u16(m.last(0x283)->data));
}

TEST(Cia402Drive, SdoMuteLeavesRequestsUnansweredAndUnexecuted) {
  enabled();
  drive.set_sdo_mute(true);
  CHECK_EQUAL(0xFFFFFFFFu, m.read(kNode, 0x1000, 0));
  CHECK_EQUAL(0xFFFFFFFFu, m.write(kNode, 0x1017, 0, 10, 2));
  CHECK_EQUAL(50, drive.heartbeat_ms());
  m.log.clear();
  m.advance(10000);
  m.sync();
  CHECK_EQUAL(1, m.count(0x183));
  m.advance(50000);
  CHECK(m.count(0x703) >= 1);
  drive.set_sdo_mute(false);
  CHECK_EQUAL(0u, m.read(kNode, 0x1000, 0));
}

TEST(Cia402Drive, RejectingModeNineLeavesProfileVelocity) {
  drive.reject_mode_9(true);
  boot();
  uint32_t v = 0;
  CHECK_EQUAL(0u, m.read(kNode, 0x6502, 0, &v));
  CHECK_EQUAL(0x004u, v);
  CHECK_EQUAL(0u, v & 0x100);
  CHECK_EQUAL(abort_code::kValueRange, m.write(kNode, 0x6060, 0, 9, 1));
  CHECK_EQUAL(0u, m.write(kNode, 0x6060, 0, 3, 1));
  CHECK_EQUAL(0u, m.read(kNode, 0x6061, 0, &v));
  CHECK_EQUAL(3u, v & 0xFF);
}

TEST(Cia402Drive, ShortRpdoRaisesOneEmcy) {
  enabled();
  m.log.clear();
  m.send(make(0x203, {0x0F, 0x00}));
  m.send(make(0x203, {0x0F, 0x00}));
  m.advance(1000);
  CHECK_EQUAL(1, m.count(0x083));
  CHECK_EQUAL(0x8210, u16(m.last(0x083)->data));
  CHECK_EQUAL(int(Cia402State::OperationEnabled), int(drive.state()));  // not a drive fault
}

TEST(Cia402Drive, LeavingOperationalStopsTheLeg) {
  enabled();
  m.rpdo(kNode, 0x0F, 100000);
  m.advance(10000);
  m.sync();
  m.nmt(0x80, kNode);
  CHECK_EQUAL(int(Cia402State::QuickStopActive), int(drive.state()));
  for (int i = 0; i < 3; ++i) {
    m.advance(10000);
    m.sync();
  }
  CHECK_EQUAL(int(Cia402State::SwitchOnDisabled), int(drive.state()));
  DOUBLES_EQUAL(0.0, axis.last_command(), 0.0);
}

TEST(Cia402Drive, BusOffEndpointCountsFailedSends) {
  boot();
  CHECK_EQUAL(0u, m.write(kNode, 0x1017, 0, 10, 2));
  drive_ep->force_bus_off();
  for (int i = 0; i < 30; ++i) m.advance(1000);
  CHECK(drive.stats().tx_failed >= 3);
  CHECK_EQUAL(int(CanResult::Ok), int(drive_ep->recover()));
  m.advance(2000);
  m.log.clear();
  m.advance(10000);
  CHECK_EQUAL(1, m.count(0x703));
}

// ------------------------------------------------- heartbeat consumer

TEST(Cia402Drive, HeartbeatConsumerEntryBySdo) {
  boot();
  const CanFrame* r = m.sdo_upload(kNode, 0x1016, 0);
  CHECK_EQUAL(0x4F, r->data[0]);  // u8
  CHECK_EQUAL(1u, u32(r->data + 4));
  r = m.sdo_upload(kNode, 0x1016, 1);
  CHECK_EQUAL(0x43, r->data[0]);      // u32
  CHECK_EQUAL(0u, u32(r->data + 4));  // default: off
  CHECK_EQUAL(abort_code::kReadOnly, m.write(kNode, 0x1016, 0, 1, 1));
  CHECK_EQUAL(abort_code::kReadOnly, m.write(kNode, 0x1016, 0, 1, 4));  // read-only before the size check
  CHECK_EQUAL(abort_code::kSizeMismatch, m.write(kNode, 0x1016, 1, 150, 2));
  CHECK_EQUAL(abort_code::kSizeMismatch, m.write(kNode, 0x1016, 1, 150, 1));
  CHECK_EQUAL(abort_code::kNoSubindex, m.read(kNode, 0x1016, 2));
  CHECK_EQUAL(abort_code::kNoSubindex, m.write(kNode, 0x1016, 2, 150, 4));
  CHECK_EQUAL(0u, drive.heartbeat_consumer());
  CHECK_EQUAL(0u, m.write(kNode, 0x1016, 1, kConsumerEntry, 4));  // pre-operational
  uint32_t v = 0;
  CHECK_EQUAL(0u, m.read(kNode, 0x1016, 1, &v));
  CHECK_EQUAL(kConsumerEntry, v);
  // expedited without size indication: taken as the object's size
  CHECK_EQUAL(0x60, m.sdo(kNode, {0x22, 0x16, 0x10, 0x01, 100, 0, kMasterNode, 0})->data[0]);
  CHECK_EQUAL(uint32_t(kMasterNode) << 16 | 100, drive.heartbeat_consumer());
  m.nmt(0x01, kNode);
  CHECK_EQUAL(0u, m.write(kNode, 0x1016, 1, kConsumerEntry, 4));  // operational
  CHECK_EQUAL(kConsumerEntry, drive.heartbeat_consumer());
  // reset communication and reset node bring it back to 0
  m.nmt(0x82, kNode);
  m.advance(2000);
  CHECK_EQUAL(0u, m.read(kNode, 0x1016, 1, &v));
  CHECK_EQUAL(0u, v);
  CHECK_EQUAL(0u, m.write(kNode, 0x1016, 1, kConsumerEntry, 4));
  m.nmt(0x81, kNode);
  m.advance(2000);
  CHECK_EQUAL(0u, drive.heartbeat_consumer());
}

TEST(Cia402Drive, HeartbeatConsumerDoesNotSuperviseBeforeTheFirstHeartbeat) {
  enabled();
  CHECK_EQUAL(0u, m.write(kNode, 0x1016, 1, kConsumerEntry, 4));
  m.log.clear();
  run(200, 50000, 0);  // 2 s without a heartbeat
  CHECK_EQUAL(int(Cia402State::OperationEnabled), int(drive.state()));
  CHECK_EQUAL(0, m.count(0x083));
  CHECK_FALSE(drive.heartbeat_lost());
  // the first one starts the supervision
  heartbeat();
  const uint64_t t0 = m.now;
  const uint64_t t = silent_until(Cia402State::FaultReactionActive, 1000000);
  CHECK_EQUAL(int(Cia402State::FaultReactionActive), int(drive.state()));
  CHECK(t > t0 + 150000 && t <= t0 + 151000);
}

TEST(Cia402Drive, HeartbeatsKeepTheDriveEnabled) {
  enabled();
  CHECK_EQUAL(0u, m.write(kNode, 0x1016, 1, kConsumerEntry, 4));
  m.log.clear();
  run(500, 50000);  // 5 s, heartbeat every 50 ms
  CHECK_EQUAL(int(Cia402State::OperationEnabled), int(drive.state()));
  CHECK_EQUAL(0, m.count(0x083));
  DOUBLES_EQUAL(0.05, axis.last_command(), 1e-12);
  // 140 ms late is still in time
  heartbeat();
  m.advance(140000);
  m.sync();
  heartbeat();
  run(100, 50000);
  CHECK_EQUAL(int(Cia402State::OperationEnabled), int(drive.state()));
  CHECK_EQUAL(0, m.count(0x083));
}

TEST(Cia402Drive, MissingHeartbeatSendsEmcyAndDeceleratesTheLegToAFault) {
  enabled();
  CHECK_EQUAL(0u, m.write(kNode, 0x1016, 1, kConsumerEntry, 4));
  run(100, 200000);  // 0.2 m/s
  heartbeat();       // the last one: then the master is gone (no heartbeat, SYNC or RPDO)
  const uint64_t t0 = m.now;
  m.log.clear();
  const size_t commands_before = axis.commands.size();
  const size_t syncs_before = axis.syncs.size();
  const uint64_t t = silent_until(Cia402State::FaultReactionActive, 1000000);
  CHECK(t > t0 + 150000 && t <= t0 + 151000);          // 150 ms ± one 1 ms tick
  CHECK_EQUAL(commands_before, axis.commands.size());  // until then it kept the set-point
  DOUBLES_EQUAL(0.2, drive.velocity_setpoint(), 1e-12);
  m.advance(0);  // collect what went out at t
  CHECK_EQUAL(1, emcys(0x8130));
  const CanFrame* e = m.last(0x083);
  CHECK_EQUAL(8, e->dlc);
  CHECK_EQUAL(0x11, e->data[2]);  // generic + communication
  for (int i = 3; i < 8; ++i) CHECK_EQUAL(0, e->data[i]);
  CHECK_EQUAL(0x8130, drive.error_code());
  CHECK_EQUAL(0x020F, m.statusword[kNode]);
  CHECK(drive.heartbeat_lost());
  // the ramp at 4 m/s²: 0.2 m/s take 50 ms, every tick brings the axis to its time and commands the set-point
  m.advance(10000);
  DOUBLES_EQUAL(0.16, axis.last_command(), 1e-9);
  const uint64_t end = silent_until(Cia402State::Fault, 1000000);
  CHECK(end >= t + 49000 && end <= t + 51000);
  DOUBLES_EQUAL(0.0, axis.last_command(), 0.0);
  CHECK(axis.syncs.size() >= syncs_before + 40);  // one per tick (1 ms after the first 10 ms step)
  for (size_t i = commands_before + 1; i < axis.commands.size(); ++i) {
    CHECK(axis.commands[i] <= axis.commands[i - 1]);
    CHECK(axis.commands[i - 1] - axis.commands[i] <= 4.0 * 0.010 + 1e-9);  // 4 m/s² over a 10 ms step at most
  }
  CHECK_EQUAL(0x0208, m.statusword[kNode]);
  CHECK_EQUAL(1, emcys(0x8130));  // one EMCY per timeout
  uint32_t v = 0;
  CHECK_EQUAL(0u, m.read(kNode, 0x603F, 0, &v));
  CHECK_EQUAL(0x8130u, v);
  m.log.clear();
  m.advance(1000000);
  CHECK_EQUAL(0, m.count(0x083));
}

TEST(Cia402Drive, HeartbeatFaultResetsOnlyOnceHeartbeatsAreBack) {
  enabled();
  CHECK_EQUAL(0u, m.write(kNode, 0x1016, 1, kConsumerEntry, 4));
  run(50, 100000);
  heartbeat();
  silent_until(Cia402State::Fault, 1000000);
  CHECK_EQUAL(int(Cia402State::Fault), int(drive.state()));
  // the master is back, but its heartbeat is not: the fault stays
  CHECK_EQUAL(0x0208, m.step_controlword(kNode, 0x80));
  CHECK_EQUAL(0x0208, m.step_controlword(kNode, 0x00));
  CHECK_EQUAL(0x0208, m.step_controlword(kNode, 0x80));
  CHECK_EQUAL(0x8130, drive.error_code());
  CHECK_EQUAL(0x0208, m.step_controlword(kNode, 0x00));
  heartbeat();
  CHECK_FALSE(drive.heartbeat_lost());
  m.log.clear();
  CHECK_EQUAL(0x0240, m.step_controlword(kNode, 0x80));
  CHECK_EQUAL(1, emcys(0x0000));  // error reset
  CHECK_EQUAL(0, drive.error_code());
  // supervision goes on with the heartbeats: enable again, then lose them again
  heartbeat();
  CHECK_EQUAL(0x0231, m.step_controlword(kNode, 0x06));
  CHECK_EQUAL(0x0233, m.step_controlword(kNode, 0x07));
  CHECK_EQUAL(0x0237, m.step_controlword(kNode, 0x0F));
  run(100, 10000);
  CHECK_EQUAL(int(Cia402State::OperationEnabled), int(drive.state()));
  m.log.clear();
  run(20, 10000, 0);
  CHECK(drive.state() == Cia402State::FaultReactionActive || drive.state() == Cia402State::Fault);
  CHECK_EQUAL(1, emcys(0x8130));
}

TEST(Cia402Drive, HeartbeatConsumerEntryZeroOrUnusedNodeIdDisables) {
  enabled();
  CHECK_EQUAL(0u, m.write(kNode, 0x1016, 1, kConsumerEntry, 4));
  run(20, 50000);  // supervising
  CHECK_EQUAL(0u, m.write(kNode, 0x1016, 1, 0, 4));
  m.log.clear();
  run(200, 50000, 0);
  CHECK_EQUAL(int(Cia402State::OperationEnabled), int(drive.state()));
  CHECK_EQUAL(0, m.count(0x083));
  // consumer time 0 with a node-id, node-id 0 and node-id > 127: the entry is not used
  for (uint32_t entry : {uint32_t(kMasterNode) << 16, 0x00000096u, 0x00800096u, 0x00FF0096u}) {
    CHECK_EQUAL(0u, m.write(kNode, 0x1016, 1, entry, 4));
    run(5, 50000);
    run(50, 50000, 0);
    CHECK_EQUAL(int(Cia402State::OperationEnabled), int(drive.state()));
  }
  CHECK_EQUAL(0, m.count(0x083));
}

TEST(Cia402Drive, HeartbeatOfAnotherNodeDoesNotCount) {
  enabled();
  CHECK_EQUAL(0u, m.write(kNode, 0x1016, 1, kConsumerEntry, 4));
  m.log.clear();
  run(100, 50000, kMasterNode + 1);  // does not start the supervision
  CHECK_EQUAL(int(Cia402State::OperationEnabled), int(drive.state()));
  CHECK_EQUAL(0, m.count(0x083));
  heartbeat();  // this one does
  const uint64_t t0 = m.now;
  run(20, 50000, kMasterNode + 1);  // and these do not keep it alive
  CHECK(drive.state() == Cia402State::FaultReactionActive || drive.state() == Cia402State::Fault);
  CHECK_EQUAL(1, emcys(0x8130));
  CHECK(m.last(0x083)->timestamp_us >= t0 + 150000);
}

TEST(Cia402Drive, HeartbeatTimeoutInSwitchOnDisabledFaultsAtTheNextTick) {
  boot();
  CHECK_EQUAL(0u, m.write(kNode, 0x1016, 1, kConsumerEntry, 4));
  heartbeat();
  m.log.clear();
  silent_until(Cia402State::FaultReactionActive, 1000000);
  m.advance(1000);
  CHECK_EQUAL(int(Cia402State::Fault), int(drive.state()));
  CHECK_EQUAL(1, emcys(0x8130));  // in pre-operational too
  CHECK_EQUAL(0x8130, drive.error_code());
  // a reset communication forgets the entry and the timeout; the latched fault then resets
  m.nmt(0x82, kNode);
  m.advance(2000);
  CHECK_FALSE(drive.heartbeat_lost());
  CHECK_EQUAL(int(Cia402State::Fault), int(drive.state()));
  CHECK_EQUAL(0u, m.write(kNode, 0x6040, 0, 0x80, 2));
  CHECK_EQUAL(int(Cia402State::SwitchOnDisabled), int(drive.state()));
}

// ----------------------------------------------------- simulated platform

namespace {

Geometry<double> test_geometry() {
  Vector6<double> home;
  home << 0, 0, 0.54, 0, 0, 0;
  // The default platform's layout: 500 mm base circle ±12°, 300 mm platform circle ±48° from the pair centre.
  return symmetric_geometry<double>(0.5, 0.20944, 0.3, 0.20944, 0.45, 0.75, home);
}

class PlatformMaster final : public Master {
 public:
  sim::SimulatedPlatform* platform = nullptr;
  void pump(uint64_t t) override { platform->step(t); }
};

sim::SimulatedPlatformParams quiet_params() {
  sim::SimulatedPlatformParams p = sim::default_platform_params();
  p.plant.leg.position_noise = 0;
  p.plant.leg.velocity_noise = 0;
  for (double& o : p.position_offset_m) o = 0.45;
  return p;
}

}  // namespace

TEST_GROUP(Cia402DrivePlatform) {
  sim::SimulatedPlatform platform{quiet_params()};
  PlatformMaster m;
  void setup() override {
    m.platform = &platform;
    m.bus = &platform.controller_bus();
    CHECK_EQUAL(int(sim::ResetStatus::Ok), int(platform.reset(test_geometry(), test_geometry().home, 0)));
  }
};

TEST(Cia402DrivePlatform, SixDrivesBootOnTheControllerBus) {
  m.advance(1000);
  for (uint8_t n = 1; n <= 6; ++n) {
    CHECK_EQUAL(1, m.count(0x700u + n));
    CHECK_EQUAL(0x00, m.last(0x700u + n)->data[0]);
  }
  CHECK_EQUAL(6u, m.log.size());
}

TEST(Cia402DrivePlatform, TargetVelocityMovesTheLegInThePlant) {
  m.advance(1000);
  for (uint8_t n = 1; n <= 6; ++n) m.configure(n);
  m.nmt(0x01, 0);
  const uint32_t period = 10000;  // 100 Hz SYNC
  auto cycle = [&](int32_t leg1_target, uint16_t cw) {
    for (uint8_t n = 1; n <= 6; ++n) m.rpdo(n, cw, n == 1 ? leg1_target : 0);
    m.advance(period);
    m.sync();
  };
  for (uint16_t cw : {0x06, 0x07, 0x0F}) cycle(0, cw);
  cycle(0, 0x0F);
  for (uint8_t n = 1; n <= 6; ++n) CHECK_EQUAL(int(Cia402State::OperationEnabled), int(platform.drive(n - 1).state()));
  const sixdof::Vector6<double> start = platform.plant().lengths();
  for (int k = 0; k < 100; ++k) cycle(10000, 0x0F);  // leg 1 at 10 mm/s for 1 s
  const sixdof::Vector6<double> end = platform.plant().lengths();
  const double moved = end(0) - start(0);
  // Applied from the first of the 100 SYNCs on: 0.99 s at the steady velocity
  // (u − tau·coulomb)/(1 + tau·viscous), less the 15 ms velocity-loop lag.
  const sim::LegServoParams& leg = platform.plant().params().leg;
  const double steady = (0.01 - leg.tau_s * leg.coulomb) / (1 + leg.tau_s * leg.viscous);
  DOUBLES_EQUAL(steady * (0.99 - leg.tau_s), moved, 2e-6);
  for (int i = 1; i < 6; ++i) DOUBLES_EQUAL(start(i), end(i), 1e-12);
  // the TPDOs report the plant: position actual = (length − 0.45 m) · 1e6
  m.log.clear();
  m.sync();
  const double length = platform.plant().lengths()(0);
  CHECK_EQUAL(int(std::lround((length - 0.45) * 1e6)), int32_t(u32(m.last(0x181)->data)));
  const int32_t velocity = int32_t(u32(m.last(0x181)->data + 4));
  CHECK_EQUAL(int(std::lround(steady * 1e6)), velocity);
  // the plant advanced exactly by the SYNC periods (its clock started at power-on, t = 0)
  DOUBLES_EQUAL(double(m.now) * 1e-6, platform.plant().time(), 1e-9);
}

TEST(Cia402DrivePlatform, LegsComeToRestWhenTheMastersHeartbeatStops) {
  m.advance(1000);
  for (uint8_t n = 1; n <= 6; ++n) {
    m.configure(n);
    CHECK_EQUAL(0u, m.write(n, 0x1016, 1, kConsumerEntry, 4));
  }
  m.nmt(0x01, 0);
  int cycles = 0;
  auto cycle = [&](uint16_t cw, int32_t target) {
    if (cycles++ % 5 == 0) m.send(make(0x700u + kMasterNode, {0x05}));
    for (uint8_t n = 1; n <= 6; ++n) m.rpdo(n, cw, target);
    m.advance(10000);
    m.sync();
  };
  for (uint16_t cw : {0x06, 0x07, 0x0F}) cycle(cw, 0);
  for (int k = 0; k < 50; ++k) cycle(0x0F, 50000);  // every leg at 50 mm/s
  for (uint8_t n = 1; n <= 6; ++n) CHECK_EQUAL(int(Cia402State::OperationEnabled), int(platform.drive(n - 1).state()));
  DOUBLES_EQUAL(0.05, platform.plant().velocities()(0), 2e-3);
  // the master goes bus-off: nothing from it any more
  for (int i = 0; i < 400; ++i) m.advance(1000);
  for (uint8_t n = 1; n <= 6; ++n) {
    CHECK_EQUAL(int(Cia402State::Fault), int(platform.drive(n - 1).state()));
    CHECK_EQUAL(0x8130, platform.drive(n - 1).error_code());
    CHECK_EQUAL(0x0208, m.statusword[n]);
  }
  for (int i = 0; i < 6; ++i) DOUBLES_EQUAL(0.0, platform.drive(i).velocity_setpoint(), 0.0);
  // brought to rest: a SYNC later (it advances the plant) the legs have not moved
  m.sync();
  const sixdof::Vector6<double> a = platform.plant().lengths();
  m.advance(200000);
  m.sync();
  const sixdof::Vector6<double> b = platform.plant().lengths();
  for (int i = 0; i < 6; ++i) DOUBLES_EQUAL(a(i), b(i), 1e-5);
}
