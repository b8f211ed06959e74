// The simulated hardware on the in-memory CAN network: a SimCanNetwork with the
// controller's endpoint (controller_bus(), for the App or a DriveMaster) and
// the DriveBank's (plant, legs, six CiA 402 drives; drive_bank.hpp). step()
// moves the network's time and lets the bank handle what reached it. Portable:
// no heap, no exceptions.
#pragma once

#include <cstdint>

#include "platform/geometry.hpp"
#include "ports/sim/can_network.hpp"
#include "ports/sim/drive_bank.hpp"

namespace sixdof::sim {

struct SimulatedPlatformParams : DriveBankParams {
  SimCanConfig can;
};

/// Plant defaults with transport_delay_cycles = 0, 1 Mbit/s fault-free bus, 1 µm counts, offsets 0.
SimulatedPlatformParams default_platform_params();

class SimulatedPlatform {
 public:
  explicit SimulatedPlatform(const SimulatedPlatformParams& params = default_platform_params());
  SimulatedPlatform(const SimulatedPlatform&) = delete;
  SimulatedPlatform& operator=(const SimulatedPlatform&) = delete;
  ~SimulatedPlatform() = default;

  /// Plant at `pose` (at rest), network time now_us, drives powered on at now_us.
  ResetStatus reset(const Geometry<double>& geometry, const Vector6<double>& pose, uint64_t now_us);
  /// Advances the network, the drives and (at SYNCs) the plant to now_us.
  void step(uint64_t now_us);

  /// The controller's endpoint (accepts every frame).
  hal::CanBus& controller_bus() { return *controller_; }
  SimCanEndpoint& controller_endpoint() { return *controller_; }
  /// The drive bank's endpoint (its filters: the union of the six drives').
  SimCanEndpoint& bank_endpoint() { return *bank_ep_; }
  SimCanNetwork& network() { return network_; }
  DriveBank& bank() { return bank_; }
  Plant& plant() { return bank_.plant(); }
  Cia402Drive& drive(int i) { return bank_.drive(i); }  ///< i = 0..5 (node first_node_id + i)

 private:
  SimCanNetwork network_;
  SimCanEndpoint* controller_;
  SimCanEndpoint* bank_ep_;
  DriveBank bank_;
};

}  // namespace sixdof::sim
