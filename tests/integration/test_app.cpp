// The firmware App (firmware/app.hpp) with its real image (firmware/default_image.hpp) on six
// simulated CiA 402 drives and the plant (ports/sim), and a test supervisor on the same simulated
// CAN bus that speaks the protocol of firmware/protocol/sixdof.dbc: bring-up, homing, moves with
// MPC and with PI, streaming, stop, refused commands, and every fault of the fault table — each
// detected, named (supervisor reason, Status fault code) and followed by no motion: every RPDO
// from the moment of detection carries quick stop and zero velocity, and the legs come to rest.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "firmware/app.hpp"
#include "firmware/canopen.hpp"
#include "firmware/default_image.hpp"
#include "tools/rig/firmware_rig.hpp"

#include "tests/support/frame_of.hpp"

#include <CppUTest/TestHarness.h>

using namespace sixdof;
using hal::CanFrame;
using protocol::AckReason;
using protocol::FaultCode;
using test::frame_of;

TEST_GROUP(App) {
  FirmwareRig rig{default_image()};
  double tracking_sq[6] = {};  ///< Σ (plant pose − reference)² over the cycles of Running
  int tracking_cycles = 0;

  void setup() override {
    rig.on_cycle = [this] {
      if (state() != SupervisorState::Running) return;
      for (int i = 0; i < 6; ++i) {
        const double e = pose()(i) - double(rig.app().last_cycle().reference(i));
        tracking_sq[i] += e * e;
      }
      ++tracking_cycles;
    };
  }

  SupervisorState state() { return rig.app().supervisor().state(); }
  const Vector6<double>& pose() { return rig.platform().plant().pose(); }
  Vector6<double> home() const { return rig.home(); }

  void launch(const Vector6<double>& pose) { rig.launch(pose); }
  void cycle() { rig.cycle(); }
  template <class M>
  void send(const M& m) {
    CHECK_TRUE(rig.send(frame_of(m)));
  }
  bool run_until(const std::function<bool()>& done, double seconds) { return rig.run_until(done, seconds); }
  void run_for(double seconds) { rig.run_for(seconds); }
  bool reach(SupervisorState s, double seconds) { return rig.reach(s, seconds); }
  /// Launch at `pose`, bring-up and homing to Idle.
  void boot(const Vector6<double>& pose) {
    launch(pose);
    CHECK_TRUE_TEXT(reach(SupervisorState::Idle, 10.0), to_string(rig.app().supervisor().reason()));
  }
  void boot() { boot(home()); }
  protocol::CommandAck answer(const CanFrame& f) { return rig.answer(f); }
  AckReason mode(protocol::ModeCommandCode c) {
    const protocol::CommandAck a = rig.mode(c);
    CHECK_EQUAL(protocol::kIdModeCommand, a.acked_id);
    return a.reason;
  }
  void arm() { CHECK_TRUE(mode(protocol::ModeCommandCode::Arm) == AckReason::None); }
  /// Target halves and MoveExecute; the answer to the execute.
  AckReason move(const Vector6<double>& target, uint8_t id, float scale = 1.0f) {
    const FirmwareRig::MoveAcks a = rig.move(target, id, scale);
    CHECK_TRUE(a.position.accepted);
    CHECK_TRUE(a.orientation.accepted);
    CHECK_EQUAL(protocol::kIdMoveExecute, a.execute.acked_id);
    CHECK_EQUAL(id, a.execute.tag);
    return a.execute.reason;
  }
  void check_at(const Vector6<double>& target, double position_tol = 1e-3, double angle_tol = 3.5e-3) {
    for (int i = 0; i < 6; ++i) DOUBLES_EQUAL(target(i), pose()(i), i < 3 ? position_tol : angle_tol);
  }
  /// Boot, arm, and a move under way (all six axes).
  void moving() {
    boot();
    arm();
    CHECK_TRUE(move(home() + offset(0.05, -0.04, 0.03, 0.08, -0.06, 0.1), 3) == AckReason::None);
    run_for(0.1);
    CHECK_TRUE(state() == SupervisorState::Running);
    CHECK_TRUE(rig.platform().plant().velocities().cwiseAbs().maxCoeff() > 0.01);
  }
  /// The latched state, its reason and the Status fault code the supervisor reads.
  void check_latched(SupervisorState s, Reason r, FaultCode code) {
    STRCMP_EQUAL(to_string(s), to_string(state()));
    STRCMP_EQUAL(to_string(r), to_string(rig.app().supervisor().reason()));
    CHECK_EQUAL(int(code), int(rig.app().fault_code()));
    CHECK_TRUE(rig.supervisor().statuses() > 0);
    CHECK_EQUAL(int(code), int(rig.supervisor().last_status().fault));
  }
  /// From the moment of detection: quick stop and zero velocity in every RPDO, legs at rest, still latched.
  void check_no_motion_afterwards() {
    const uint64_t detected = rig.app().supervisor().last_transition().time_us;
    const SupervisorState latched = state();
    run_for(0.6);
    CHECK_TRUE(state() == latched);
    for (const FirmwareRig::Heard& s : rig.heard) {
      if (s.time_us < detected || (s.frame.id & 0x780) != canopen::kRpdo1Base) continue;
      CHECK_EQUAL(0u, get_u32(s.frame.data + 2));
      CHECK_EQUAL(canopen::kCwQuickStop, get_u16(s.frame.data));
    }
    for (int i = 0; i < 6; ++i) DOUBLES_EQUAL(0.0, rig.platform().plant().velocities()(i), 1e-9);
  }
  /// A boot fault: no reset helps, no drive was ever started, no RPDO ever sent.
  void check_refused_for_good() {
    CHECK_TRUE(mode(protocol::ModeCommandCode::ResetFault) == AckReason::WrongState);
    check_no_motion_afterwards();
    for (const FirmwareRig::Heard& s : rig.heard) CHECK_TRUE((s.frame.id & 0x780) != canopen::kRpdo1Base);
    for (int i = 0; i < 6; ++i) CHECK_TRUE(rig.platform().drive(i).state() != sim::Cia402State::OperationEnabled);
  }
  double rms(int axis) const { return std::sqrt(tracking_sq[axis] / tracking_cycles); }
};

// --- bring-up, homing, moves ---------------------------------------------------------------------

TEST(App, BootsThroughDriveBringUpAndHomingToIdle) {
  boot();
  for (int i = 0; i < 6; ++i)
    CHECK_EQUAL(int(sim::Cia402State::OperationEnabled), int(rig.platform().drive(i).state()));
  CHECK_TRUE(rig.app().boot_error() == BootError::None);
  check_at(home());
  CHECK_EQUAL(int(protocol::ControllerState::Disarmed), int(rig.supervisor().last_status().state));
  CHECK_TRUE(rig.supervisor().last_status().drives_enabled);
  CHECK_TRUE(rig.supervisor().last_status().heartbeat_ok);
  // Telemetry every telemetry_divider-th cycle; the drives' CANopen traffic and it fit the bus.
  run_for(1.0);  // (the bring-up's SDO traffic is over)
  CHECK_TRUE(rig.app().stats().bus_load > 0.2f &&
             rig.app().stats().bus_load < float(rig.image().config.bus_load_limit));
  CHECK_EQUAL(0u, rig.app().stats().telemetry_errors);
}

TEST(App, LogsEverySupervisorTransitionAsNamesForThePortToFormat) {
  struct Log final : hal::LogSink {
    std::vector<std::string> lines;
    void log(const hal::LogEvent& e) override {
      lines.push_back(std::to_string(e.time_us) + " " + e.source + " " + e.from + " -> " + e.to + " (" + e.reason +
                      ")" + (*e.detail_name != 0 ? std::string(" ") + e.detail_name + ": " + e.detail : ""));
    }
  } log;
  rig.log = &log;
  boot();
  arm();
  CHECK_EQUAL(4u, log.lines.size());
  STRCMP_EQUAL("0 supervisor boot -> configure_drives (power_on)", log.lines[0].c_str());
  STRCMP_CONTAINS(" supervisor configure_drives -> homing (drives_ready)", log.lines[1].c_str());
  STRCMP_CONTAINS(" supervisor homing -> idle (homing_done)", log.lines[2].c_str());
  STRCMP_CONTAINS(" supervisor idle -> idle (armed)", log.lines[3].c_str());
  // A refused image says why, once.
  static uint8_t corrupt[sizeof generated::kGainTableBlob];
  std::copy(std::begin(generated::kGainTableBlob), std::end(generated::kGainTableBlob), corrupt);
  corrupt[7] ^= 0x80;
  rig.image().gain_table = corrupt;
  log.lines.clear();
  launch(home());
  run_for(0.1);
  CHECK_EQUAL(1u, log.lines.size());
  STRCMP_CONTAINS(" supervisor boot -> fault (gain_table_invalid) gain_table: axis count or horizon capacity mismatch",
                  log.lines[0].c_str());
  // A table of version 1 (rows for the paper's law, no law field) with a CRC that fits: refused, never
  // misread, and the reason says what to do.
  static uint8_t old[sizeof generated::kGainTableBlob];
  std::copy(std::begin(generated::kGainTableBlob), std::end(generated::kGainTableBlob), old);
  old[4] = 1;
  old[5] = 0;
  std::memset(old + 20, 0, 4);
  const uint32_t crc = crc32(old, sizeof old);
  std::memcpy(old + 20, &crc, 4);
  rig.image().gain_table = old;
  log.lines.clear();
  launch(home());
  run_for(0.1);
  STRCMP_EQUAL("fault", to_string(state()));
  CHECK_TRUE(rig.app().gain_table_error() == GainTableError::OldVersion);
  CHECK_EQUAL(1u, log.lines.size());
  STRCMP_CONTAINS("gain_table: format version 1 (before the offset-free law): regenerate it", log.lines[0].c_str());
  CHECK_TRUE(rig.platform().plant().velocities().cwiseAbs().maxCoeff() == 0);
}

TEST(App, HomesFromAnywhereInTheWorkspace) {
  boot(home() + offset(0.04, -0.03, -0.03, 0.05, 0.04, -0.08));
  check_at(home());
  // Homing ends near home; holding it in Idle, the platform settles on it and is held in position.
  CHECK_TRUE(run_until([&] { return rig.app().in_position(); }, 0.5));
  for (int i = 0; i < 6; ++i) DOUBLES_EQUAL(home()(i), pose()(i), i < 3 ? 5e-6 : 1.75e-5);
}

TEST(App, HomesFromAReachablePoseOutsideTheCommandBox) {
  boot(home() + offset(0, 0, -0.12, 0, 0, 0));  // 40 mm below the box, the legs still inside their stroke
  check_at(home());
}

TEST(App, ASlowerDriveHeartbeatIsMatchedByTheDrivesConsumerTimeout) {
  rig.image().config.drive_heartbeat_ms = 160;  // the drives then watch the master with 480 ms
  boot();
  run_for(1.0);
  CHECK_TRUE(state() == SupervisorState::Idle);
  CHECK_EQUAL(480u, rig.platform().drive(0).heartbeat_consumer() & 0xFFFF);
}

TEST(App, AMoveWithMpcConvergesOnTheTarget) {
  boot();
  arm();
  const Vector6<double> target = home() + offset(0.06, -0.05, 0.04, 0.10, -0.08, 0.12);
  CHECK_TRUE(move(target, 7) == AckReason::None);
  CHECK_TRUE(state() == SupervisorState::Running);
  CHECK_EQUAL(int(protocol::ControllerState::Moving), int(rig.supervisor().last_status().state));
  CHECK_TRUE(reach(SupervisorState::Idle, 5.0));
  STRCMP_EQUAL("move_done", to_string(rig.app().supervisor().reason()));
  check_at(target);
  run_for(0.1);
  CHECK_TRUE(rig.supervisor().last_status().in_position);
  CHECK_EQUAL(7, rig.supervisor().last_status().move_id);
  CHECK_EQUAL(int(protocol::ControllerState::Armed), int(rig.supervisor().last_status().state));
  CHECK_EQUAL(0u, rig.app().stats().fk_cold_starts);
}

TEST(App, AMoveWithPiConvergesAndMpcTracksCloser) {
  double mpc_rms[6];
  const Vector6<double> target = home() + offset(0.06, -0.05, 0.04, 0.10, -0.08, 0.12);
  boot();
  arm();
  CHECK_TRUE(move(target, 1) == AckReason::None);
  CHECK_TRUE(reach(SupervisorState::Idle, 5.0));
  for (int i = 0; i < 6; ++i) mpc_rms[i] = rms(i);
  CHECK_TRUE(mode(protocol::ModeCommandCode::SelectPi) == AckReason::None);
  CHECK_TRUE(rig.app().controller() == ControllerKind::Pi);
  for (double& s : tracking_sq) s = 0;
  tracking_cycles = 0;
  CHECK_TRUE(move(home(), 2) == AckReason::None);
  CHECK_TRUE(reach(SupervisorState::Idle, 5.0));
  STRCMP_EQUAL("move_done", to_string(rig.app().supervisor().reason()));
  check_at(home());
  CHECK_EQUAL(int(protocol::ControllerType::Pi), int(rig.supervisor().last_status().controller));
  for (int i = 0; i < 6; ++i) CHECK_TRUE(mpc_rms[i] < rms(i));
}

TEST(App, AStopBringsTheMoveToRestAndIdle) {
  moving();
  run_for(0.2);  // at speed
  const double v0 = rig.platform().plant().velocities().cwiseAbs().maxCoeff();
  CHECK_TRUE(mode(protocol::ModeCommandCode::Stop) == AckReason::None);
  CHECK_TRUE(state() == SupervisorState::Stopping);
  // It brakes onto the hold pose without running past it and coming back.
  const Vector6<float> hold = rig.app().trajectory().at(rig.app().trajectory().duration()).position;
  double overshoot = 0;
  const Vector6<double> from = pose();
  CHECK_TRUE(run_until(
      [&] {
        for (int i = 0; i < 3; ++i) {
          const double dir = double(hold(i)) - from(i);
          if (std::fabs(dir) > 1e-3)
            overshoot = std::fmax(overshoot, (pose()(i) - double(hold(i))) * (dir > 0 ? 1 : -1));
        }
        return state() == SupervisorState::Idle;
      },
      2.0));
  CHECK_TRUE(v0 > 0.02);
  CHECK_TRUE(overshoot < 1e-3);
  STRCMP_EQUAL("stopped", to_string(rig.app().supervisor().reason()));
  // It holds (within the in-position tolerance) where it came to rest, and is still.
  const Vector6<double> stopped_at = pose();
  run_for(0.3);
  check_at(stopped_at);
  CHECK_TRUE(rig.platform().plant().velocities().cwiseAbs().maxCoeff() < 1e-3);
}

TEST(App, AStreamIsFollowedAndStopsWhenItEnds) {
  boot();
  arm();
  // A 0.5 Hz circle of 20 mm in x-y, one set-point per period, starting at home.
  const int n = 500;
  uint8_t seq = 0;
  double worst = 0;
  for (int k = 1; k <= n; ++k) {
    const double a = 2 * M_PI * 0.5 * k * rig.image().config.ts;
    const Vector6<double> sp = home() + offset(0.02 * std::sin(a), 0.02 * (1 - std::cos(a)), 0, 0, 0, 0);
    send(protocol::StreamSetpointPosition{float(sp(0)), float(sp(1)), float(sp(2)), seq});
    send(protocol::StreamSetpointOrientation{float(sp(3)), float(sp(4)), float(sp(5)), seq});
    ++seq;
    cycle();
    if (k > 50) worst = std::fmax(worst, (pose() - sp).head<3>().norm());
  }
  CHECK_TRUE(rig.app().streaming());
  CHECK_EQUAL(int(protocol::ControllerState::Streaming), int(rig.supervisor().last_status().state));
  CHECK_TRUE(rig.supervisor().acks() == 0 ||
             rig.supervisor().last_ack().acked_id != protocol::kIdStreamSetpointOrientation);  // no refusals
  CHECK_TRUE(worst < 0.01);
  // The stream ends: stopped after stream_timeout_s, then Idle.
  CHECK_TRUE(reach(SupervisorState::Stopping, 0.2));
  STRCMP_EQUAL("stream_timeout", to_string(rig.app().supervisor().reason()));
  CHECK_TRUE(reach(SupervisorState::Idle, 2.0));
}

// --- refused commands: rejected with a reason, nothing moves -------------------------------------

TEST(App, CommandsOutsideTheWorkspaceOrLimitsAreRejectedNotClamped) {
  boot();
  arm();
  const Vector6<double> before = pose();
  // Outside the box about home.
  CHECK_TRUE(move(home() + offset(0.15, 0, 0, 0, 0, 0), 1) == AckReason::OutOfWorkspace);
  // Inside the box but not reachable (a corner).
  CHECK_TRUE(move(home() + offset(0.1, 0.1, 0.08, 0.26, 0.26, 0.35), 2) == AckReason::OutOfWorkspace);
  // A target whose halves carry another move id.
  CHECK_TRUE(answer(frame_of(protocol::MoveTargetPosition{0, 0, float(home()(2)), 4})).accepted);
  protocol::MoveExecute m;
  m.move_id = 5;
  CHECK_TRUE(answer(frame_of(m)).reason == AckReason::MoveIdMismatch);
  // A stream step faster than the axis limits.
  send(protocol::StreamSetpointPosition{0.05f, 0, float(home()(2)), 9});
  send(protocol::StreamSetpointOrientation{0, 0, 0, 9});
  run_for(0.02);
  CHECK_TRUE(rig.supervisor().last_ack().reason == AckReason::LimitExceeded);
  CHECK_EQUAL(protocol::kIdStreamSetpointOrientation, rig.supervisor().last_ack().acked_id);
  CHECK_EQUAL(9, rig.supervisor().last_ack().tag);
  // A malformed frame (wrong length).
  CanFrame bad = frame_of(protocol::ModeCommand{protocol::ModeCommandCode::Arm, 1});
  bad.dlc = 1;
  CHECK_TRUE(answer(bad).reason == AckReason::Malformed);
  CHECK_TRUE(state() == SupervisorState::Idle);
  run_for(0.2);
  check_at(before, 1e-4, 1e-3);
  CHECK_EQUAL(5u, rig.app().stats().rejected);
}

TEST(App, ATargetIsExecutedOnceAndABadHalfVoidsIt) {
  boot();
  arm();
  const Vector6<double> target = home() + offset(0.02, 0, 0, 0, 0, 0.05);
  CHECK_TRUE(move(target, 1) == AckReason::None);
  CHECK_TRUE(reach(SupervisorState::Idle, 3.0));
  protocol::MoveExecute again;
  again.move_id = 1;
  CHECK_TRUE(answer(frame_of(again)).reason == AckReason::MoveIdMismatch);  // no replay of an old target
  CHECK_TRUE(answer(frame_of(protocol::MoveTargetPosition{0, 0, float(home()(2)), 2})).accepted);
  CanFrame bad = frame_of(protocol::MoveTargetOrientation{0, 0, 0, 2});
  bad.dlc = 7;
  CHECK_TRUE(answer(bad).reason == AckReason::Malformed);
  again.move_id = 2;
  CHECK_TRUE(answer(frame_of(again)).reason == AckReason::MoveIdMismatch);  // the earlier orientation half is void
}

TEST(App, AStreamBurstWithinOnePeriodAddsNoSecondStep) {
  boot();
  arm();
  const double step = 0.8 * rig.image().config.max_velocity[0] * rig.image().config.ts;  // one allowed step per period
  for (uint8_t k = 1; k <= 20; ++k) {
    send(protocol::StreamSetpointPosition{float(k * step), 0, float(home()(2)), k});
    send(protocol::StreamSetpointOrientation{0, 0, 0, k});
  }
  cycle();
  cycle();
  CHECK_TRUE(rig.app().streaming());
  DOUBLES_EQUAL(step, double(rig.app().trajectory().at(0).position(0)), 2e-5);  // only the first pair was taken
  CHECK_EQUAL(19u, rig.app().stats().rejected);
  CHECK_TRUE(rig.supervisor().last_ack().reason == AckReason::LimitExceeded);
}

TEST(App, APollStampedAfterTheTicksTimeIsNoJump) {
  boot();
  arm();
  const Vector6<double> target = home() + offset(0.05, 0, 0, 0, 0, 0);
  CHECK_TRUE(answer(frame_of(protocol::MoveTargetPosition{float(target(0)), 0, float(target(2)), 1})).accepted);
  CHECK_TRUE(answer(frame_of(protocol::MoveTargetOrientation{0, 0, 0, 1})).accepted);
  protocol::MoveExecute m;
  m.move_id = 1;
  m.velocity_scale = m.acceleration_scale = m.jerk_scale = 0.1f;
  send(m);
  rig.cycle(200);  // the execute is handled in a poll 200 us after the next tick's time
  rig.cycle(200);
  run_for(0.3);
  CHECK_TRUE(state() == SupervisorState::Running);  // a 10 % move is not done at once
  CHECK_TRUE(rig.platform().plant().velocities().cwiseAbs().maxCoeff() < 0.1 * rig.image().config.max_velocity[0]);
}

TEST(App, MovesNeedArmingAndANewOneReTargetsTheRunningOne) {
  boot();
  const Vector6<double> target = home() + offset(0.03, 0, 0, 0, 0, 0);
  CHECK_TRUE(move(target, 1) == AckReason::WrongState);  // not armed
  arm();
  CHECK_TRUE(move(target, 2) == AckReason::None);
  CHECK_TRUE(move(home(), 3) == AckReason::None);  // re-targeted (tests/integration/test_operator.cpp)
  CHECK_TRUE(mode(protocol::ModeCommandCode::SelectPi) == AckReason::Busy);
  CHECK_TRUE(mode(protocol::ModeCommandCode::Disarm) == AckReason::WrongState);
}

// --- faults: detected, named, no motion afterwards ------------------------------------------------

TEST(App, DriveHeartbeatLost) {
  moving();
  // Drive 4 stops producing its heartbeat (0x1017 = 0 by SDO from the test); the rest goes on.
  CHECK_TRUE(
      rig.send(canopen::sdo_request(rig.image().config.node_id[3], false, canopen::kProducerHeartbeat, 0, 2, 0)));
  CHECK_TRUE(reach(SupervisorState::Fault, 0.5));
  check_latched(SupervisorState::Fault, Reason::DriveFault, FaultCode::DriveHeartbeatLost);
  CHECK_EQUAL(rig.image().config.node_id[3], rig.supervisor().last_status().fault_node);
  check_no_motion_afterwards();
}

TEST(App, TpdoMissing) {
  moving();
  rig.platform().drive(5).drop_tpdo(true);
  CHECK_TRUE(reach(SupervisorState::Fault, 0.05));
  check_latched(SupervisorState::Fault, Reason::DriveFault, FaultCode::DriveTpdoTimeout);
  CHECK_EQUAL(rig.image().config.node_id[5], rig.supervisor().last_status().fault_node);
  check_no_motion_afterwards();
}

TEST(App, ADriveThatLeavesOperationEnabledWithoutAFaultIsAFault) {
  moving();
  rig.platform().drive(1).local_quick_stop();  // a drive-local quick stop input: no fault bit, no EMCY
  CHECK_TRUE(reach(SupervisorState::Fault, 0.05));
  check_latched(SupervisorState::Fault, Reason::DriveFault, FaultCode::DriveFault);
  STRCMP_EQUAL("drive_disabled", to_string(rig.app().master().fault().fault));
  CHECK_EQUAL(rig.image().config.node_id[1], rig.supervisor().last_status().fault_node);
  check_no_motion_afterwards();
}

TEST(App, DriveFaultByEmcy) {
  moving();
  rig.platform().drive(0).inject_fault(0x2310);
  CHECK_TRUE(reach(SupervisorState::Fault, 0.05));
  check_latched(SupervisorState::Fault, Reason::DriveFault, FaultCode::DriveFault);
  CHECK_EQUAL(0x2310u, rig.app().master().fault().detail);
  check_no_motion_afterwards();
}

TEST(App, BusOff) {
  moving();
  rig.platform().controller_endpoint().force_bus_off();
  CHECK_TRUE(reach(SupervisorState::Fault, 0.05));
  STRCMP_EQUAL("fault", to_string(state()));
  CHECK_EQUAL(int(FaultCode::BusOff), int(rig.app().fault_code()));
  // Nothing gets out while bus-off; the drives stop by their consumer heartbeat of the master.
  check_no_motion_afterwards();
}

TEST(App, SdoTimeoutDuringBringUp) {
  rig.platform().drive(4).set_sdo_mute(true);
  launch(home());
  CHECK_TRUE(reach(SupervisorState::Fault, 1.0));
  check_latched(SupervisorState::Fault, Reason::DriveFault, FaultCode::DriveFault);
  STRCMP_EQUAL("sdo_timeout", to_string(rig.app().master().fault().fault));
  CHECK_EQUAL(rig.image().config.node_id[4], rig.supervisor().last_status().fault_node);
  check_no_motion_afterwards();
}

TEST(App, CorruptGainTableIsRefusedAtBootForGood) {
  static uint8_t corrupt[sizeof generated::kGainTableBlob];
  std::copy(std::begin(generated::kGainTableBlob), std::end(generated::kGainTableBlob), corrupt);
  corrupt[100] ^= 0x01;
  rig.image().gain_table = corrupt;
  launch(home());
  run_for(0.1);
  CHECK_TRUE(rig.app().boot_error() == BootError::GainTableInvalid);
  CHECK_TRUE(rig.app().gain_table_error() == GainTableError::BadCrc);
  check_latched(SupervisorState::Fault, Reason::GainTableInvalid, FaultCode::GainTableInvalid);
  check_refused_for_good();
}

TEST(App, ARefusedConfigurationBlockIsRefusedAtBootForGood) {
  // A port that read its configuration from a flashed block (ports/stm32f4) and had it refused hands
  // the App a placeholder configuration and the reason; here the placeholder is even a valid one, and
  // still no drive is started.
  rig.image().config_block = ConfigBlockError::BadCrc;
  launch(home());
  run_for(0.1);
  CHECK_TRUE(rig.app().boot_error() == BootError::ConfigInvalid);
  CHECK_TRUE(rig.app().config_block_error() == ConfigBlockError::BadCrc);
  check_latched(SupervisorState::Fault, Reason::ConfigurationInvalid, FaultCode::ConfigInvalid);
  check_refused_for_good();
}

TEST(App, AGainTableForAnotherPeriodIsRefused) {
  rig.image().config.ts = 0.005;  // the table was computed for ts = 0.004 s
  launch(home());
  run_for(0.1);
  CHECK_TRUE(rig.app().boot_error() == BootError::GainTablePeriod);
  check_latched(SupervisorState::Fault, Reason::GainTableInvalid, FaultCode::GainTableInvalid);
}

TEST(App, FkNonConvergence) {
  moving();
  rig.platform().drive(2).set_encoder_error(0.5);  // leg 3 reads 0.5 m longer than it is: no pose has these legs
  CHECK_TRUE(reach(SupervisorState::Fault, 0.05));
  check_latched(SupervisorState::Fault, Reason::FkFailed, FaultCode::FkNotConverged);
  check_no_motion_afterwards();
}

TEST(App, SupervisorHeartbeatLost) {
  moving();
  rig.supervisor().heartbeat = false;
  const uint64_t silent_since = rig.supervisor().last_heartbeat_us;
  CHECK_TRUE(reach(SupervisorState::Fault, 0.5));
  check_latched(SupervisorState::Fault, Reason::SupervisorHeartbeatLost, FaultCode::SupervisorHeartbeatLost);
  const uint64_t took = rig.app().supervisor().last_transition().time_us - silent_since;
  CHECK_TRUE(took > rig.image().config.supervisor_heartbeat_timeout_ms * 1000u);
  CHECK_TRUE(took <= rig.image().config.supervisor_heartbeat_timeout_ms * 1000u + 3 * rig.period_us());
  check_no_motion_afterwards();
}

TEST(App, SupervisorHeartbeatLostAtRestDisarmsWithoutFault) {
  // A one-shot client (sixdof-ctl status, mode pi) leaves: at rest that disarms, it does not fault.
  boot();
  arm();
  CHECK_TRUE(rig.app().supervisor().armed());
  rig.supervisor().heartbeat = false;
  run_for(0.5);
  CHECK_TRUE(state() == SupervisorState::Idle);
  CHECK_FALSE(rig.app().supervisor().armed());
  CHECK_TRUE(rig.app().fault_code() == FaultCode::None);
  // Nothing moves without a live supervisor again: a move is refused until the heartbeat is back and
  // the platform is armed again.
  CHECK_TRUE(move(home() + offset(0.01, 0, 0, 0, 0, 0), 5) == AckReason::WrongState);
  rig.supervisor().heartbeat = true;
  run_for(0.05);
  arm();
  CHECK_TRUE(move(home() + offset(0.01, 0, 0, 0, 0, 0), 7) == AckReason::None);
}

TEST(App, EStopAndResetBackToIdle) {
  moving();
  CanFrame estop;  // any frame with the E-stop identifier, even one that does not decode
  estop.id = protocol::kIdEStop;
  estop.dlc = 0;
  CHECK_TRUE(rig.send(estop));
  CHECK_TRUE(reach(SupervisorState::EStop, 0.02));
  check_latched(SupervisorState::EStop, Reason::EStopCommanded, FaultCode::EStop);
  CHECK_TRUE(mode(protocol::ModeCommandCode::Arm) == AckReason::WrongState);
  check_no_motion_afterwards();
  // Reset: the drives are brought up again, the platform homes, and it may be armed again.
  CHECK_TRUE(mode(protocol::ModeCommandCode::ResetFault) == AckReason::None);
  CHECK_TRUE(reach(SupervisorState::Idle, 10.0));
  check_at(home());
  arm();
}

// KNOWN DEFECT, ignored until it is fixed (README "State today"): the offset-free law's rotation rows have
// an unstable integral loop at rest (a pole at 1.009, sixdof-gaingen robustness), which the hold window
// and the integration zone keep in check for a while only. After some moves a rotation axis leaves its
// hold seconds after MoveDone and the loop hunts: 10 of these 20 seeded moves at 0.6, up to about 2 mrad
// and 29 mm/s on the legs 3–5 s after the end (the same sweep at 7b5832a, before issue 14: 10 of 20).
// Not only the linear loop: a table tuned with [tuning.margins] gain = 1 (the at-rest loop stable, ρ 0.995)
// still hunts after 4 of the 20. What starts it: the FK's estimate of roll and yaw at rest is noisy (about
// ±20 µrad from the encoders), so a held rotation axis's filtered error wanders past HoldWindow's
// angular_out (15 µrad) although the platform does not move; released, its integral winds against the
// stiction until the leg breaks away and the loop hunts. With angular_out = 30 µrad and this table, 0 of
// the 20 hunt and every other test passes — but the tuner simulates with the hold, so the table it then
// generates differs, and that one fails six tests: the fix needs the tuning revisited with it.
// This asserts what the firmware should do: still (every leg set-point 0) 3–5 s after every move.
// Run it: build/host/tests/integration_app -ri -g App -n KnownDefectSomeMovesHuntAtRestSecondsLater
IGNORE_TEST(App, KnownDefectSomeMovesHuntAtRestSecondsLater) {
  rig.on_cycle = nullptr;
  boot(home());
  CHECK_TRUE(rig.mode(protocol::ModeCommandCode::Arm).accepted);
  const Vector6<double> h = home();
  uint32_t seed = 12345;
  auto uniform = [&] {  // in [-1, 1)
    seed = seed * 1664525u + 1013904223u;
    return double(seed >> 8) / 16777216.0 * 2 - 1;
  };
  int hunting = 0;
  for (int k = 0; k < 20; ++k) {
    Vector6<double> t = h;
    const double span[6] = {0.04, 0.04, 0.03, 0.08, 0.08, 0.1};
    for (int i = 0; i < 6; ++i) t(i) += span[i] * uniform();
    const uint8_t id = uint8_t(2 * k + 1);
    const Vector6<float> tf = t.cast<float>();
    CHECK_TRUE(rig.answer(protocol::MoveTargetPosition{tf(0), tf(1), tf(2), id}).accepted);
    CHECK_TRUE(rig.answer(protocol::MoveTargetOrientation{tf(3), tf(4), tf(5), id}).accepted);
    const protocol::MotionProfile profile = k % 2 ? protocol::MotionProfile::SCurve : protocol::MotionProfile::Trapezoid;
    CHECK_TRUE(rig.answer(rig.supervisor().execute_frame(id, 0.6f, profile)).accepted);
    CHECK_TRUE(reach(SupervisorState::Idle, 8.0));
    run_for(3.0);
    double leg_speed = 0;
    rig.on_cycle = [&] {
      leg_speed = std::fmax(leg_speed, double(rig.app().last_cycle().leg_velocity.cwiseAbs().maxCoeff()));
    };
    run_for(2.0);
    rig.on_cycle = nullptr;
    if (leg_speed > 0) ++hunting;
    rig.move(h, uint8_t(2 * k + 2));
    CHECK_TRUE(reach(SupervisorState::Idle, 8.0));
    run_for(1.0);
  }
  CHECK_EQUAL(0, hunting);
}
