// The sim board (ports/sim/sim_board.hpp: the firmware App with an image on the simulated platform and
// a supervising computer on the same bus) with what host tests and demos want on top: every frame on
// the bus, as the supervisor heard it, with the period's time; the pose telemetry as a series; a hook
// after each tick; run_until() with any condition; the usual commands answered.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "firmware/app.hpp"
#include "ports/sim/sim_board.hpp"

namespace sixdof {

/// Six values as a pose or a pose offset (m, rad): the targets the rig's users write.
inline Vector6<double> offset(double x, double y, double z, double roll, double pitch, double yaw) {
  Vector6<double> v;
  v << x, y, z, roll, pitch, yaw;
  return v;
}

class FirmwareRig final : private sim::SimBoard::Listener {
 public:
  explicit FirmwareRig(const AppImage& image);

  /// The image the next launch() starts the App with (change it before launching).
  AppImage& image() { return board_.image(); }
  /// Plant at `pose` (at rest), drives powered on, a new App started with image().
  void launch(const Vector6<double>& pose) { board_.launch(pose, log); }
  /// One control period: the simulated side, App::poll (at now + poll_skew_us) and App::tick, on_cycle,
  /// then the supervisor: its heartbeat while on, and the frames it received.
  void cycle(uint64_t poll_skew_us = 0) { board_.cycle(poll_skew_us); }
  bool run_until(const std::function<bool()>& done, double seconds);
  void run_for(double seconds);
  bool reach(SupervisorState s, double seconds);

  /// A frame from the supervisor (false if its endpoint refused it).
  bool send(const hal::CanFrame& f) { return board_.supervisor().send(f); }
  template <class M>
  bool send(const M& m) {
    return board_.supervisor().send(m);
  }
  /// Sends a frame, runs two periods, and returns the CommandAck that answers it (acked_id 0: none).
  protocol::CommandAck answer(const hal::CanFrame& f) { return board_.answer(f); }
  template <class M>
  protocol::CommandAck answer(const M& m) {
    hal::CanFrame f;
    protocol::encode(m, &f);
    return answer(f);
  }
  protocol::CommandAck mode(protocol::ModeCommandCode c) { return answer(board_.supervisor().mode_frame(c)); }
  struct MoveAcks {
    protocol::CommandAck position, orientation, execute;
  };
  /// Both target halves and MoveExecute with every limit scale at `scale`.
  MoveAcks move(const Vector6<double>& target, uint8_t id, float scale = 1.0f,
                protocol::MotionProfile profile = protocol::MotionProfile::Trapezoid);
  /// An RPDO with a velocity other than 0 was on the bus at or after t_us.
  bool motion_commanded_since(uint64_t t_us) const;

  App& app() { return board_.app(); }
  sim::SimBoard& board() { return board_; }
  sim::SimulatedPlatform& platform() { return board_.platform(); }
  sim::SupervisorNode& supervisor() { return board_.supervisor(); }
  const Vector6<double>& home() const { return board_.geometry().home; }
  uint64_t now() const { return board_.now(); }
  double seconds() const { return double(board_.now()) * 1e-6; }
  uint64_t period_us() const { return board_.period_us(); }

  std::function<void()> on_cycle;  ///< after each tick
  hal::LogSink* log = nullptr;     ///< the next launch()'s App logs here
  /// The pose telemetry the supervisor received (the App's FK estimate and its reference), one row per
  /// telemetry cycle.
  std::vector<sim::TelemetryRow> telemetry;
  /// Every frame on the bus (the App's and the drives'; the supervisor's own excepted), with the time of
  /// the period it went out in.
  struct Heard {
    hal::CanFrame frame;
    uint64_t time_us;
  };
  std::vector<Heard> heard;

 private:
  void on_tick() override {
    if (on_cycle) on_cycle();
  }
  void on_telemetry(const sim::TelemetryRow& row) override { telemetry.push_back(row); }
  void on_frame(const hal::CanFrame& f) override { heard.push_back({f, board_.now()}); }

  sim::SimBoard board_;
};

}  // namespace sixdof
