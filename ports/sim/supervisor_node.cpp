#include "ports/sim/supervisor_node.hpp"

namespace sixdof::sim {

using protocol::Result;

void SupervisorNode::cycle(uint64_t now_us) {
  if (heartbeat && now_us - last_heartbeat_us >= kHeartbeatPeriodUs) {
    send(protocol::SupervisorHeartbeat{counter_++});
    last_heartbeat_us = now_us;
  }
  hal::CanFrame f;
  while (bus_.receive(&f) == hal::CanResult::Ok) on_frame(f, now_us);
}

hal::CanFrame SupervisorNode::mode_frame(protocol::ModeCommandCode c) {
  hal::CanFrame f;
  protocol::encode(protocol::ModeCommand{c, counter_++}, &f);
  return f;
}

// A member like the node's other frame builders, although it needs none of the node's state.
// NOLINTNEXTLINE(readability-convert-member-functions-to-static)
hal::CanFrame SupervisorNode::execute_frame(uint8_t move_id, float scale, protocol::MotionProfile profile) const {
  hal::CanFrame f;
  protocol::encode(protocol::MoveExecute{move_id, profile, scale, scale, scale}, &f);
  return f;
}

bool SupervisorNode::stream(const Vector6<float>& p, uint8_t sequence) {
  const bool a = send(protocol::StreamSetpointPosition{p(0), p(1), p(2), sequence});
  const bool b = send(protocol::StreamSetpointOrientation{p(3), p(4), p(5), sequence});
  return a && b;
}

protocol::CommandAck SupervisorNode::ack_after(uint32_t after, uint32_t id) const {
  const uint32_t oldest = acks_ > kAckHistory ? acks_ - kAckHistory : 0;
  for (uint32_t k = after > oldest ? after : oldest; k < acks_; ++k) {
    if (history_[k % kAckHistory].acked_id == id) return history_[k % kAckHistory];
  }
  return protocol::CommandAck{};
}

void SupervisorNode::on_frame(const hal::CanFrame& f, uint64_t now_us) {
  if (listener != nullptr) listener->on_frame(f);
  protocol::CommandAck ack;
  protocol::PoseActualPosition ap;
  protocol::PoseActualOrientation ao;
  protocol::PoseReferencePosition rp;
  protocol::PoseReferenceOrientation ro;
  switch (protocol::classify(f)) {
    case protocol::MessageKind::CommandAck:
      if (protocol::decode(f, &ack) != Result::Ok) return;
      history_[acks_++ % kAckHistory] = ack;
      if (listener != nullptr) listener->on_ack(ack);
      return;
    case protocol::MessageKind::Status:
      if (protocol::decode(f, &status_) != Result::Ok) return;
      ++statuses_;
      if (listener != nullptr) listener->on_status(status_);
      return;
    // The four pose frames of one cycle arrive in identifier order: 0x050 (first) .. 0x053 (last).
    case protocol::MessageKind::PoseActualPosition:
      if (protocol::decode(f, &ap) != Result::Ok) return;
      row_ = TelemetryRow{};
      row_.time_us = now_us;
      row_.actual[0] = ap.x, row_.actual[1] = ap.y, row_.actual[2] = ap.z;
      return;
    case protocol::MessageKind::PoseActualOrientation:
      if (protocol::decode(f, &ao) != Result::Ok) return;
      row_.actual[3] = ao.roll, row_.actual[4] = ao.pitch, row_.actual[5] = ao.yaw;
      return;
    case protocol::MessageKind::PoseReferencePosition:
      if (protocol::decode(f, &rp) != Result::Ok) return;
      row_.reference[0] = rp.x, row_.reference[1] = rp.y, row_.reference[2] = rp.z;
      return;
    case protocol::MessageKind::PoseReferenceOrientation:
      if (protocol::decode(f, &ro) != Result::Ok) return;
      row_.reference[3] = ro.roll, row_.reference[4] = ro.pitch, row_.reference[5] = ro.yaw;
      if (listener != nullptr) listener->on_telemetry(row_);
      return;
    default:
      return;
  }
}

}  // namespace sixdof::sim
