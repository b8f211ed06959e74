// The supervising computer of the simulation: a node on the bus that speaks the
// protocol of firmware/protocol/sixdof.dbc to the App — its heartbeat every
// 50 ms while `heartbeat` is on, and the commands its caller scripts (modes,
// move targets, executes, stream set-points). Of what it receives it keeps the
// latest Status, the last CommandAcks, the pose telemetry being assembled and the
// latest answer of each kind (move results, checks, reports),
// and hands every frame, ack, status and completed telemetry row to an
// optional Listener (the host rig records them). Portable: no heap.
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/protocol/protocol.hpp"
#include "hal/can_bus.hpp"
#include "platform/types.hpp"

namespace sixdof::sim {

/// One cycle's pose telemetry: the App's FK estimate and its reference (m, rad, operator coordinates),
/// received at time_us; complete when its six frames carried the same cycle.
struct TelemetryRow {
  uint64_t time_us = 0;
  float reference[6] = {};
  float actual[6] = {};
  uint8_t cycle = 0;
  uint8_t parts = 0;  ///< bit per frame received for `cycle` (0x3F: complete)
};

/// The answers to queries and moves, the latest of each kind, with a count of each (a serial number).
struct Reports {
  protocol::MoveResult move_result;
  uint32_t move_results = 0;
  protocol::CheckResult check;
  uint32_t checks = 0;
  float frame[3][6] = {};  ///< work, tool, pivot (pivot: x, y, z only): the last FrameReport* halves
  uint32_t frame_reports = 0;
  float lower[6] = {}, upper[6] = {};  ///< soft limits
  uint32_t limit_reports = 0;
  float legs[6] = {};
  uint32_t leg_reports = 0;  ///< +1 per LegLengths456 (the second frame)
  protocol::DriveStates drives;
  uint32_t drive_reports = 0;
};

class SupervisorNode {
 public:
  static constexpr uint64_t kHeartbeatPeriodUs = 50000;
  static constexpr size_t kAckHistory = 16;  ///< the last CommandAcks kept

  class Listener {
   public:
    virtual void on_frame(const hal::CanFrame&) {}  ///< every frame received, before it is decoded
    virtual void on_ack(const protocol::CommandAck&) {}
    virtual void on_status(const protocol::Status&) {}
    virtual void on_telemetry(const TelemetryRow&) {}

   protected:
    ~Listener() = default;
  };

  explicit SupervisorNode(hal::CanBus& bus) : bus_(bus) {}

  /// End of a control period at now_us: the heartbeat when it is due (and on), then every frame received.
  void cycle(uint64_t now_us);

  bool send(const hal::CanFrame& f) { return bus_.send(f) == hal::CanResult::Ok; }
  template <class M>
  bool send(const M& m) {
    hal::CanFrame f;
    return protocol::encode(m, &f) == protocol::Result::Ok && send(f);
  }
  /// The frames of the usual commands, counters and sequences filled in.
  hal::CanFrame mode_frame(protocol::ModeCommandCode c);
  hal::CanFrame execute_frame(uint8_t move_id, float scale = 1.0f,
                              protocol::MotionProfile profile = protocol::MotionProfile::Trapezoid) const;
  /// A streamed set-point pair (x, y, z, roll, pitch, yaw) with this sequence number.
  bool stream(const Vector6<float>& p, uint8_t sequence);

  /// Acks received so far (a serial number: the k-th ack has serial k).
  uint32_t acks() const { return acks_; }
  /// The first ack answering identifier `id` after the one with serial `after`; acked_id 0 if none (kept).
  protocol::CommandAck ack_after(uint32_t after, uint32_t id) const;
  const protocol::CommandAck& last_ack() const { return history_[(acks_ + kAckHistory - 1) % kAckHistory]; }
  uint32_t statuses() const { return statuses_; }
  const protocol::Status& last_status() const { return status_; }
  const Reports& reports() const { return reports_; }

  // The scenarios' knobs on this simulated node, set and read directly by the tests.
  // NOLINTBEGIN(cppcoreguidelines-non-private-member-variables-in-classes)
  bool heartbeat = true;  ///< the supervisor's heartbeat; off: the App loses its supervisor
  uint64_t last_heartbeat_us = 0;
  Listener* listener = nullptr;
  // NOLINTEND(cppcoreguidelines-non-private-member-variables-in-classes)

 private:
  void on_frame(const hal::CanFrame& f, uint64_t now_us);

  hal::CanBus& bus_;
  uint8_t counter_ = 0;
  protocol::CommandAck history_[kAckHistory] = {};
  uint32_t acks_ = 0;
  protocol::Status status_;
  uint32_t statuses_ = 0;
  TelemetryRow row_;
  Reports reports_;
};

}  // namespace sixdof::sim
