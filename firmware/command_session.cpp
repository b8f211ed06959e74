#include "firmware/command_session.hpp"

namespace sixdof {

using protocol::AckReason;
using protocol::MessageKind;
using protocol::Result;

Command CommandSession::receive(const hal::CanFrame& f, MessageKind kind, uint64_t now) {
  Command c;
  c.id = f.id;
  switch (kind) {
    case MessageKind::SupervisorHeartbeat: {
      protocol::SupervisorHeartbeat m;
      if (protocol::decode(f, &m) == Result::Ok) {
        heartbeat_seen_ = true;
        last_heartbeat_us_ = now;
      }
      return c;
    }
    case MessageKind::ModeCommand:
      ++commands_;
      if (protocol::decode(f, &c.mode) != Result::Ok) {
        acknowledge(f.id, AckReason::Malformed, 0);
        return c;
      }
      c.kind = Command::Kind::Mode;
      return c;
    case MessageKind::MoveTargetPosition:
      ++commands_;
      have_position_ = protocol::decode(f, &position_) == Result::Ok;  // a bad frame voids the half
      acknowledge(f.id, have_position_ ? AckReason::None : AckReason::Malformed,
                  have_position_ ? position_.move_id : 0);
      return c;
    case MessageKind::MoveTargetOrientation:
      ++commands_;
      have_orientation_ = protocol::decode(f, &orientation_) == Result::Ok;
      acknowledge(f.id, have_orientation_ ? AckReason::None : AckReason::Malformed,
                  have_orientation_ ? orientation_.move_id : 0);
      return c;
    case MessageKind::MoveExecute:
      ++commands_;
      if (protocol::decode(f, &c.execute) != Result::Ok) {
        acknowledge(f.id, AckReason::Malformed, 0);
        return c;
      }
      c.kind = Command::Kind::Move;
      return c;
    case MessageKind::MoveCheck: {
      ++commands_;
      protocol::MoveCheck m;
      if (protocol::decode(f, &m) != Result::Ok) {
        acknowledge(f.id, AckReason::Malformed, 0);
        return c;
      }
      c.execute = protocol::MoveExecute{m.move_id, m.profile, m.velocity_scale, m.acceleration_scale, m.jerk_scale};
      c.kind = Command::Kind::Check;
      return c;
    }
    case MessageKind::JogCommand:
      return decoded(f, &Command::jog, Command::Kind::Jog, c);
    case MessageKind::FrameSetPosition:
      return decoded(f, &Command::frame_position, Command::Kind::FramePosition, c);
    case MessageKind::FrameSetOrientation:
      return decoded(f, &Command::frame_orientation, Command::Kind::FrameOrientation, c);
    case MessageKind::SoftLimitSet:
      return decoded(f, &Command::limits, Command::Kind::SoftLimits, c);
    case MessageKind::Query:
      return decoded(f, &Command::query, Command::Kind::Query, c);
    case MessageKind::StreamSetpointPosition:
    case MessageKind::StreamSetpointOrientation: {
      ++commands_;
      const bool position = kind == MessageKind::StreamSetpointPosition;
      const Result r = position ? protocol::decode(f, &stream_position_) : protocol::decode(f, &stream_orientation_);
      (position ? have_stream_position_ : have_stream_orientation_) = r == Result::Ok;
      if (r != Result::Ok) {
        acknowledge(f.id, AckReason::Malformed, 0);
        return c;
      }
      // The pair is complete when both halves carry the same sequence; it is used once.
      if (!have_stream_position_ || !have_stream_orientation_ ||
          stream_position_.sequence != stream_orientation_.sequence)
        return c;
      have_stream_position_ = have_stream_orientation_ = false;
      c.kind = Command::Kind::Stream;
      c.sequence = stream_position_.sequence;
      c.setpoint << stream_position_.x, stream_position_.y, stream_position_.z, stream_orientation_.roll,
          stream_orientation_.pitch, stream_orientation_.yaw;
      return c;
    }
    default:
      return c;  // another node's telemetry or acknowledgement
  }
}

template <class M>
Command CommandSession::decoded(const hal::CanFrame& f, M Command::*field, Command::Kind kind, Command c) {
  ++commands_;
  if (protocol::decode(f, &(c.*field)) != Result::Ok) {
    acknowledge(f.id, AckReason::Malformed, 0);
    return c;
  }
  c.kind = kind;
  return c;
}

bool CommandSession::target(uint8_t move_id, Vector6<float>* pose) const {
  if (!have_position_ || !have_orientation_ || position_.move_id != move_id || orientation_.move_id != move_id)
    return false;
  *pose << position_.x, position_.y, position_.z, orientation_.roll, orientation_.pitch, orientation_.yaw;
  return true;
}

void CommandSession::acknowledge(uint32_t id, AckReason reason, uint8_t tag) {
  protocol::CommandAck a;
  a.acked_id = uint16_t(id);
  a.accepted = reason == AckReason::None;
  a.reason = reason;
  a.tag = tag;
  if (!a.accepted) ++rejected_;
  hal::CanFrame f;
  if (protocol::encode(a, &f) == Result::Ok && bus_.send(f) != hal::CanResult::Ok) ++send_failures_;
}

}  // namespace sixdof
