// The sim board: the firmware App with its image on the simulated platform
// (the in-memory CAN network with the drive bank: plant and six CiA 402
// drives) and a scripted supervising computer on the same bus, stepped
// together one control period per cycle(). Heap-free and portable: the host
// rig (tools/rig: tests, demo, benchmark) is built on it, and so is the
// Cortex-M4 image for QEMU.
#pragma once

#include <cstdint>
#include <optional>

#include "firmware/app.hpp"
#include "ports/sim/simulated_platform.hpp"
#include "ports/sim/supervisor_node.hpp"

namespace sixdof::sim {

/// The simulated platform that matches a firmware configuration: node-ids, scaling, offsets (the plant's
/// measurement noise stays on).
SimulatedPlatformParams simulated_platform_params(const FirmwareConfig& c);

class SimBoard {
 public:
  class Listener : public SupervisorNode::Listener {
   public:
    virtual void on_tick() {}  ///< after App::tick, before the supervisor's side

   protected:
    ~Listener() = default;
  };

  explicit SimBoard(const AppImage& image);
  SimBoard(const SimBoard&) = delete;
  SimBoard& operator=(const SimBoard&) = delete;
  ~SimBoard() = default;

  /// The image the next launch() starts the App with (change it before launching).
  AppImage& image() { return image_; }
  /// Plant at `pose` (at rest), drives powered on, a new App started with image() on the controller's
  /// endpoint; it logs to `log` (optional).
  void launch(const Vector6<double>& pose, hal::LogSink* log = nullptr);

  /// One control period: begin_cycle(), run_app(poll_skew_us), end_cycle().
  void cycle(uint64_t poll_skew_us = 0);
  /// The time moves one period on; the network and the drives (and at the SYNC the plant) follow.
  void begin_cycle();
  /// App::poll (at now + poll_skew_us) and App::tick: the firmware's share of the period.
  void run_app(uint64_t poll_skew_us = 0);
  /// The listener's on_tick, then the supervising computer: its heartbeat and what it received.
  void end_cycle();

  /// Sends a frame from the supervisor, runs two periods, and returns the CommandAck that answers it
  /// (acked_id 0: none).
  protocol::CommandAck answer(const hal::CanFrame& f);

  bool launched() const { return app_.has_value(); }
  App& app() { return *app_; }
  const App& app() const { return *app_; }
  SimulatedPlatform& platform() { return platform_; }
  SupervisorNode& supervisor() { return node_; }
  const Geometry<double>& geometry() const { return geometry_; }
  uint64_t now() const { return t_; }
  uint64_t period_us() const { return period_us_; }
  void set_listener(Listener* l) {
    listener_ = l;
    node_.listener = l;
  }
  /// Counts, with `counter` (a free-running up-count: on the target the instruction count), what the App's
  /// calls into the simulated CAN bus cost: the in-memory network delivering to every drive stands in for
  /// a controller's mailbox write, so a measurement of the firmware's cycle takes it out. nullptr: off.
  void measure_bus(uint32_t (*counter)()) { bus_.counter = counter; }
  /// The counts spent in the App's bus calls since launch (with measure_bus).
  uint32_t bus_counts() const { return bus_.counts; }

 private:
  AppImage image_;
  Geometry<double> geometry_;
  SimulatedPlatform platform_;
  SupervisorNode node_;
  /// The App's bus: the controller's endpoint, with the cost of each call counted when measured.
  class MeteredEndpoint final : public hal::ForwardingCanBus {
    template <class F>
    auto timed(F call) const {
      if (counter == nullptr) return call();
      const uint32_t a = counter();
      const auto r = call();
      counts += counter() - a;
      return r;
    }

   public:
    using ForwardingCanBus::ForwardingCanBus;
    hal::CanResult send(const hal::CanFrame& f) override { return timed([&] { return inner().send(f); }); }
    hal::CanResult receive(hal::CanFrame* f) override { return timed([&] { return inner().receive(f); }); }
    hal::CanBusStatus status() const override { return timed([&] { return inner().status(); }); }
    uint32_t (*counter)() = nullptr;
    mutable uint32_t counts = 0;
  };
  MeteredEndpoint bus_{platform_.controller_bus()};
  std::optional<App> app_;  ///< constructed in place by launch(): no heap
  Listener* listener_ = nullptr;
  uint64_t t_ = 0, period_us_ = 0;
};

}  // namespace sixdof::sim
