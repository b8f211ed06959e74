// The firmware App with an image on the simulated platform (ports/sim: plant, six CiA 402 drives),
// and a supervising computer on the same simulated CAN bus that speaks the protocol of
// firmware/protocol/sixdof.dbc — stepped together, one control period per cycle(). What the
// integration tests (tests/integration/test_app.cpp), the demo and the cycle benchmark drive.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "firmware/app.hpp"
#include "ports/sim/simulated_platform.hpp"
#include "tools/common/recording_bus.hpp"

namespace sixdof {

/// The simulated platform that matches a firmware configuration: node-ids, scaling, offsets
/// (the plant's measurement noise stays on).
inline sim::SimulatedPlatformParams simulated_platform_params(const FirmwareConfig& c) {
  sim::SimulatedPlatformParams p = sim::default_platform_params();
  p.first_node_id = c.node_id[0];
  p.drive.counts_per_metre = c.counts_per_metre[0];
  for (int i = 0; i < sim::kDrives; ++i) p.position_offset_m[i] = c.offset_m[i];
  return p;
}

class FirmwareRig {
 public:
  static constexpr uint64_t kHeartbeatPeriodUs = 50000;  ///< the supervisor's heartbeat

  explicit FirmwareRig(const AppImage& image);

  /// The image the next launch() starts the App with (change it before launching).
  AppImage& image() { return image_; }
  /// Plant at `pose` (at rest), drives powered on, a new App started with image().
  void launch(const Vector6<double>& pose);
  /// One control period: the simulated side, App::poll (at now + poll_skew_us) and App::tick, on_cycle,
  /// then the supervisor: its heartbeat while `heartbeat`, and the frames it received.
  void cycle(uint64_t poll_skew_us = 0);
  bool run_until(const std::function<bool()>& done, double seconds);
  void run_for(double seconds);
  bool reach(SupervisorState s, double seconds);

  /// A frame from the supervisor (false if its endpoint refused it).
  bool send(const hal::CanFrame& f);
  template <class M>
  bool send(const M& m) {
    hal::CanFrame f;
    return protocol::encode(m, &f) == protocol::Result::Ok && send(f);
  }
  /// Sends a frame, runs two periods, and returns the CommandAck that answers it (acked_id 0: none).
  protocol::CommandAck answer(const hal::CanFrame& f);
  template <class M>
  protocol::CommandAck answer(const M& m) {
    hal::CanFrame f;
    protocol::encode(m, &f);
    return answer(f);
  }
  protocol::CommandAck mode(protocol::ModeCommandCode c);
  struct MoveAcks {
    protocol::CommandAck position, orientation, execute;
  };
  /// Both target halves and MoveExecute with every limit scale at `scale`.
  MoveAcks move(const Vector6<double>& target, uint8_t id, float scale = 1.0f);
  /// An RPDO with a velocity other than 0 was sent at or after t_us.
  bool motion_commanded_since(uint64_t t_us) const;

  App& app() { return *app_; }
  sim::SimulatedPlatform& platform() { return platform_; }
  sim::SimCanEndpoint& supervisor() { return *supervisor_; }
  const RecordingBus& bus() const { return bus_; }
  const Vector6<double>& home() const { return geometry_.home; }
  const Geometry<double>& geometry() const { return geometry_; }
  uint64_t now() const { return t_; }
  double seconds() const { return double(t_) * 1e-6; }
  uint64_t period_us() const { return period_us_; }

  bool heartbeat = true;
  uint64_t last_heartbeat_us = 0;
  std::function<void()> on_cycle;  ///< after each tick
  /// What the supervisor received: every CommandAck and Status, and the pose telemetry (the App's FK
  /// estimate and its reference), one row per telemetry cycle.
  std::vector<protocol::CommandAck> acks;
  std::vector<protocol::Status> statuses;
  struct Telemetry {
    double t;
    double ref[6], act[6];
  };
  std::vector<Telemetry> telemetry;

 private:
  void on_frame(const hal::CanFrame& f);

  AppImage image_;
  Geometry<double> geometry_;
  sim::SimulatedPlatform platform_;
  RecordingBus bus_;
  sim::SimCanEndpoint* supervisor_ = nullptr;
  std::unique_ptr<App> app_;
  uint64_t t_ = 0, period_us_ = 0;
  uint8_t counter_ = 0;
  Telemetry row_{};
};

}  // namespace sixdof
