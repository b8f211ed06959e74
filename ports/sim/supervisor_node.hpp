// The supervising computer of the simulation: a node on the bus that speaks the
// protocol of firmware/protocol/sixdof.dbc to the App — its heartbeat every
// 50 ms while `heartbeat` is on, and the commands its caller scripts (modes,
// move targets, executes, stream set-points). Of what it receives it keeps the
// latest Status, the last CommandAcks and the pose telemetry being assembled,
// and hands every frame, ack, status and completed telemetry row to an
// optional Listener (the host rig records them). Portable: no heap.
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/protocol/protocol.hpp"
#include "hal/can_bus.hpp"
#include "platform/types.hpp"

namespace sixdof::sim {

/// One cycle's pose telemetry: the App's FK estimate and its reference (m, rad), received at time_us.
struct TelemetryRow {
  uint64_t time_us = 0;
  float reference[6] = {};
  float actual[6] = {};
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
};

}  // namespace sixdof::sim
