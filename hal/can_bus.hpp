// CAN bus interface (classic CAN, 11-bit identifiers used by CANopen; 29-bit
// frames are carried but not used by sixdof). Non-blocking, explicit results,
// explicit bus state — in the spirit of Zephyr's CAN API. Each port implements
// it statically (SocketCAN, bxCAN, the in-memory simulation bus).
//
// Execution contract (hal/README.md): the firmware calls every method from one
// context — the one that runs App::poll() and App::tick() (thread mode on an
// MCU, the loop thread on Linux). A port's receive interrupt only moves frames
// from the controller into the port's fixed ring buffer and counts the frames
// it has to drop (CanBusStatus::rx_overruns); a transmit interrupt only moves
// queued frames into free mailboxes. Nothing here blocks or allocates.
#pragma once

#include <cstddef>
#include <cstdint>

namespace sixdof::hal {

struct CanFrame {
  uint32_t id = 0;  ///< 11-bit (or 29-bit when extended) identifier
  uint8_t dlc = 0;  ///< 0..8
  bool extended = false;
  bool rtr = false;
  uint8_t data[8] = {};
  uint64_t timestamp_us = 0;  ///< receive time on the bus's clock (set by the driver)
};

enum class CanResult : uint8_t {
  Ok,
  Empty,    ///< receive: nothing pending
  Full,     ///< send: the transmit queue is full; try again next cycle
  BusOff,   ///< the controller is bus-off and does not transmit
  Invalid,  ///< malformed frame (dlc > 8, id out of range) or bad argument
  Error,    ///< the driver failed (details in its log)
};

/// ISO 11898 fault confinement states, and Stopped: the controller is not on the bus at all (a Linux
/// interface that is down or has disappeared, an adapter unplugged); recover() tries to rejoin.
enum class CanBusState : uint8_t { ErrorActive, ErrorWarning, ErrorPassive, BusOff, Stopped };

/// The controller's state, its error counters and the receive overruns, read together.
struct CanBusStatus {
  CanBusState state = CanBusState::ErrorActive;
  uint8_t tx_errors = 0;     ///< transmit error counter (TEC), saturated to 255
  uint8_t rx_errors = 0;     ///< receive error counter (REC), saturated to 255
  uint32_t rx_overruns = 0;  ///< frames lost since start because a receive buffer was full (wraps)
};

/// Accept a frame when (frame.id & mask) == (id & mask).
///
/// `priority`: frames that match a priority filter are kept in a receive buffer of their own, which a
/// flood on the other filters cannot fill, and receive() returns them before any other pending frame
/// (in the order they came among themselves). For the few identifiers that must not be lost behind
/// ordinary traffic (the E-stop). A port with a single receive buffer treats it as an ordinary filter:
/// SocketCAN (the kernel's socket buffer holds thousands of frames) and the simulated endpoint
/// (ports/sim) do; the bxCAN port gives priority filters their own hardware FIFO and ring.
struct CanFilter {
  uint32_t id = 0;
  uint32_t mask = 0;
  bool priority = false;
};

/// Bits a classic CAN data frame occupies on the wire with worst-case bit
/// stuffing: 47 + 8·n bits (base format; 67 + 8·n extended) plus the most stuff
/// bits the stuffed part SOF..CRC can need, ⌊(34 + 8·n − 1)/4⌋ (⌊(54 + 8·n − 1)/4⌋
/// extended); n = data bytes (0 for RTR); the 3-bit interframe space included,
/// error frames not. 8 bytes: 135 bits; SYNC (0 bytes): 55 bits.
constexpr uint32_t can_frame_bits(uint32_t bytes, bool extended = false) {
  const uint32_t n = bytes > 8 ? 8 : bytes;
  return (extended ? 67u : 47u) + 8u * n + ((extended ? 54u : 34u) + 8u * n - 1u) / 4u;
}
constexpr uint32_t can_frame_bits(const CanFrame& f) { return can_frame_bits(f.rtr ? 0u : f.dlc, f.extended); }

inline const char* to_string(CanResult r) {
  switch (r) {
    case CanResult::Ok:
      return "ok";
    case CanResult::Empty:
      return "empty";
    case CanResult::Full:
      return "full";
    case CanResult::BusOff:
      return "bus-off";
    case CanResult::Invalid:
      return "invalid";
    case CanResult::Error:
      return "error";
  }
  return "unknown";
}

inline const char* to_string(CanBusState s) {
  switch (s) {
    case CanBusState::ErrorActive:
      return "error-active";
    case CanBusState::ErrorWarning:
      return "error-warning";
    case CanBusState::ErrorPassive:
      return "error-passive";
    case CanBusState::BusOff:
      return "bus-off";
    case CanBusState::Stopped:
      return "stopped";
  }
  return "unknown";
}

class CanBus {
 public:
  /// Queues a frame for transmission; never blocks.
  virtual CanResult send(const CanFrame& frame) = 0;
  /// Takes the oldest received frame that passes the filters, one of a priority filter first; never blocks.
  virtual CanResult receive(CanFrame* frame) = 0;
  /// State, error counters and receive overruns in one call (one consistent reading).
  virtual CanBusStatus status() const = 0;
  /// Replaces the acceptance filters (count 0: accept everything).
  virtual CanResult set_filters(const CanFilter* filters, size_t count) = 0;
  /// Starts bus-off recovery (128 × 11 recessive bits on real hardware); when Stopped, tries to rejoin
  /// the bus (a Linux port reopens its interface once it is up again).
  virtual CanResult recover() = 0;

 protected:
  ~CanBus() = default;
};

/// A CanBus that passes every call on to another one: the base of decorators
/// (a bus that meters bits, one that records frames, a port of a shared bus).
/// Override what the decorator changes; the rest goes through.
class ForwardingCanBus : public CanBus {
 public:
  explicit ForwardingCanBus(CanBus& inner) : inner_(&inner) {}
  CanResult send(const CanFrame& frame) override { return inner_->send(frame); }
  CanResult receive(CanFrame* frame) override { return inner_->receive(frame); }
  CanBusStatus status() const override { return inner_->status(); }
  CanResult set_filters(const CanFilter* filters, size_t count) override { return inner_->set_filters(filters, count); }
  CanResult recover() override { return inner_->recover(); }

 protected:
  ~ForwardingCanBus() = default;
  CanBus& inner() const { return *inner_; }

 private:
  CanBus* inner_;
};

}  // namespace sixdof::hal
