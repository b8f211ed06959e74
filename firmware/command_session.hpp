// The App's conversation with the supervising computer (firmware/protocol/sixdof.dbc):
// its heartbeat, the two halves of a move target (paired by move id, executed
// once), the two halves of a streamed set-point (paired by sequence, used
// once), the jog, check, frame, soft-limit and query commands, and the
// CommandAck that answers every ModeCommand, MoveTarget*, MoveExecute, FrameSet*,
// SoftLimitSet and Query (a stream pair or a jog only when it is refused, so a
// 250 Hz stream does not double the traffic; MoveCheck has its CheckResult;
// heartbeats are not answered). A frame that does not
// decode is answered Malformed here and voids the half it carried; what a
// command does is decided by the App. No heap, no exceptions.
#pragma once

#include <cstdint>

#include "firmware/protocol/protocol.hpp"
#include "hal/can_bus.hpp"
#include "platform/types.hpp"

namespace sixdof {

/// A decoded command the App acts on.
struct Command {
  enum class Kind : uint8_t { None, Mode, Move, Check, Stream, Jog, FramePosition, FrameOrientation, SoftLimits, Query };
  Kind kind = Kind::None;
  uint32_t id = 0;  ///< the identifier of the frame that completed it (the one answered)
  protocol::ModeCommand mode;
  protocol::MoveExecute execute;  ///< of a Move, and of a Check (MoveCheck has the same signals)
  protocol::JogCommand jog;
  protocol::FrameSetPosition frame_position;
  protocol::FrameSetOrientation frame_orientation;
  protocol::SoftLimitSet limits;
  protocol::Query query;
  uint8_t sequence = 0;                              ///< of a stream pair
  Vector6<float> setpoint = Vector6<float>::Zero();  ///< of a stream pair
};

class CommandSession {
 public:
  explicit CommandSession(hal::CanBus& bus) : bus_(bus) {}

  /// A frame on a command identifier (not the E-stop): what the App must act on, if anything.
  Command receive(const hal::CanFrame& f, protocol::MessageKind kind, uint64_t now);
  /// Sends the CommandAck for the frame `id` (tag: its counter, move id or sequence).
  void acknowledge(uint32_t id, protocol::AckReason reason, uint8_t tag);
  /// Sends an answer (CheckResult, a report, MoveResult).
  template <class M>
  void send(const M& m) {
    hal::CanFrame f;
    if (protocol::encode(m, &f) != protocol::Result::Ok || bus_.send(f) != hal::CanResult::Ok) ++send_failures_;
  }

  /// The target both halves carry for `move_id`; false when a half is missing or carries another id.
  bool target(uint8_t move_id, Vector6<float>* pose) const;
  /// A target is executed once: both halves are used up.
  void use_target() { have_position_ = have_orientation_ = false; }
  /// Target and stream halves are forgotten (a stop, an E-stop, a reset).
  void forget_halves() {
    have_position_ = have_orientation_ = have_stream_position_ = have_stream_orientation_ = false;
  }

  /// Supervised from the first heartbeat: it came within `timeout_ms` of `now` (the latest time seen;
  /// timeout 0: not supervised, always true).
  bool heartbeat_ok(uint64_t now, uint32_t timeout_ms) const {
    return timeout_ms == 0 || (heartbeat_seen_ && now - last_heartbeat_us_ <= uint64_t(timeout_ms) * 1000);
  }
  bool heartbeat_seen() const { return heartbeat_seen_; }

  uint32_t commands() const { return commands_; }            ///< command frames received (heartbeats excluded)
  uint32_t rejected() const { return rejected_; }            ///< of them, answered with a refusal
  uint32_t send_failures() const { return send_failures_; }  ///< acknowledgements the bus did not take

 private:
  /// Decodes a one-frame command into c.*field: `c` as `kind`, or answered Malformed.
  template <class M>
  Command decoded(const hal::CanFrame& f, M Command::*field, Command::Kind kind, Command c);

  hal::CanBus& bus_;
  bool heartbeat_seen_ = false;
  uint64_t last_heartbeat_us_ = 0;
  protocol::MoveTargetPosition position_;
  protocol::MoveTargetOrientation orientation_;
  bool have_position_ = false, have_orientation_ = false;
  protocol::StreamSetpointPosition stream_position_;
  protocol::StreamSetpointOrientation stream_orientation_;
  bool have_stream_position_ = false, have_stream_orientation_ = false;
  uint32_t commands_ = 0, rejected_ = 0, send_failures_ = 0;
};

}  // namespace sixdof
