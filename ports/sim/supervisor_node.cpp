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

namespace {

/// Adds one telemetry frame (`part` 0..5: actual XY, ZRoll, PitchYaw, reference XY, ZRoll, PitchYaw) to
/// the row; a frame of another cycle starts a new row. True when the row became complete.
bool add_part(TelemetryRow& row, int part, float a, float b, uint8_t cycle, uint64_t now_us) {
  if (row.parts == 0 || row.cycle != cycle) {
    row = TelemetryRow{};
    row.cycle = cycle;
    row.time_us = now_us;
  }
  float* v = part < 3 ? row.actual : row.reference;
  const int axis = 2 * (part % 3);
  v[axis] = a;
  v[axis + 1] = b;
  const auto before = row.parts;
  row.parts = uint8_t(row.parts | (1u << part));
  return row.parts == 0x3F && before != 0x3F;
}

}  // namespace

void SupervisorNode::on_frame(const hal::CanFrame& f, uint64_t now_us) {
  if (listener != nullptr) listener->on_frame(f);
  protocol::CommandAck ack;
  bool complete = false;
  Reports& r = reports_;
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
    case protocol::MessageKind::PoseActualXY: {
      protocol::PoseActualXY m;
      if (protocol::decode(f, &m) == Result::Ok) complete = add_part(row_, 0, m.x, m.y, m.cycle, now_us);
      break;
    }
    case protocol::MessageKind::PoseActualZRoll: {
      protocol::PoseActualZRoll m;
      if (protocol::decode(f, &m) == Result::Ok) complete = add_part(row_, 1, m.z, m.roll, m.cycle, now_us);
      break;
    }
    case protocol::MessageKind::PoseActualPitchYaw: {
      protocol::PoseActualPitchYaw m;
      if (protocol::decode(f, &m) == Result::Ok) complete = add_part(row_, 2, m.pitch, m.yaw, m.cycle, now_us);
      break;
    }
    case protocol::MessageKind::PoseReferenceXY: {
      protocol::PoseReferenceXY m;
      if (protocol::decode(f, &m) == Result::Ok) complete = add_part(row_, 3, m.x, m.y, m.cycle, now_us);
      break;
    }
    case protocol::MessageKind::PoseReferenceZRoll: {
      protocol::PoseReferenceZRoll m;
      if (protocol::decode(f, &m) == Result::Ok) complete = add_part(row_, 4, m.z, m.roll, m.cycle, now_us);
      break;
    }
    case protocol::MessageKind::PoseReferencePitchYaw: {
      protocol::PoseReferencePitchYaw m;
      if (protocol::decode(f, &m) == Result::Ok) complete = add_part(row_, 5, m.pitch, m.yaw, m.cycle, now_us);
      break;
    }
    case protocol::MessageKind::MoveResult:
      if (protocol::decode(f, &r.move_result) == Result::Ok) ++r.move_results;
      return;
    case protocol::MessageKind::CheckResult:
      if (protocol::decode(f, &r.check) == Result::Ok) ++r.checks;
      return;
    case protocol::MessageKind::FrameReportPosition: {
      protocol::FrameReportPosition m;
      if (protocol::decode(f, &m) != Result::Ok) return;
      float* v = r.frame[static_cast<int>(m.frame)];
      v[0] = m.x, v[1] = m.y, v[2] = m.z;
      if (m.frame == protocol::FrameId::Pivot) ++r.frame_reports;  // a pivot is one frame
      return;
    }
    case protocol::MessageKind::FrameReportOrientation: {
      protocol::FrameReportOrientation m;
      if (protocol::decode(f, &m) != Result::Ok) return;
      float* v = r.frame[static_cast<int>(m.frame)];
      v[3] = m.roll, v[4] = m.pitch, v[5] = m.yaw;
      ++r.frame_reports;  // the second half of a work or tool frame
      return;
    }
    case protocol::MessageKind::SoftLimitReport: {
      protocol::SoftLimitReport m;
      if (protocol::decode(f, &m) != Result::Ok) return;
      r.lower[m.axis] = m.lower;
      r.upper[m.axis] = m.upper;
      if (m.axis == 5) ++r.limit_reports;
      return;
    }
    case protocol::MessageKind::LegLengths123: {
      protocol::LegLengths123 m;
      if (protocol::decode(f, &m) != Result::Ok) return;
      for (int i = 0; i < 3; ++i) r.legs[i] = m.leg[i];
      return;
    }
    case protocol::MessageKind::LegLengths456: {
      protocol::LegLengths456 m;
      if (protocol::decode(f, &m) != Result::Ok) return;
      for (int i = 0; i < 3; ++i) r.legs[3 + i] = m.leg[i];
      ++r.leg_reports;
      return;
    }
    case protocol::MessageKind::DriveStates:
      if (protocol::decode(f, &r.drives) == Result::Ok) ++r.drive_reports;
      return;
    default:
      return;
  }
  if (complete && listener != nullptr) listener->on_telemetry(row_);
}

}  // namespace sixdof::sim
