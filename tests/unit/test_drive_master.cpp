// The CiA 402 master against a scripted bus: what it sends, in which order, and
// how it reacts to each answer, silence and refusal. (The closed loop against
// simulated drives is in tests/integration.)
#include <vector>

#include "firmware/drive_master.hpp"
#include "tests/support/scripted_bus.hpp"

#include <CppUTest/TestHarness.h>

using namespace sixdof;
using namespace sixdof::canopen;

namespace {

hal::CanFrame frame(uint32_t id, std::initializer_list<uint8_t> bytes) {
  hal::CanFrame f;
  f.id = id;
  f.dlc = uint8_t(bytes.size());
  int i = 0;
  for (uint8_t b : bytes) f.data[i++] = b;
  return f;
}

/// Answers SDO requests like a healthy CiA 402 drive (modes as given), tracking 0x6060.
struct Responder {
  uint32_t device_type = 0x00020192;
  uint32_t supported_modes = kSupportsCsv | kSupportsPv;
  int8_t mode = 0;
  bool mute_node3 = false;
  uint32_t abort_index = 0;  ///< answer this object with an abort

  void answer(DriveMaster& m, test::ScriptedBus& bus, size_t& seen, uint64_t now) {
    for (; seen < bus.sent.size(); ++seen) {
      const hal::CanFrame r = bus.sent[seen];
      if ((r.id & 0x780) != kSdoRxBase) continue;
      const uint8_t node = uint8_t(r.id & 0x7F);
      if (mute_node3 && node == 3) continue;
      const uint16_t index = get_u16(r.data + 1);
      hal::CanFrame a;
      a.id = kSdoTxBase + node;
      a.dlc = 8;
      a.data[1] = r.data[1];
      a.data[2] = r.data[2];
      a.data[3] = r.data[3];
      if (index == abort_index) {
        a.data[0] = kSdoAbort;
        put_u32(a.data + 4, 0x06090030);
      } else if (r.data[0] == kSdoUploadRequest) {
        a.data[0] = 0x43;
        put_u32(a.data + 4, index == kDeviceType       ? device_type
                            : index == kSupportedModes ? supported_modes
                                                       : uint32_t(uint8_t(mode)));
      } else {
        a.data[0] = kSdoDownloadResponse;
        if (index == kModesOfOperation) mode = int8_t(r.data[4]);
      }
      m.on_frame(a, now);
    }
  }
};

DriveMasterConfig config() {
  DriveMasterConfig c;
  for (int i = 0; i < kDrives; ++i) c.drives[i].node_id = uint8_t(i + 1);
  return c;
}

void boot_all(DriveMaster& m, uint64_t now) {
  for (uint8_t n = 1; n <= 6; ++n) m.on_frame(frame(kHeartbeatBase + n, {0x00}), now);
}

}  // namespace

TEST_GROUP(DriveMaster){};

TEST(DriveMaster, StartsByResettingCommunicationAndWaitsForEveryBootUp) {
  test::ScriptedBus bus;
  DriveMaster m(bus, config());
  m.start(0);
  CHECK_EQUAL(1u, bus.sent.size());
  CHECK_EQUAL(kNmt, bus.sent[0].id);
  CHECK_EQUAL(kNmtResetCommunication, bus.sent[0].data[0]);
  CHECK_EQUAL(0, bus.sent[0].data[1]);
  for (uint8_t n = 1; n <= 5; ++n) m.on_frame(frame(kHeartbeatBase + n, {0x00}), 1000);
  m.poll(2000000);
  CHECK_TRUE(m.state() == MasterState::WaitBoot);
  m.poll(3000001);
  CHECK_TRUE(m.state() == MasterState::Fault);
  CHECK_TRUE(m.fault().fault == MasterFault::BootTimeout);
  CHECK_EQUAL(5, m.fault().drive);  // node 6 never booted
}

TEST(DriveMaster, ConfiguresByScriptedSdoThenStartsAndEnables) {
  test::ScriptedBus bus;
  DriveMaster m(bus, config());
  Responder drive;
  size_t seen = 0;
  m.start(0);
  boot_all(m, 10);
  m.poll(20);
  CHECK_TRUE(m.state() == MasterState::Configuring);
  // First request to each node: upload 0x1000:00.
  CHECK_EQUAL(kSdoRxBase + 1, bus.sent[1].id);
  CHECK_EQUAL(kSdoUploadRequest, bus.sent[1].data[0]);
  CHECK_EQUAL(kDeviceType, get_u16(bus.sent[1].data + 1));
  for (int i = 0; i < 40 && m.state() == MasterState::Configuring; ++i) {
    drive.answer(m, bus, seen, 30);
    m.poll(30);
  }
  CHECK_TRUE(m.state() == MasterState::Enabling);
  CHECK_EQUAL(kModeCsv, drive.mode);
  CHECK_EQUAL(kModeCsv, m.drive_mode(0));
  // The mapping writes: TPDO1 mapping entry 2 is velocity actual, 32 bits.
  bool mapped = false;
  for (const hal::CanFrame& f : bus.sent) {
    if (f.id == kSdoRxBase + 2 && get_u16(f.data + 1) == kTpdo1Mapping && f.data[3] == 2)
      mapped = get_u32(f.data + 4) == 0x606C0020u && f.data[0] == sdo_download_request(4);
  }
  CHECK_TRUE(mapped);
  // NMT start to all, then the enable sequence by controlword as the statusword answers.
  const hal::CanFrame& nmt = bus.sent.back();
  CHECK_EQUAL(kNmt, nmt.id);
  CHECK_EQUAL(kNmtStart, nmt.data[0]);
  const struct {
    uint16_t statusword;
    uint16_t expected_controlword;
  } sequence[] = {
      {0x0240, kCwShutdown}, {0x0221, kCwSwitchOn}, {0x0223, kCwEnableOperation}, {0x0227, kCwEnableOperation}};
  uint64_t t = 1000;
  for (const auto& step : sequence) {
    for (uint8_t n = 1; n <= 6; ++n) {
      m.on_frame(frame(kTpdo2Base + n, {uint8_t(step.statusword), uint8_t(step.statusword >> 8)}), t);
      m.on_frame(frame(kTpdo1Base + n, {0, 0, 0, 0, 0, 0, 0, 0}), t);
      m.on_frame(frame(kHeartbeatBase + n, {kStateOperational}), t);
    }
    m.poll(t);
    const size_t before = bus.sent.size();
    m.send_commands_and_sync(t);
    CHECK_EQUAL(before + 7, bus.sent.size());  // six RPDO1 and a SYNC
    const hal::CanFrame& rpdo = bus.sent[before + 2];
    CHECK_EQUAL(kRpdo1Base + 3, rpdo.id);
    CHECK_EQUAL(6, rpdo.dlc);
    CHECK_EQUAL(step.expected_controlword, get_u16(rpdo.data));
    CHECK_EQUAL(kSync, bus.sent.back().id);
    t += 10000;
  }
  m.poll(t);
  CHECK_TRUE(m.state() == MasterState::Operational);
  // Operational: the set-point goes out in counts/s (1 µm per count by default).
  m.set_leg_velocity(3, 0.0125);
  m.send_commands_and_sync(t);
  const hal::CanFrame& rpdo4 = bus.sent[bus.sent.size() - 4];
  CHECK_EQUAL(kRpdo1Base + 4, rpdo4.id);
  CHECK_EQUAL(12500, int32_t(get_u32(rpdo4.data + 2)));
}

TEST(DriveMaster, ProducesItsHeartbeatAndMakesTheDrivesWatchIt) {
  test::ScriptedBus bus;
  DriveMaster m(bus, config());
  Responder drive;
  size_t seen = 0;
  m.start(0);
  m.poll(100000);  // waiting for boot-ups: no heartbeat yet
  for (const hal::CanFrame& f : bus.sent) CHECK_TRUE(f.id != kHeartbeatBase + 0x7F);
  boot_all(m, 100000);
  m.poll(100000);
  for (int i = 0; i < 40 && m.state() == MasterState::Configuring; ++i) {
    drive.answer(m, bus, seen, 100000);
    m.poll(100000);
  }
  bool consumer = false;
  for (const hal::CanFrame& f : bus.sent) {
    if (f.id == kSdoRxBase + 1 && get_u16(f.data + 1) == kConsumerHeartbeat && f.data[3] == 1)
      consumer = get_u32(f.data + 4) == (0x7Fu << 16 | 150u);
  }
  CHECK_TRUE(consumer);
  // Every 50 ms: 0x77F with the operational state byte.
  std::vector<uint64_t> times;
  for (uint64_t t = 100000; t <= 400000; t += 10000) {
    const size_t before = bus.sent.size();
    m.poll(t);
    for (size_t i = before; i < bus.sent.size(); ++i) {
      if (bus.sent[i].id == kHeartbeatBase + 0x7F) {
        CHECK_EQUAL(1, bus.sent[i].dlc);
        CHECK_EQUAL(kStateOperational, bus.sent[i].data[0]);
        times.push_back(t);
      }
    }
  }
  CHECK_TRUE(times.size() >= 6);
  for (size_t i = 1; i < times.size(); ++i) CHECK_EQUAL(50000u, times[i] - times[i - 1]);
}

TEST(DriveMaster, FallsBackToProfileVelocityWithoutCsv) {
  test::ScriptedBus bus;
  DriveMaster m(bus, config());
  Responder drive;
  drive.supported_modes = kSupportsPv;
  size_t seen = 0;
  m.start(0);
  boot_all(m, 10);
  m.poll(20);
  for (int i = 0; i < 40 && m.state() == MasterState::Configuring; ++i) {
    drive.answer(m, bus, seen, 30);
    m.poll(30);
  }
  CHECK_TRUE(m.state() == MasterState::Enabling);
  CHECK_EQUAL(kModePv, m.drive_mode(5));
  CHECK_EQUAL(kModePv, drive.mode);
}

TEST(DriveMaster, RefusalsAndSilenceAreFaultsNamingTheDrive) {
  {  // not a CiA 402 device
    test::ScriptedBus bus;
    DriveMaster m(bus, config());
    Responder drive;
    drive.device_type = 0x00000191;
    size_t seen = 0;
    m.start(0);
    boot_all(m, 10);
    m.poll(20);
    drive.answer(m, bus, seen, 30);
    CHECK_TRUE(m.fault().fault == MasterFault::NotCia402);
    CHECK_EQUAL(0, m.fault().drive);
  }
  {  // neither velocity mode
    test::ScriptedBus bus;
    DriveMaster m(bus, config());
    Responder drive;
    drive.supported_modes = 1u << 0;  // profile position only
    size_t seen = 0;
    m.start(0);
    boot_all(m, 10);
    m.poll(20);
    for (int i = 0; i < 5; ++i) drive.answer(m, bus, seen, 30);
    CHECK_TRUE(m.fault().fault == MasterFault::NoVelocityMode);
  }
  {  // SDO abort with its code
    test::ScriptedBus bus;
    DriveMaster m(bus, config());
    Responder drive;
    drive.abort_index = kProducerHeartbeat;
    size_t seen = 0;
    m.start(0);
    boot_all(m, 10);
    m.poll(20);
    for (int i = 0; i < 40 && m.state() == MasterState::Configuring; ++i) drive.answer(m, bus, seen, 30);
    CHECK_TRUE(m.fault().fault == MasterFault::SdoAbort);
    CHECK_EQUAL(0x06090030u, m.fault().detail);
  }
  {  // a mute drive: the request is repeated sdo_retries times, then SDO timeout
    test::ScriptedBus bus;
    DriveMaster m(bus, config());
    Responder drive;
    drive.mute_node3 = true;
    size_t seen = 0;
    m.start(0);
    boot_all(m, 10);
    m.poll(20);
    uint64_t t = 20;
    for (int i = 0; i < 200 && m.state() == MasterState::Configuring; ++i) {
      drive.answer(m, bus, seen, t);
      t += 5000;
      m.poll(t);
    }
    CHECK_TRUE(m.fault().fault == MasterFault::SdoTimeout);
    CHECK_EQUAL(2, m.fault().drive);
    int requests = 0;
    for (const hal::CanFrame& f : bus.sent) requests += f.id == kSdoRxBase + 3;
    CHECK_EQUAL(1 + config().sdo_retries, requests);
  }
}

TEST(DriveMaster, CyclicFaultsLatchTheFirstCause) {
  // Bring a master to Operational with the scripted drives, then break things.
  auto operational = [](test::ScriptedBus& bus, DriveMaster& m, uint64_t& t) {
    Responder drive;
    size_t seen = 0;
    m.start(0);
    boot_all(m, 10);
    m.poll(20);
    for (int i = 0; i < 40 && m.state() == MasterState::Configuring; ++i) {
      drive.answer(m, bus, seen, 30);
      m.poll(30);
    }
    t = 1000;
    for (int k = 0; k < 3; ++k) {
      for (uint8_t n = 1; n <= 6; ++n) {
        m.on_frame(frame(kTpdo2Base + n, {0x27, 0x02}), t);
        m.on_frame(frame(kTpdo1Base + n, {0, 0, 0, 0, 0, 0, 0, 0}), t);
        m.on_frame(frame(kHeartbeatBase + n, {kStateOperational}), t);
      }
      m.poll(t);
      m.send_commands_and_sync(t);
      t += 10000;
    }
  };
  {  // EMCY
    test::ScriptedBus bus;
    DriveMaster m(bus, config());
    uint64_t t = 0;
    operational(bus, m, t);
    CHECK_TRUE(m.state() == MasterState::Operational);
    m.on_frame(frame(kEmcyBase + 2, {0x10, 0x23, 0x01, 0, 0, 0, 0, 0}), t);
    CHECK_TRUE(m.fault().fault == MasterFault::DriveFault);
    CHECK_EQUAL(1, m.fault().drive);
    CHECK_EQUAL(0x2310u, m.fault().detail);
    // A later, different problem does not overwrite the first cause.
    m.on_frame(frame(kEmcyBase + 5, {0x05, 0x73, 0x01, 0, 0, 0, 0, 0}), t);
    CHECK_EQUAL(1, m.fault().drive);
    // In fault every drive gets quick stop and zero velocity.
    m.set_leg_velocity(0, 0.2);
    const size_t before = bus.sent.size();
    m.send_commands_and_sync(t);
    for (size_t i = before; i < before + 6; ++i) {
      CHECK_EQUAL(kCwQuickStop, get_u16(bus.sent[i].data));
      CHECK_EQUAL(0u, get_u32(bus.sent[i].data + 2));
    }
  }
  {  // heartbeat lost
    test::ScriptedBus bus;
    DriveMaster m(bus, config());
    uint64_t t = 0;
    operational(bus, m, t);
    for (uint8_t n = 1; n <= 6; ++n) {
      if (n != 4) m.on_frame(frame(kHeartbeatBase + n, {kStateOperational}), t + 100000);
    }
    m.poll(t + 140000);
    CHECK_TRUE(m.state() == MasterState::Operational);
    m.poll(t + 160000);
    CHECK_TRUE(m.fault().fault == MasterFault::HeartbeatLost);
    CHECK_EQUAL(3, m.fault().drive);
  }
  {  // TPDO missing twice in a row
    test::ScriptedBus bus;
    DriveMaster m(bus, config());
    uint64_t t = 0;
    operational(bus, m, t);
    for (int k = 0; k < 2; ++k) {
      for (uint8_t n = 1; n <= 5; ++n) m.on_frame(frame(kTpdo1Base + n, {0, 0, 0, 0, 0, 0, 0, 0}), t);
      m.send_commands_and_sync(t);
    }
    CHECK_TRUE(m.fault().fault == MasterFault::TpdoMissing);
    CHECK_EQUAL(5, m.fault().drive);
  }
  {  // statusword fault bit
    test::ScriptedBus bus;
    DriveMaster m(bus, config());
    uint64_t t = 0;
    operational(bus, m, t);
    m.on_frame(frame(kTpdo2Base + 1, {0x08, 0x02}), t);
    CHECK_TRUE(m.fault().fault == MasterFault::DriveFault);
    CHECK_EQUAL(0, m.fault().drive);
  }
  {  // bus-off, and an unexpected boot-up
    test::ScriptedBus bus;
    DriveMaster m(bus, config());
    uint64_t t = 0;
    operational(bus, m, t);
    m.on_bus_state(hal::CanBusState::BusOff, t);
    CHECK_TRUE(m.fault().fault == MasterFault::BusOff);
    CHECK_EQUAL(-1, m.fault().drive);

    test::ScriptedBus bus2;
    DriveMaster m2(bus2, config());
    operational(bus2, m2, t);
    m2.on_frame(frame(kHeartbeatBase + 6, {0x00}), t);
    CHECK_TRUE(m2.fault().fault == MasterFault::UnexpectedReset);
    CHECK_EQUAL(5, m2.fault().drive);
  }
}

TEST(DriveMaster, AResetIgnoresTheStaleFaultOfADriveUntilItHasResetItOnce) {
  // The race seen on vcan: a drive faulted by a link loss sends its statusword (event timer) and an EMCY
  // just as the master's NMT reset goes out. Neither is a new fault; Enabling resets the drive once.
  test::ScriptedBus bus;
  DriveMaster m(bus, config());
  Responder drive;
  size_t seen = 0;
  m.start(0);
  m.on_frame(frame(kTpdo2Base + 6, {0x08, 0x02}), 5);                      // Fault
  m.on_frame(frame(kEmcyBase + 6, {0x30, 0x81, 0x11, 0, 0, 0, 0, 0}), 5);  // heartbeat lost, sent before the reset
  CHECK_TRUE(m.state() == MasterState::WaitBoot);
  boot_all(m, 10);
  m.poll(20);
  CHECK_TRUE(m.state() == MasterState::Configuring);
  m.on_frame(frame(kTpdo2Base + 6, {0x08, 0x02}), 25);
  for (int i = 0; i < 40 && m.state() == MasterState::Configuring; ++i) {
    drive.answer(m, bus, seen, 30);
    m.poll(30);
  }
  CHECK_TRUE(m.state() == MasterState::Enabling);
  CHECK_TRUE(m.drive_state(5) == DriveState::Fault);
  m.send_commands_and_sync(1000);
  CHECK_EQUAL(kCwFaultReset, get_u16(bus.sent[bus.sent.size() - 2].data));  // node 6's RPDO1
  CHECK_EQUAL(kCwShutdown, get_u16(bus.sent[bus.sent.size() - 3].data));    // node 5: Not ready -> Shutdown
  // The statusword that answers the SYNC carrying the reset may still show the fault (the drive acts on
  // the RPDO at that SYNC; seen in the fault soak): not yet a fault.
  m.on_frame(frame(kTpdo2Base + 6, {0x08, 0x02}), 2000);
  CHECK_TRUE(m.fault().fault == MasterFault::None);
  // A fault still there a SYNC later is a fault.
  m.send_commands_and_sync(5000);
  CHECK_EQUAL(kCwDisableVoltage, get_u16(bus.sent[bus.sent.size() - 2].data));  // still in fault: no second reset
  m.on_frame(frame(kTpdo2Base + 6, {0x08, 0x02}), 6000);
  CHECK_TRUE(m.fault().fault == MasterFault::DriveFault);
  CHECK_EQUAL(5, m.fault().drive);
  // After boot-up an EMCY is news even while waiting for the others.
  test::ScriptedBus bus2;
  DriveMaster m2(bus2, config());
  m2.start(0);
  m2.on_frame(frame(kHeartbeatBase + 2, {0x00}), 5);
  m2.on_frame(frame(kEmcyBase + 2, {0x10, 0x23, 0x01, 0, 0, 0, 0, 0}), 6);
  CHECK_TRUE(m2.fault().fault == MasterFault::DriveFault);
  CHECK_EQUAL(0x2310u, m2.fault().detail);
}

TEST(DriveMaster, LengthsAndVelocitiesAreScaled) {
  test::ScriptedBus bus;
  DriveMasterConfig c = config();
  c.drives[2].counts_per_metre = 2e6;
  c.drives[2].offset_m = 0.45;
  DriveMaster m(bus, c);
  m.start(0);
  // 150000 counts at 2e6 counts/m = 0.075 m past the 0.45 m offset; −20000 counts/s = −0.01 m/s.
  const int32_t pos = 150000, vel = -20000;
  m.on_frame(frame(kTpdo1Base + 3, {uint8_t(pos), uint8_t(pos >> 8), uint8_t(pos >> 16), uint8_t(pos >> 24),
                                    uint8_t(vel), uint8_t(vel >> 8), uint8_t(vel >> 16), uint8_t(vel >> 24)}),
             1);
  DOUBLES_EQUAL(0.525, m.leg_length(2), 6e-8);  // float: one ulp at 0.5 m
  DOUBLES_EQUAL(-0.01, m.leg_velocity(2), 1e-9);
}
