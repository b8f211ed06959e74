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

TEST(SupervisorNode, AssemblesOneTelemetryRowFromTheFourPoseFrames) {
  node.heartbeat = false;
  Rows rows;
  node.listener = &rows;
  bus.inbox.push_back(frame_of(protocol::PoseActualPosition{0.01f, -0.02f, 0.54f, 5}));
  bus.inbox.push_back(frame_of(protocol::PoseActualOrientation{0.1f, -0.05f, 0.2f, 5}));
  bus.inbox.push_back(frame_of(protocol::PoseReferencePosition{0.011f, -0.021f, 0.541f, 5}));
  bus.inbox.push_back(frame_of(protocol::PoseReferenceOrientation{0.11f, -0.051f, 0.21f, 5}));
  node.cycle(8000);
  CHECK_EQUAL(4, rows.frames);
  CHECK_EQUAL(1, int(rows.rows.size()));
  const sim::TelemetryRow& r = rows.rows[0];
  CHECK_EQUAL(8000u, r.time_us);
  DOUBLES_EQUAL(0.54, r.actual[2], 1e-5);  // the wire's 10 µm step
  DOUBLES_EQUAL(-0.051, r.reference[4], 1e-5);
}
