// The App's telemetry (firmware/protocol/sixdof.dbc): Status every
// telemetry_divider-th cycle and at once on a change of state or fault, and
// with it the actual and reference pose; CycleStats once a second, whose bus load
// is the one measured on the App's own bus over that second (every bit it sent
// or received). Status.State
// maps the supervisor: ConfigureDrives and Homing are Configuring, Idle is
// Disarmed or Armed (arming is immediate: Arming is never sent), Running is
// Moving, Streaming or Jogging. No heap, no exceptions.
#pragma once

#include <cstdint>

#include "firmware/drive_master.hpp"
#include "firmware/protocol/protocol.hpp"
#include "firmware/supervisor.hpp"
#include "hal/can_bus.hpp"
#include "platform/types.hpp"

namespace sixdof {

struct CycleStatistics {
  uint32_t cycles = 0;
  uint32_t overruns = 0;    ///< compute time above ts, or a period more than 1.5 ts
  uint32_t period_us = 0;   ///< of the last cycle (time since the previous tick)
  uint32_t compute_us = 0;  ///< of the last cycle, by the clock (0 without one)
  uint32_t max_compute_us = 0;
  uint8_t fk_iterations = 0;      ///< of the last control period
  uint32_t fk_cold_starts = 0;    ///< periods that needed the MPR seed
  uint32_t commands = 0;          ///< command frames received (heartbeats excluded)
  uint32_t rejected = 0;          ///< of them, rejected
  uint32_t telemetry_errors = 0;  ///< frames that could not be encoded or sent
  float bus_load = 0;             ///< measured over the last telemetry window, 0..1
};

/// The port's bus with the bits of every frame this node sends or receives counted.
class MeteredBus final : public hal::ForwardingCanBus {
 public:
  using ForwardingCanBus::ForwardingCanBus;
  hal::CanResult send(const hal::CanFrame& f) override;
  hal::CanResult receive(hal::CanFrame* f) override;
  uint32_t take_bits();  ///< since the last call

 private:
  uint32_t bits_ = 0;
};

/// Status.State and Status.FaultCode of the supervisor (and the master, for a drive fault).
protocol::ControllerState controller_state(const Supervisor& s, bool streaming, bool jogging = false);
protocol::FaultCode fault_code(const Supervisor& s, const DriveMaster& m);

class Telemetry {
 public:
  static constexpr uint64_t kStatsPeriodUs = 1000000;  ///< CycleStats, and the bus load's window
  Telemetry(MeteredBus& bus, uint32_t bitrate, uint8_t divider)
      : bus_(bus), bitrate_(bitrate), divider_(divider > 0 ? divider : 1) {}

  void start(uint64_t now) { window_start_us_ = now; }
  /// Cycle `cycle` publishes the poses (and CycleStats when its second is up).
  bool poses_due(uint32_t cycle) const { return cycle % divider_ == 0; }
  /// End of cycle number `cycle` (0, 1, …): Status is due every divider-th cycle and at once when the state
  /// or the fault changed; the poses every divider-th cycle, and with them CycleStats once a second. The
  /// caller builds each only when it is due (the cycle's budget).
  bool status_due(uint32_t cycle, protocol::ControllerState state, protocol::FaultCode fault) const {
    return poses_due(cycle) || state != sent_state_ || fault != sent_fault_;
  }
  void publish_status(const protocol::Status& status);  ///< its counter is set here
  void publish_poses(uint64_t now, uint32_t cycle, const Vector6<float>& pose, const Vector6<float>& reference,
                     const CycleStatistics& stats);

  float bus_load() const { return bus_load_; }
  uint32_t errors() const { return errors_; }  ///< frames that could not be encoded or sent

 private:
  void put(protocol::Result encoded, const hal::CanFrame& f);

  MeteredBus& bus_;
  uint32_t bitrate_;
  uint8_t divider_;
  uint64_t window_start_us_ = 0;
  uint8_t counter_ = 0;
  protocol::ControllerState sent_state_ = protocol::ControllerState::Boot;
  protocol::FaultCode sent_fault_ = protocol::FaultCode::None;
  float bus_load_ = 0;
  uint32_t errors_ = 0;
};

}  // namespace sixdof
