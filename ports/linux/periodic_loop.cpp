#include "ports/linux/periodic_loop.hpp"

#include "ports/linux/monotonic_clock.hpp"

#include <sched.h>
#include <signal.h>
#include <sys/epoll.h>
#include <sys/mman.h>
#include <sys/signalfd.h>
#include <sys/timerfd.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <initializer_list>

namespace sixdof::linux_port {

PeriodicLoop::~PeriodicLoop() {
  for (int fd : {epoll_, timer_, signals_}) {
    if (fd >= 0) close(fd);
  }
}

bool PeriodicLoop::open(uint32_t period_us, int readable_fd) {
  sigset_t stop;
  sigemptyset(&stop);
  sigaddset(&stop, SIGINT);
  sigaddset(&stop, SIGTERM);
  if (sigprocmask(SIG_BLOCK, &stop, nullptr) != 0) {
    (void)std::snprintf(error_, sizeof error_, "sigprocmask: %s", std::strerror(errno));
    return false;
  }
  signals_ = signalfd(-1, &stop, SFD_NONBLOCK | SFD_CLOEXEC);
  timer_ = timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC);
  epoll_ = epoll_create1(EPOLL_CLOEXEC);
  if (signals_ < 0 || timer_ < 0 || epoll_ < 0) {
    (void)std::snprintf(error_, sizeof error_, "signalfd/timerfd/epoll: %s", std::strerror(errno));
    return false;
  }
  stats_.set_bin_us((5 * period_us + PeriodStats::kBins - 1) / PeriodStats::kBins);  // spans five periods
  itimerspec spec{};
  spec.it_interval.tv_sec = period_us / 1000000u;
  spec.it_interval.tv_nsec = long(period_us % 1000000u) * 1000;
  spec.it_value = spec.it_interval;
  if (timerfd_settime(timer_, 0, &spec, nullptr) != 0) {
    (void)std::snprintf(error_, sizeof error_, "timerfd_settime: %s", std::strerror(errno));
    return false;
  }
  for (int fd : {timer_, signals_}) {
    epoll_event e{};
    e.events = EPOLLIN;
    e.data.fd = fd;
    if (epoll_ctl(epoll_, EPOLL_CTL_ADD, fd, &e) != 0) {
      (void)std::snprintf(error_, sizeof error_, "epoll_ctl: %s", std::strerror(errno));
      return false;
    }
  }
  last_tick_us_ = clock_us(CLOCK_MONOTONIC);
  return watch(readable_fd);
}

bool PeriodicLoop::watch(int readable_fd) {
  if (readable_ >= 0) epoll_ctl(epoll_, EPOLL_CTL_DEL, readable_, nullptr);
  readable_ = readable_fd;
  if (readable_ < 0) return true;
  epoll_event e{};
  e.events = EPOLLIN;
  e.data.fd = readable_;
  if (epoll_ctl(epoll_, EPOLL_CTL_ADD, readable_, &e) != 0) {
    (void)std::snprintf(error_, sizeof error_, "epoll_ctl: %s", std::strerror(errno));
    readable_ = -1;
    return false;
  }
  return true;
}

PeriodicLoop::Event PeriodicLoop::wait() {
  for (;;) {
    epoll_event events[3];
    const int n = epoll_wait(epoll_, events, 3, -1);
    if (n < 0) {
      if (errno == EINTR) continue;
      (void)std::snprintf(error_, sizeof error_, "epoll_wait: %s", std::strerror(errno));
      return Event::Error;
    }
    bool readable = false, tick = false;
    for (int i = 0; i < n; ++i) {
      if (events[i].data.fd == signals_) {
        signalfd_siginfo info{};
        if (read(signals_, &info, sizeof info) == ssize_t(sizeof info)) {
          stop_signal_ = int(info.ssi_signo);
          return Event::Stop;
        }
      } else if (events[i].data.fd == timer_) {
        tick = true;
      } else if (events[i].data.fd == readable_) {
        readable = true;
      }
    }
    if (tick) {  // a period started: it comes first, the frames are polled by the tick's own poll()
      uint64_t expirations = 0;
      if (read(timer_, &expirations, sizeof expirations) == ssize_t(sizeof expirations) && expirations > 0) {
        const uint64_t now = clock_us(CLOCK_MONOTONIC);
        stats_.add(now - last_tick_us_);
        last_tick_us_ = now;
        missed_ = expirations - 1;
        overruns_ += missed_;
        return Event::Tick;
      }
    }
    if (readable) return Event::Readable;
  }
}

bool apply_realtime(int priority, int cpu, char* message, int bytes) {
  int used = 0;
  bool ok = true;
  auto say = [&](const char* what) {
    ok = false;
    if (used < bytes)
      used +=
          std::snprintf(message + used, size_t(bytes - used), "%s%s: %s", used ? "; " : "", what, std::strerror(errno));
  };
  message[0] = '\0';
  sched_param p{};
  p.sched_priority = priority;
  if (sched_setscheduler(0, SCHED_FIFO, &p) != 0) say("SCHED_FIFO not set (needs root or CAP_SYS_NICE)");
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) say("memory not locked (needs root or a higher RLIMIT_MEMLOCK)");
  if (cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    if (sched_setaffinity(0, sizeof set, &set) != 0) say("not pinned to the CPU");
  }
  return ok;
}

}  // namespace sixdof::linux_port
