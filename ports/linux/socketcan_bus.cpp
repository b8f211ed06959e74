#include "ports/linux/socketcan_bus.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>

#include "ports/linux/candump_log.hpp"
#include "ports/linux/monotonic_clock.hpp"

namespace sixdof::linux_port {

using hal::CanBusState;
using hal::CanResult;

namespace {

bool link_gone(int err) { return err == ENETDOWN || err == ENODEV || err == ENXIO || err == ENETUNREACH; }

}  // namespace

void apply_error_frame(uint32_t can_id, const uint8_t data[8], hal::CanBusStatus* s) {
  if (can_id & CAN_ERR_CNT) {
    s->tx_errors = data[6];
    s->rx_errors = data[7];
  }
  if (can_id & CAN_ERR_CRTL) {
    const uint8_t c = data[1];
    if (c & CAN_ERR_CRTL_RX_OVERFLOW) ++s->rx_overruns;
    if (c & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) {
      s->state = CanBusState::ErrorPassive;
    } else if (c & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) {
      s->state = CanBusState::ErrorWarning;
    } else if (c & CAN_ERR_CRTL_ACTIVE) {
      s->state = CanBusState::ErrorActive;
    }
  }
  if (can_id & CAN_ERR_RESTARTED) {
    s->state = CanBusState::ErrorActive;
    s->tx_errors = s->rx_errors = 0;
  }
  if (can_id & CAN_ERR_BUSOFF) s->state = CanBusState::BusOff;
}

SocketCanBus::~SocketCanBus() { close(); }

void SocketCanBus::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  batch_count_ = batch_next_ = 0;
  drained_ = false;
}

bool SocketCanBus::open(const char* interface) {
  close();
  if (std::strlen(interface) >= IFNAMSIZ) {
    (void)std::snprintf(error_, sizeof error_, "%s: interface name too long", interface);
    return false;
  }
  std::strncpy(interface_, interface, sizeof interface_ - 1);
  status_ = hal::CanBusStatus{};
  stopped_ = false;
  return bind_socket();
}

bool SocketCanBus::bind_socket() {
  close();
  const int sock = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (sock < 0) {
    (void)std::snprintf(error_, sizeof error_, "%s: no CAN sockets on this kernel (%s)", interface_,
                        std::strerror(errno));
    return false;
  }
  const int index = int(if_nametoindex(interface_));
  if (index == 0) {
    (void)std::snprintf(error_, sizeof error_, "%s: no such interface", interface_);
    ::close(sock);
    return false;
  }
  const can_err_mask_t errors = CAN_ERR_MASK;
  const int on = 1;
  if (setsockopt(sock, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &errors, sizeof errors) != 0 ||
      setsockopt(sock, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on) != 0 ||
      setsockopt(sock, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof on) != 0) {
    (void)std::snprintf(error_, sizeof error_, "%s: socket options: %s", interface_, std::strerror(errno));
    ::close(sock);
    return false;
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = index;
  if (bind(sock, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    (void)std::snprintf(error_, sizeof error_, "%s: bind: %s", interface_, std::strerror(errno));
    ::close(sock);
    return false;
  }
  fd_ = sock;
  ifindex_ = index;
  drops_before_ += kernel_drops_;
  kernel_drops_ = 0;
  return apply_filters();
}

bool SocketCanBus::apply_filters() {
  can_filter k[kMaxFilters];
  size_t n = filter_count_;
  for (size_t i = 0; i < n; ++i) {
    const hal::CanFilter& f = filters_[i];
    const bool standard = f.id <= CAN_SFF_MASK && f.mask <= CAN_SFF_MASK;
    // A standard filter passes standard data frames only; an extended one extended data frames.
    k[i].can_id = standard ? f.id : (f.id & CAN_EFF_MASK) | CAN_EFF_FLAG;
    k[i].can_mask = (f.mask & CAN_EFF_MASK) | CAN_EFF_FLAG | CAN_RTR_FLAG;
  }
  if (n == 0) {  // everything
    k[0].can_id = 0;
    k[0].can_mask = 0;
    n = 1;
  }
  if (setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, k, socklen_t(n * sizeof k[0])) != 0) {
    (void)std::snprintf(error_, sizeof error_, "%s: filters: %s", interface_, std::strerror(errno));
    return false;
  }
  return true;
}

CanResult SocketCanBus::fail(int err, const char* what) {
  ++counters_.failures;
  if (link_gone(err)) stopped_ = true;
  (void)std::snprintf(error_, sizeof error_, "%s: %s: %s", interface_, what, std::strerror(err));
  return CanResult::Error;
}

CanResult SocketCanBus::send(const hal::CanFrame& f) {
  if (f.dlc > 8 || f.id > (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK)) return CanResult::Invalid;
  if (fd_ < 0 || stopped_) return CanResult::Error;
  if (status_.state == CanBusState::BusOff) return CanResult::BusOff;
  can_frame k{};
  k.can_id = f.id | (f.extended ? CAN_EFF_FLAG : 0u) | (f.rtr ? CAN_RTR_FLAG : 0u);
  k.len = f.dlc;
  std::memcpy(k.data, f.data, 8);
  const ssize_t n = ::write(fd_, &k, sizeof k);
  if (n != ssize_t(sizeof k)) {
    const int err = n < 0 ? errno : EIO;
    if (err == ENOBUFS || err == EAGAIN) {
      ++counters_.full;
      return CanResult::Full;
    }
    return fail(err, "send");
  }
  ++counters_.sent;
  if (log_ != nullptr) log_->write(f, clock_us(CLOCK_REALTIME));
  return CanResult::Ok;
}

// Fills the batch from the kernel; false with *result (Empty or Error) when there is nothing.
bool SocketCanBus::next_batch(CanResult* result) {
  batch_count_ = batch_next_ = 0;
  if (drained_) {
    drained_ = false;
    *result = CanResult::Empty;
    return false;
  }
  for (unsigned i = 0; i < kBatch; ++i) {
    Slot& s = slots_[i];
    s.iov = iovec{&s.frame, sizeof s.frame};
    msghdr& m = messages_[i].msg_hdr;
    m = msghdr{};
    m.msg_iov = &s.iov;
    m.msg_iovlen = 1;
    m.msg_control = s.control;
    m.msg_controllen = sizeof s.control;
  }
  for (;;) {
    const int n = recvmmsg(fd_, messages_, kBatch, MSG_DONTWAIT, nullptr);
    if (n > 0) {
      batch_count_ = unsigned(n);
      drained_ = batch_count_ < kBatch;
      return true;
    }
    if (n < 0 && errno == EINTR) continue;
    *result = n == 0 || errno == EAGAIN || errno == EWOULDBLOCK ? CanResult::Empty : fail(errno, "receive");
    return false;
  }
}

CanResult SocketCanBus::receive(hal::CanFrame* out) {
  if (fd_ < 0 || stopped_) return CanResult::Error;
  for (;;) {
    if (batch_next_ == batch_count_) {
      CanResult r = CanResult::Empty;
      if (!next_batch(&r)) return r;
    }
    const unsigned i = batch_next_++;
    const can_frame& k = slots_[i].frame;
    msghdr& msg = messages_[i].msg_hdr;
    if (messages_[i].msg_len != sizeof k) continue;  // not a classic CAN frame (CAN FD is not used)
    uint64_t unix_us = 0;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level != SOL_SOCKET) continue;
      if (c->cmsg_type == SO_TIMESTAMP) {
        timeval tv{};
        std::memcpy(&tv, CMSG_DATA(c), sizeof tv);
        unix_us = uint64_t(tv.tv_sec) * 1000000u + uint64_t(tv.tv_usec);
      } else if (c->cmsg_type == SO_RXQ_OVFL) {
        std::memcpy(&kernel_drops_, CMSG_DATA(c), sizeof kernel_drops_);
      }
    }
    if (k.can_id & CAN_ERR_FLAG) {
      ++counters_.error_frames;
      const uint32_t before = status_.rx_overruns;
      apply_error_frame(k.can_id, k.data, &status_);
      controller_overflows_ += status_.rx_overruns - before;
      continue;
    }
    hal::CanFrame f;
    f.extended = (k.can_id & CAN_EFF_FLAG) != 0;
    f.rtr = (k.can_id & CAN_RTR_FLAG) != 0;
    f.id = k.can_id & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
    f.dlc = k.len > 8 ? 8 : k.len;
    std::memcpy(f.data, k.data, 8);
    // The kernel's receive time (the realtime clock) on the monotonic clock (the firmware's). The offset
    // between the two clocks is read again every kOffsetFrames frames (clock_gettime is a system call
    // where there is no vDSO, as under User-Mode Linux).
    if (offset_age_ == 0) real_minus_mono_us_ = int64_t(clock_us(CLOCK_REALTIME)) - int64_t(clock_us(CLOCK_MONOTONIC));
    offset_age_ = (offset_age_ + 1) % kOffsetFrames;
    if (unix_us == 0) unix_us = uint64_t(int64_t(clock_us(CLOCK_MONOTONIC)) + real_minus_mono_us_);
    f.timestamp_us = uint64_t(int64_t(unix_us) - real_minus_mono_us_);
    ++counters_.received;
    if (log_ != nullptr) log_->write(f, unix_us);
    *out = f;
    return CanResult::Ok;
  }
}

hal::CanBusStatus SocketCanBus::status() const {
  hal::CanBusStatus s = status_;
  if (stopped_ || fd_ < 0) s.state = CanBusState::Stopped;
  s.rx_overruns = drops_before_ + kernel_drops_ + controller_overflows_;
  return s;
}

CanResult SocketCanBus::set_filters(const hal::CanFilter* filters, size_t count) {
  if (count > kMaxFilters || (count > 0 && filters == nullptr)) return CanResult::Invalid;
  for (size_t i = 0; i < count; ++i) filters_[i] = filters[i];
  filter_count_ = count;
  if (fd_ < 0) return CanResult::Error;
  return apply_filters() ? CanResult::Ok : CanResult::Error;
}

CanResult SocketCanBus::recover() {
  if (!stopped_ && fd_ >= 0) {
    // Bus-off: a real controller restarts by itself when the interface has `restart-ms` set (the README
    // says how); the state follows its CAN_ERR_RESTARTED frame.
    return CanResult::Ok;
  }
  const int index = int(if_nametoindex(interface_));
  if (index == 0) return fail(ENODEV, "rejoin");
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, interface_, sizeof interface_ < IFNAMSIZ ? sizeof interface_ : IFNAMSIZ);
  if (fd_ >= 0 && ioctl(fd_, SIOCGIFFLAGS, &ifr) == 0 && !(ifr.ifr_flags & IFF_UP)) return fail(ENETDOWN, "rejoin");
  if (fd_ < 0 || index != ifindex_) {  // deleted and created again: a new socket
    if (!bind_socket()) return CanResult::Error;
  }
  // Anything queued while the link was down is stale.
  batch_count_ = batch_next_ = 0;
  drained_ = false;
  can_frame k{};
  while (recv(fd_, &k, sizeof k, MSG_DONTWAIT) > 0) {
  }
  stopped_ = false;
  status_.state = CanBusState::ErrorActive;
  return CanResult::Ok;
}

bool rejoin_if_down(SocketCanBus& bus, uint64_t now_us, uint64_t* last_try_us) {
  if (bus.status().state != CanBusState::Stopped || now_us - *last_try_us < 100000) return false;
  *last_try_us = now_us;
  return bus.recover() == CanResult::Ok;
}

}  // namespace sixdof::linux_port
