// The simulated platform's hardware on one CAN interface: the Plant (the
// platform and its six legs) and the six CiA 402 drives that move them
// (node-ids first_node_id .. first_node_id + 5; drive i moves leg i), on any
// hal::CanBus — an endpoint of the in-memory network (SimulatedPlatform), or a
// SocketCAN interface in a process of its own (sixdof-drivesim). Portable: no
// heap, no exceptions.
//
// Frames: each drive keeps its own acceptance filters (CiA 301: NMT, SYNC, its
// SDO, its RPDO, the heartbeat it consumes); the bank puts their union on the
// bus and hands every received frame, in arrival order, to each drive whose
// filters pass it, after bringing that drive's timers to the frame's receive
// time. A drive sends on the bus directly; the drives of one bank do not hear
// each other (none of them listens to what another sends).
//
// Time and the control period: the caller calls step(now_us) often (at least
// once per SYNC; every SYNC, ideally right after sending it). The plant
// advances only at a SYNC: when the first drive sees a SYNC, the plant is
// advanced by the time since the previous SYNC with the velocity commands the
// drives gave at that previous SYNC, then measured once; all drives report
// that measurement. So the control period is whatever the master's SYNC rate
// is. Gaps longer than 60 s between SYNCs are advanced by 60 s only.
//
// Timing of a command: an RPDO received after SYNC k is applied by the drive at
// SYNC k+1 and moves the leg from SYNC k+1 to k+2, which is the plant's
// transport delay of one cycle; so the plant here should run with
// transport_delay_cycles = 0 (default_drive_bank_params() does so) or the delay
// counts twice.
#pragma once

#include <cstdint>

#include "hal/can_bus.hpp"
#include "platform/geometry.hpp"
#include "ports/sim/cia402_drive.hpp"
#include "ports/sim/plant.hpp"

namespace sixdof::sim {

/// Longest SYNC gap the plant is advanced by, s.
constexpr double kMaxSyncGap = 60.0;
/// Acceptance filters one drive sets (update_filters()), and so the bank's union at most.
constexpr size_t kDriveFilters = 5;

struct DriveBankParams {
  PlantParams plant{};      ///< transport_delay_cycles should be 0 (see above)
  Cia402DriveConfig drive;  ///< for all six; node_id and position_offset_m are set per leg
  double position_offset_m[kDrives] = {};
  uint8_t first_node_id = 1;  ///< drives get first_node_id .. first_node_id + 5
};

/// Plant defaults with transport_delay_cycles = 0, 1 µm counts, offsets 0, node-ids 1–6.
DriveBankParams default_drive_bank_params();

/// The six legs of one Plant as DriveAxis objects: the first sync() at a new
/// time advances the plant and measures it; later ones at the same time reuse
/// that measurement.
class PlantLegs {
 public:
  void attach(Plant* plant);
  DriveAxis& leg(int i) { return legs_[i]; }
  uint64_t last_sync_us() const { return last_us_; }
  const Vector6<double>& commands() const { return command_; }

 private:
  class Leg final : public DriveAxis {
   public:
    Sample sync(uint64_t time_us) override;
    void command(double velocity_mps) override;
    PlantLegs* owner = nullptr;
    int index = 0;
  };
  void sync(uint64_t time_us);

  Plant* plant_ = nullptr;
  Leg legs_[kDrives];
  LegMeasurement measured_{Vector6<double>::Zero(), Vector6<double>::Zero()};
  Vector6<double> command_ = Vector6<double>::Zero();
  uint64_t last_us_ = 0;
  bool started_ = false;
};

class DriveBank {
 public:
  explicit DriveBank(hal::CanBus& bus, const DriveBankParams& params = default_drive_bank_params());
  DriveBank(const DriveBank&) = delete;  // the drives' ports point back at the bank
  DriveBank& operator=(const DriveBank&) = delete;
  ~DriveBank() = default;

  /// Plant at `pose` (at rest), drives powered on at now_us (boot-up after their boot delay).
  ResetStatus reset(const Geometry<double>& geometry, const Vector6<double>& pose, uint64_t now_us);
  /// Every frame received so far to the drives that accept it, then every drive's timers to now_us.
  void step(uint64_t now_us);

  Plant& plant() { return plant_; }
  const Plant& plant() const { return plant_; }
  Cia402Drive& drive(int i) { return drives_[i]; }  ///< i = 0..5 (node first_node_id + i)
  const DriveBankParams& params() const { return params_; }

 private:
  /// A drive's view of the shared bus: sends go straight through; its filters are kept here and
  /// joined into the bus's; it receives nothing itself (the bank hands it its frames).
  class Port final : public hal::ForwardingCanBus {
   public:
    Port(hal::CanBus& bus, DriveBank& bank) : ForwardingCanBus(bus), bank_(bank) {}
    hal::CanResult receive(hal::CanFrame*) override { return hal::CanResult::Empty; }
    hal::CanResult set_filters(const hal::CanFilter* filters, size_t count) override;
    bool accepts(const hal::CanFrame& f) const;

   private:
    friend class DriveBank;  // joins the filters
    DriveBank& bank_;
    hal::CanFilter filters_[kDriveFilters] = {};
    size_t count_ = 0;
    bool all_ = true;  ///< no filters: everything
  };
  void update_filters();

  hal::CanBus& bus_;
  DriveBankParams params_;
  Plant plant_;
  PlantLegs legs_;
  Port ports_[kDrives];
  Cia402Drive drives_[kDrives];
};

}  // namespace sixdof::sim
