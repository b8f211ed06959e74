// A CAN bus decorator for tests and demos: forwards everything to the real bus and
// records each frame sent successfully, with the time and a tag the test
// chooses (for example the master's or the supervisor's state at that moment).
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "hal/can_bus.hpp"

namespace sixdof {

class RecordingBus final : public hal::CanBus {
 public:
  struct Sent {
    hal::CanFrame frame;
    int tag;
    uint64_t time_us;
  };
  explicit RecordingBus(hal::CanBus& inner) : inner_(inner) {}
  hal::CanResult send(const hal::CanFrame& f) override {
    const hal::CanResult r = inner_.send(f);
    if (r == hal::CanResult::Ok && now != nullptr) sent.push_back({f, tag ? tag() : 0, *now});
    return r;
  }
  hal::CanResult receive(hal::CanFrame* f) override { return inner_.receive(f); }
  hal::CanBusState state() const override { return inner_.state(); }
  hal::CanErrorCounters error_counters() const override { return inner_.error_counters(); }
  hal::CanResult set_filters(const hal::CanFilter* f, size_t n) override { return inner_.set_filters(f, n); }
  hal::CanResult recover() override { return inner_.recover(); }

  const uint64_t* now = nullptr;  ///< recording starts when this is set
  std::function<int()> tag;
  std::vector<Sent> sent;

 private:
  hal::CanBus& inner_;
};

}  // namespace sixdof
