// hal::CanBus on a Linux SocketCAN interface (vcan0, can0, a USB adapter): a raw
// socket bound to one interface, non-blocking.
//
// - set_filters() becomes the kernel's acceptance filters (CAN_RAW_FILTER), so
//   only the identifiers the firmware asked for reach the process; 11-bit
//   filters match standard data frames only.
// - Error frames are enabled (CAN_RAW_ERR_FILTER) and give the bus state and the
//   error counters (apply_error_frame); SO_RXQ_OVFL gives the kernel's drop
//   count (CanBusStatus::rx_overruns); every frame carries its kernel receive
//   time, converted to the monotonic clock (timestamp_us).
// - receive() reads up to kBatch frames with one recvmmsg() and hands them out
//   one by one; after a short batch it reports Empty once without asking the
//   kernel again (the queue was drained a moment ago), so polling the bus until
//   Empty costs one system call, not one per frame. Under User-Mode Linux a
//   system call costs about 28 µs (measured), ~30 times a native one.
// - send() on a full queue (ENOBUFS, EAGAIN) returns Full. An interface that is
//   down or gone (ENETDOWN, ENODEV, ENXIO) makes the state Stopped and every
//   call Error; recover() rejoins once the interface is up again (a new socket
//   when it was deleted and created again), with the same filters.
// - An optional CandumpLog gets every frame sent and received.
#pragma once

#include <cstddef>
#include <cstdint>

#include <linux/can.h>
#include <sys/socket.h>
#include <sys/time.h>

#include "hal/can_bus.hpp"

namespace sixdof::linux_port {

class CandumpLog;

/// The state and counters an error frame (linux/can/error.h) reports, applied to `status`:
/// bus-off, restarted, controller warning/passive/active, error counters (CAN_ERR_CNT), and a
/// controller receive overflow (counted in rx_overruns). `can_id` includes CAN_ERR_FLAG.
void apply_error_frame(uint32_t can_id, const uint8_t data[8], hal::CanBusStatus* status);

class SocketCanBus final : public hal::CanBus {
 public:
  static constexpr size_t kMaxFilters = 64;
  static constexpr unsigned kBatch = 16;  ///< frames per recvmmsg()

  SocketCanBus() = default;
  ~SocketCanBus();
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  /// Opens a raw socket on `interface`; false with the reason in error().
  bool open(const char* interface);
  void close();
  int fd() const { return fd_; }
  const char* interface() const { return interface_; }
  /// The last failure, in words (the interface and the system's reason).
  const char* error() const { return error_; }
  void set_log(CandumpLog* log) { log_ = log; }

  hal::CanResult send(const hal::CanFrame& frame) override;
  hal::CanResult receive(hal::CanFrame* out) override;
  hal::CanBusStatus status() const override;
  hal::CanResult set_filters(const hal::CanFilter* filters, size_t count) override;
  hal::CanResult recover() override;

  struct Counters {
    uint64_t sent = 0, received = 0, full = 0, error_frames = 0, failures = 0;
  };
  const Counters& counters() const { return counters_; }

 private:
  bool bind_socket();
  bool apply_filters();
  bool next_batch(hal::CanResult* result);
  hal::CanResult fail(int err, const char* what);

  int fd_ = -1;
  int ifindex_ = 0;
  char interface_[16] = {};
  char error_[160] = {};
  bool stopped_ = false;
  hal::CanBusStatus status_;
  uint32_t kernel_drops_ = 0;  ///< SO_RXQ_OVFL of this socket
  uint32_t drops_before_ = 0;  ///< of the sockets before a reopen
  uint32_t controller_overflows_ = 0;
  hal::CanFilter filters_[kMaxFilters] = {};
  size_t filter_count_ = 0;
  CandumpLog* log_ = nullptr;
  Counters counters_;
  static constexpr uint32_t kOffsetFrames = 1024;
  int64_t real_minus_mono_us_ = 0;  ///< CLOCK_REALTIME − CLOCK_MONOTONIC, µs
  uint32_t offset_age_ = 0;         ///< frames since it was read (0: read it now)
  // The receive batch: frames [batch_next_, batch_count_) are still to be handed out.
  struct Slot {
    can_frame frame;
    iovec iov;
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timeval)) + CMSG_SPACE(sizeof(uint32_t))];
  };
  Slot slots_[kBatch] = {};
  mmsghdr messages_[kBatch] = {};
  unsigned batch_count_ = 0, batch_next_ = 0;
  bool drained_ = false;  ///< the last batch was short: the next receive() on an empty batch says Empty
};

/// For the programs without a firmware App (the drive simulator, the client): while the interface is
/// down or gone, recover() at most every 100 ms. True when this call brought it back (the socket may
/// be a new one: watch bus.fd() again).
bool rejoin_if_down(SocketCanBus& bus, uint64_t now_us, uint64_t* last_try_us);

}  // namespace sixdof::linux_port
