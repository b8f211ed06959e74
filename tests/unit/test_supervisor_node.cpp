// The sim's supervising computer (ports/sim/supervisor_node.hpp) on a scripted bus: its heartbeat
// period, the counters of its commands, the acks it keeps and finds, the telemetry rows it assembles.
#include <cstdint>
#include <vector>

#include "ports/sim/supervisor_node.hpp"
#include "tests/support/scripted_bus.hpp"

#include "tests/support/frame_of.hpp"

#include <CppUTest/TestHarness.h>

using namespace sixdof;
using hal::CanFrame;
using hal::CanResult;
using test::frame_of;

namespace {

struct Rows final : sim::SupervisorNode::Listener {
  std::vector<sim::TelemetryRow> rows;
  int frames = 0;
  void on_frame(const CanFrame&) override { ++frames; }
  void on_telemetry(const sim::TelemetryRow& r) override { rows.push_back(r); }
};

}  // namespace

TEST_GROUP(SupervisorNode) {
  test::ScriptedBus bus;
  sim::SupervisorNode node{bus};
};

TEST(SupervisorNode, HeartbeatEvery50msWhileOnAndOneCounterForEverything) {
  for (uint64_t t = 4000; t <= 200000; t += 4000) node.cycle(t);
  CHECK_EQUAL(3, int(bus.sent.size()));  // at 52, 104 and 156 ms: the first period boundary ≥ 50 ms after the last
  protocol::SupervisorHeartbeat hb;
  CHECK_TRUE(protocol::decode(bus.sent[0], &hb) == protocol::Result::Ok);
  CHECK_EQUAL(0, hb.counter);
  const CanFrame arm = node.mode_frame(protocol::ModeCommandCode::Arm);  // the next counter value
  protocol::ModeCommand m;
  CHECK_TRUE(protocol::decode(arm, &m) == protocol::Result::Ok);
  CHECK_EQUAL(3, m.counter);
  node.heartbeat = false;
  for (uint64_t t = 204000; t <= 400000; t += 4000) node.cycle(t);
  CHECK_EQUAL(3, int(bus.sent.size()));
}

TEST(SupervisorNode, KeepsTheLastSixteenAcksAndFindsTheFirstAnswerAfterAMark) {
  node.heartbeat = false;
  for (uint8_t k = 0; k < 20; ++k) {
    protocol::CommandAck a;
    a.acked_id = k % 2 ? protocol::kIdModeCommand : protocol::kIdMoveExecute;
    a.accepted = true;
    a.reason = protocol::AckReason::None;
    a.tag = k;
    bus.inbox.push_back(frame_of(a));
  }
  node.cycle(4000);
  CHECK_EQUAL(20u, node.acks());
  CHECK_EQUAL(19, node.last_ack().tag);
  CHECK_EQUAL(7, node.ack_after(6, protocol::kIdModeCommand).tag);  // serials 6.. : the first ModeCommand ack
  CHECK_EQUAL(8, node.ack_after(7, protocol::kIdMoveExecute).tag);
  CHECK_EQUAL(5, node.ack_after(0, protocol::kIdModeCommand).tag);        // serials 0..3 are forgotten (16 kept)
  CHECK_EQUAL(0, node.ack_after(20, protocol::kIdModeCommand).acked_id);  // nothing after the last
}

TEST(SupervisorNode, AssemblesOneTelemetryRowFromTheSixPoseFramesOfOneCycle) {
  node.heartbeat = false;
  Rows rows;
  node.listener = &rows;
  // A stray frame of cycle 4 first: it starts a row that cycle 5's frames replace.
  bus.inbox.push_back(frame_of(protocol::PoseReferencePitchYaw{0.5f, 0.5f, 4}));
  bus.inbox.push_back(frame_of(protocol::PoseActualXY{0.010001f, -0.020003f, 5}));
  bus.inbox.push_back(frame_of(protocol::PoseActualZRoll{0.540007f, 0.1f, 5}));
  bus.inbox.push_back(frame_of(protocol::PoseActualPitchYaw{-0.05f, 0.2f, 5}));
  bus.inbox.push_back(frame_of(protocol::PoseReferenceXY{0.011f, -0.021f, 5}));
  bus.inbox.push_back(frame_of(protocol::PoseReferenceZRoll{0.541f, 0.11f, 5}));
  bus.inbox.push_back(frame_of(protocol::PoseReferencePitchYaw{-0.051f, 0.21f, 5}));
  // A lone frame of cycle 6 completes nothing.
  bus.inbox.push_back(frame_of(protocol::PoseActualXY{0.3f, 0.3f, 6}));
  node.cycle(8000);
  CHECK_EQUAL(8, rows.frames);
  CHECK_EQUAL(1, int(rows.rows.size()));
  const sim::TelemetryRow& r = rows.rows[0];
  CHECK_EQUAL(8000u, r.time_us);
  CHECK_EQUAL(5, r.cycle);
  DOUBLES_EQUAL(0.540007, r.actual[2], 0.6e-6);  // the wire's 1 µm step
  DOUBLES_EQUAL(-0.020003, r.actual[1], 0.6e-6);
  DOUBLES_EQUAL(-0.051, r.reference[4], 0.6e-6);
  DOUBLES_EQUAL(0.21, r.reference[5], 0.6e-6);
}

TEST(SupervisorNode, KeepsTheLatestReportOfEachKind) {
  node.heartbeat = false;
  bus.inbox.push_back(frame_of(protocol::MoveResult{7, protocol::MoveOutcome::InPosition, 2e-6f, 3e-6f}));
  bus.inbox.push_back(frame_of(protocol::FrameReportPosition{protocol::FrameId::Tool, 0.0f, 0.0f, 0.1f}));
  bus.inbox.push_back(frame_of(protocol::FrameReportOrientation{protocol::FrameId::Tool, 0.0f, 0.0f, 0.5f}));
  for (uint8_t a = 0; a < 6; ++a) bus.inbox.push_back(frame_of(protocol::SoftLimitReport{a, -0.01f * a, 0.02f}));
  bus.inbox.push_back(frame_of(protocol::LegLengths123{{0.61f, 0.62f, 0.63f}}));
  bus.inbox.push_back(frame_of(protocol::LegLengths456{{0.64f, 0.65f, 0.66f}}));
  node.cycle(4000);
  const sim::Reports& r = node.reports();
  CHECK_EQUAL(1u, r.move_results);
  CHECK_EQUAL(7, r.move_result.move_id);
  DOUBLES_EQUAL(3e-6, r.move_result.orientation_error, 1e-9);
  CHECK_EQUAL(1u, r.frame_reports);
  DOUBLES_EQUAL(0.1, r.frame[1][2], 1e-6);
  DOUBLES_EQUAL(0.5, r.frame[1][5], 1e-6);
  CHECK_EQUAL(1u, r.limit_reports);
  DOUBLES_EQUAL(-0.05, r.lower[5], 1e-6);
  CHECK_EQUAL(1u, r.leg_reports);
  DOUBLES_EQUAL(0.66, r.legs[5], 1e-6);
}
