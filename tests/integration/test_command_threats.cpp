// The command path's threat model (README "Who can command the platform"): CAN has no authentication, so
// what a frame can do is decided by its identifier and the controller's state alone. These tests hold the
// rules a node on the bus meets: commands only on the protocol's identifiers, only in the states that
// allow them, arming only with a live supervisor heartbeat, an E-stop that nothing masks, no replay of a
// move. (A node that forges the drives' own frames is out of scope: README says what to do about it.)
#include <cstdint>

#include "firmware/app.hpp"
#include "firmware/canopen.hpp"
#include "firmware/default_image.hpp"
#include "platform/little_endian.hpp"
#include "tools/rig/firmware_rig.hpp"

#include "tests/support/frame_of.hpp"

#include <CppUTest/TestHarness.h>

using namespace sixdof;
using hal::CanFrame;
using protocol::AckReason;
using protocol::ModeCommandCode;
using test::frame_of;

TEST_GROUP(CommandThreats) {
  FirmwareRig rig{default_image()};
  SupervisorState state() { return rig.app().supervisor().state(); }
  void boot() {
    rig.launch(rig.home());
    CHECK_TRUE(rig.reach(SupervisorState::Idle, 10.0));
  }
  Vector6<double> target(double dx) {
    Vector6<double> t = rig.home();
    t(0) += dx;
    return t;
  }
};

// A command's payload on any identifier but its own does nothing: no acknowledgement, no state change.
TEST(CommandThreats, CommandsCountOnlyOnTheProtocolsIdentifiers) {
  boot();
  const CanFrame arm = frame_of(protocol::ModeCommand{ModeCommandCode::Arm, 1});
  const uint32_t acks = rig.supervisor().acks();
  for (uint32_t id = 0x011; id <= 0x07F; ++id) {
    if (id == protocol::kIdModeCommand || id == protocol::kIdEStop) continue;
    CanFrame f = arm;
    f.id = id;
    rig.send(f);
    rig.cycle();
  }
  rig.run_for(0.05);
  CHECK_FALSE(rig.app().supervisor().armed());
  CHECK_TRUE(state() == SupervisorState::Idle);
  // Only the command identifiers that answer do (malformed: an Arm payload is not a target; on Query's
  // identifier its two bytes are a valid query, answered with a report that changes nothing): the move and
  // stream halves, MoveExecute, JogCommand, MoveCheck (its answer is a CheckResult), the two FrameSet halves,
  // SoftLimitSet and Query.
  CHECK_TRUE(rig.supervisor().acks() - acks <= 11);
  CHECK_TRUE(rig.answer(arm).accepted);  // on its identifier it arms
}

// Arming needs the supervisor's heartbeat alive; before the first heartbeat nothing arms or moves.
TEST(CommandThreats, ArmingNeedsALiveSupervisorHeartbeat) {
  rig.supervisor().heartbeat = false;
  boot();
  CHECK_TRUE(rig.mode(ModeCommandCode::Arm).reason == AckReason::WrongState);
  CHECK_TRUE(rig.move(target(0.01), 1).execute.reason == AckReason::WrongState);
  rig.supervisor().heartbeat = true;
  rig.run_for(0.05);
  CHECK_TRUE(rig.mode(ModeCommandCode::Arm).reason == AckReason::None);
  CHECK_TRUE(rig.move(target(0.01), 2).execute.reason == AckReason::None);
}

// Every state refuses what it does not allow, with a reason.
TEST(CommandThreats, EachStateRefusesWhatItDoesNotAllow) {
  boot();
  CHECK_TRUE(rig.move(target(0.01), 1).execute.reason == AckReason::WrongState);      // disarmed
  CHECK_TRUE(rig.mode(ModeCommandCode::ResetFault).reason == AckReason::WrongState);  // nothing to reset
  CHECK_TRUE(rig.mode(ModeCommandCode::Arm).reason == AckReason::None);
  CHECK_TRUE(rig.move(target(0.04), 2).execute.reason == AckReason::None);
  rig.run_for(0.05);
  CHECK_TRUE(state() == SupervisorState::Running);
  CHECK_TRUE(rig.move(target(0.0), 3).execute.reason == AckReason::None);  // a new move re-targets a running one
  CHECK_TRUE(rig.mode(ModeCommandCode::SelectPi).reason == AckReason::Busy);
  CHECK_TRUE(rig.mode(ModeCommandCode::Disarm).reason == AckReason::WrongState);
  CHECK_TRUE(rig.mode(ModeCommandCode::Stop).reason == AckReason::None);
  CHECK_TRUE(state() == SupervisorState::Stopping);
  CHECK_TRUE(rig.move(target(0.02), 4).execute.reason == AckReason::Busy);  // a stop is not re-targeted
  CanFrame estop;
  estop.id = protocol::kIdEStop;
  rig.send(estop);
  CHECK_TRUE(rig.reach(SupervisorState::EStop, 0.02));
  CHECK_TRUE(rig.mode(ModeCommandCode::Arm).reason == AckReason::WrongState);
  CHECK_TRUE(rig.move(target(0.0), 5).execute.reason == AckReason::WrongState);
  // A controller choice may change in EStop (the next move uses it); it moves nothing.
  CHECK_TRUE(rig.mode(ModeCommandCode::SelectPi).reason == AckReason::None);
  CHECK_TRUE(rig.app().controller() == ControllerKind::Pi);
  CHECK_TRUE(state() == SupervisorState::EStop);
  CHECK_FALSE(rig.motion_commanded_since(rig.now()));
}

// The E-stop is acted on in the poll that receives it, before any other frame of that period is
// looked at, and whatever its payload: a flood of other frames in the same period does not mask it.
TEST(CommandThreats, AFloodOfOtherFramesDoesNotMaskTheEStop) {
  boot();
  CHECK_TRUE(rig.mode(ModeCommandCode::Arm).reason == AckReason::None);
  CHECK_TRUE(rig.move(target(0.05), 1).execute.reason == AckReason::None);
  rig.run_for(0.1);
  CHECK_TRUE(state() == SupervisorState::Running);
  // 60 frames in one period (the simulated receive queue holds 64; a saturated 1 Mbit/s bus carries at
  // most 85 in 4 ms), malformed commands and heartbeats, with the E-stop last.
  for (int k = 0; k < 59; ++k) {
    CanFrame f;
    f.id = k % 2 ? protocol::kIdModeCommand : protocol::kIdSupervisorHeartbeat;
    f.dlc = uint8_t(k % 9);
    for (int b = 0; b < 8; ++b) f.data[b] = uint8_t(k * 37 + b);
    rig.send(f);
  }
  CanFrame estop;
  estop.id = protocol::kIdEStop;
  estop.dlc = 3;  // a payload that decodes to nothing: still an E-stop
  rig.send(estop);
  rig.cycle();
  CHECK_TRUE(state() == SupervisorState::EStop);
  // The RPDOs of that very period already carry quick stop.
  const uint64_t now = rig.now();
  int rpdos = 0;
  for (const FirmwareRig::Heard& h : rig.heard) {
    if (h.time_us != now || (h.frame.id & 0x780) != canopen::kRpdo1Base) continue;
    ++rpdos;
    CHECK_EQUAL(canopen::kCwQuickStop, get_u16(h.frame.data));
    CHECK_EQUAL(0u, get_u32(h.frame.data + 2));
  }
  CHECK_EQUAL(6, rpdos);
}

// A move is executed once: its Execute replayed later, or its three frames replayed after another move,
// are refused; an Execute before its target, or with halves of two moves, too.
TEST(CommandThreats, AMoveIsNotReplayedNorTakenOutOfOrder) {
  boot();
  CHECK_TRUE(rig.mode(ModeCommandCode::Arm).reason == AckReason::None);
  protocol::MoveExecute early;
  early.move_id = 1;
  CHECK_TRUE(rig.answer(frame_of(early)).reason == AckReason::MoveIdMismatch);  // no target yet
  CHECK_TRUE(rig.move(target(0.02), 1).execute.reason == AckReason::None);
  CHECK_TRUE(rig.reach(SupervisorState::Idle, 3.0));
  CHECK_TRUE(rig.answer(frame_of(early)).reason == AckReason::MoveIdMismatch);  // the Execute replayed
  // All three frames of move 1 replayed: its id is not ahead of the last executed one.
  CHECK_TRUE(rig.move(target(0.02), 1).execute.reason == AckReason::MoveIdMismatch);
  CHECK_TRUE(rig.move(target(0.0), 5).execute.reason == AckReason::None);  // ids may skip ahead
  CHECK_TRUE(rig.reach(SupervisorState::Idle, 3.0));
  CHECK_TRUE(rig.move(target(0.02), 4).execute.reason == AckReason::MoveIdMismatch);    // behind
  CHECK_TRUE(rig.move(target(0.02), 133).execute.reason == AckReason::MoveIdMismatch);  // 128 ahead: behind
  // Halves of two different moves.
  CHECK_TRUE(
      rig.answer(frame_of(protocol::MoveTargetPosition{float(rig.home()(0)), 0, float(rig.home()(2)), 6})).accepted);
  CHECK_TRUE(rig.answer(frame_of(protocol::MoveTargetOrientation{0, 0, 0, 7})).accepted);
  protocol::MoveExecute mixed;
  mixed.move_id = 6;
  CHECK_TRUE(rig.answer(frame_of(mixed)).reason == AckReason::MoveIdMismatch);
  mixed.move_id = 7;
  CHECK_TRUE(rig.answer(frame_of(mixed)).reason == AckReason::MoveIdMismatch);
  // Status reports the last executed move, also after an E-stop and the reset that re-homes: a client
  // that sends Status.move_id + 1 (sixdof-ctl) is ahead of it.
  CanFrame estop;
  estop.id = protocol::kIdEStop;
  rig.send(estop);
  CHECK_TRUE(rig.reach(SupervisorState::EStop, 0.02));
  CHECK_TRUE(rig.mode(ModeCommandCode::ResetFault).reason == AckReason::None);
  CHECK_TRUE(rig.reach(SupervisorState::Idle, 10.0));
  rig.run_for(0.05);
  CHECK_EQUAL(5, rig.supervisor().last_status().move_id);
  CHECK_TRUE(rig.mode(ModeCommandCode::Arm).reason == AckReason::None);
  CHECK_TRUE(rig.move(target(0.01), uint8_t(rig.supervisor().last_status().move_id + 1)).execute.reason ==
             AckReason::None);
  CHECK_TRUE(rig.reach(SupervisorState::Idle, 3.0));
}
