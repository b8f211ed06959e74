// The CiA 402 master (firmware/drive_master.hpp) fed arbitrary frames from its drives: SDO answers,
// TPDO1/2, EMCY, heartbeats and boot-ups on the identifiers of the configured node-ids, with the control
// cycle running between them. The input is a sequence of records [kind, drive, dlc, 8 data bytes, step]:
// kind picks the identifier (or a healthy drive's answer to the master's last SDO request, so that the
// bring-up can be passed, or an application order: stop, reset, halt); step is the number of 4 ms control
// cycles (poll, set-points, RPDOs and SYNC) that follow. Checked on every RPDO: a velocity other than 0
// only while the master is Operational, not halted, the drive in operation enabled, and equal to the
// set-point given (set-points stay within ±max_leg_velocity); the master never sends a malformed frame.
#include <cmath>

#include "firmware/drive_master.hpp"
#include "platform/little_endian.hpp"
#include "tests/fuzz/fuzz_input.hpp"
#include "tests/support/scripted_bus.hpp"

namespace {

using namespace sixdof;
using namespace sixdof::canopen;

constexpr float kMaxLegVelocity = 0.25f;  // m/s
constexpr uint64_t kPeriodUs = 4000;

DriveMasterConfig master_config() {
  DriveMasterConfig c;
  for (int i = 0; i < kDrives; ++i) {
    c.drives[i].node_id = uint8_t(10 + i);
    c.drives[i].counts_per_metre = 1e6f;
  }
  return c;
}

/// What a healthy CiA 402 drive answers to an SDO request.
hal::CanFrame healthy_answer(const hal::CanFrame& request, int8_t* mode) {
  hal::CanFrame a;
  a.id = kSdoTxBase + (request.id & 0x7F);
  a.dlc = 8;
  for (int k = 1; k < 4; ++k) a.data[k] = request.data[k];
  const uint16_t index = get_u16(request.data + 1);
  if (request.data[0] == kSdoUploadRequest) {
    a.data[0] = 0x43;
    put_u32(a.data + 4, index == kDeviceType       ? 0x00020192u
                        : index == kSupportedModes ? uint32_t(kSupportsCsv | kSupportsPv)
                                                   : uint32_t(uint8_t(*mode)));
  } else {
    a.data[0] = kSdoDownloadResponse;
    if (index == kModesOfOperation) *mode = int8_t(request.data[4]);
  }
  return a;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::FuzzInput in(data, size);
  const DriveMasterConfig config = master_config();
  test::ScriptedBus bus;
  DriveMaster master(bus, config);
  uint64_t now = 0;
  master.start(now);
  float setpoint[kDrives] = {};
  int8_t mode = 0;
  while (!in.empty()) {
    const uint8_t kind = in.u8() % 10;
    const int drive = in.u8() % kDrives;
    const uint8_t node = config.drives[drive].node_id;
    hal::CanFrame f;
    f.dlc = uint8_t(in.u8() % 9);
    in.bytes(f.data, 8);
    const uint8_t steps = in.u8() % 16;
    static const uint32_t kBases[] = {kSdoTxBase, kTpdo1Base, kTpdo2Base, kEmcyBase, kHeartbeatBase};
    if (kind < 5) {
      f.id = kBases[kind] + node;
      master.on_frame(f, now);
    } else if (kind == 5) {  // a healthy answer to the last request to this drive
      for (size_t i = bus.sent.size(); i-- > 0;) {
        if (bus.sent[i].id != kSdoRxBase + node) continue;
        master.on_frame(healthy_answer(bus.sent[i], &mode), now);
        break;
      }
    } else if (kind == 6) {  // every drive booted
      for (const DriveScaling& d : config.drives) {
        hal::CanFrame boot;
        boot.id = kHeartbeatBase + d.node_id;
        boot.dlc = 1;
        master.on_frame(boot, now);
      }
    } else if (kind == 7) {  // new set-points, within the limit
      setpoint[drive] = kMaxLegVelocity * (float(int8_t(f.data[0])) / 128.0f);
    } else if (kind == 8) {
      if (f.data[0] % 3 == 0) master.stop();
      if (f.data[0] % 3 == 1) master.reset(now);
      if (f.data[0] % 3 == 2) master.halt();
    } else {
      master.on_bus_state(f.data[0] % 2 ? hal::CanBusState::BusOff : hal::CanBusState::ErrorActive, now);
    }
    for (int c = 0; c < steps; ++c) {
      now += kPeriodUs;
      master.poll(now);
      for (int i = 0; i < kDrives; ++i) master.set_leg_velocity(i, setpoint[i]);
      const size_t before = bus.sent.size();
      master.send_commands_and_sync(now);
      for (size_t k = before; k < bus.sent.size(); ++k) {
        const hal::CanFrame& r = bus.sent[k];
        fuzz::check(!r.extended && !r.rtr && r.id <= 0x7FF && r.dlc <= 8, "the master sent a malformed frame");
        if ((r.id & 0x780) != kRpdo1Base) continue;
        const int32_t v = int32_t(get_u32(r.data + 2));
        if (v == 0) continue;
        const int leg = int(r.id & 0x7F) - config.drives[0].node_id;
        fuzz::check(leg >= 0 && leg < kDrives, "an RPDO to a node that is not a drive");
        fuzz::check(master.state() == MasterState::Operational && !master.halted(),
                    "motion commanded outside Operational, or while halted");
        fuzz::check(master.drive_state(leg) == DriveState::OperationEnabled,
                    "motion commanded to a drive that is not in operation enabled");
        fuzz::check(std::fabs(float(v) - setpoint[leg] * 1e6f) <= 1.0f, "an RPDO velocity other than its set-point");
      }
    }
    if (bus.sent.size() > 4096) bus.sent.erase(bus.sent.begin(), bus.sent.end() - 64);
  }
  return 0;
}
