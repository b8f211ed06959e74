// The simulated drive (ports/sim/cia402_drive.hpp: sixdof-drivesim's drives face other masters) fed
// arbitrary master frames: SDO requests, NMT, SYNC, RPDOs and the master's heartbeat. The input is a
// sequence of records [kind, dlc, 8 data bytes, time step (ms)]. Checked after every frame and tick: every
// frame it sends is a classic frame of at most 8 bytes; an SDO request gets at most one answer, of 8 bytes,
// and only in pre-operational or operational; the velocity it gives its leg is finite and 0 outside the
// states that move (operation enabled, and the quick-stop and fault-reaction ramps).
#include <cmath>

#include "firmware/canopen.hpp"
#include "ports/sim/cia402_drive.hpp"
#include "tests/fuzz/fuzz_input.hpp"
#include "tests/support/scripted_bus.hpp"

namespace {

using namespace sixdof;
using sim::Cia402State;

constexpr uint8_t kNode = 3;

struct Leg final : sim::DriveAxis {
  double position = 0.5, velocity = 0;
  uint64_t time_us = 0;
  Sample sync(uint64_t t) override {
    position += velocity * double(t - time_us) * 1e-6;
    time_us = t;
    return {position, velocity};
  }
  void command(double v) override { velocity = v; }
};

bool moving_state(Cia402State s) {
  return s == Cia402State::OperationEnabled || s == Cia402State::QuickStopActive ||
         s == Cia402State::FaultReactionActive;
}

void check_sent(test::ScriptedBus& bus, size_t from) {
  for (size_t i = from; i < bus.sent.size(); ++i) {
    const hal::CanFrame& f = bus.sent[i];
    fuzz::check(!f.extended && !f.rtr && f.id <= 0x7FF && f.dlc <= 8, "the drive sent a malformed frame");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const uint32_t kIds[] = {canopen::kNmt,
                                  canopen::kSync,
                                  canopen::kSdoRxBase + kNode,
                                  canopen::kRpdo1Base + kNode,
                                  0x300 + kNode,
                                  canopen::kHeartbeatBase + 0x7F,
                                  canopen::kSdoRxBase + kNode,
                                  canopen::kSdoTxBase + kNode};
  fuzz::FuzzInput in(data, size);
  test::ScriptedBus bus;
  Leg leg;
  sim::Cia402Drive drive;
  sim::Cia402DriveConfig config;
  config.node_id = kNode;
  config.heartbeat_ms = 50;
  drive.configure(config, &bus, &leg);
  uint64_t now = 0;
  drive.power_on(now);
  drive.tick(now);
  while (!in.empty()) {
    hal::CanFrame f;
    f.id = kIds[in.u8() % (sizeof kIds / sizeof kIds[0])];
    f.dlc = uint8_t(in.u8() % 9);
    in.bytes(f.data, 8);
    now += in.u8() * 1000u;
    f.timestamp_us = now;
    const bool sdo_request = f.id == canopen::kSdoRxBase + kNode;
    const sim::NmtState nmt = drive.nmt_state();
    const size_t before = bus.sent.size();
    drive.handle(f);
    check_sent(bus, before);
    size_t answers = 0;
    for (size_t i = before; i < bus.sent.size(); ++i) {
      if (bus.sent[i].id != canopen::kSdoTxBase + kNode) continue;
      ++answers;
      fuzz::check(bus.sent[i].dlc == 8, "an SDO answer that is not 8 bytes");
    }
    fuzz::check(answers <= (sdo_request ? 1u : 0u), "more SDO answers than requests");
    fuzz::check(answers == 0 || nmt == sim::NmtState::PreOperational || nmt == sim::NmtState::Operational,
                "an SDO answer outside pre-operational and operational");
    const size_t ticked = bus.sent.size();
    drive.tick(now);
    check_sent(bus, ticked);
    fuzz::check(std::isfinite(leg.velocity) && std::isfinite(drive.velocity_setpoint()),
                "a non-finite velocity set-point");
    fuzz::check(leg.velocity == 0 || moving_state(drive.state()), "the leg moves in a state that does not move");
    if (bus.sent.size() > 4096) bus.sent.clear();
  }
  return 0;
}
