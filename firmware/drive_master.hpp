// The CiA 402 master for the six leg drives (DESIGN §6, firmware/README.md):
// brings every drive from boot-up through SDO configuration, NMT start and the
// 402 enable sequence to Operation Enabled, then runs cyclic synchronous
// velocity (mode 9; profile velocity, mode 3, when a drive lacks 9). It watches
// heartbeats, TPDOs, EMCY and statuswords and latches the first fault with the
// drive and the reason. Non-blocking: the application feeds it received frames
// (on_frame) and calls poll() and the cycle functions; it never waits.
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/canopen.hpp"
#include "hal/can_bus.hpp"
#include "platform/types.hpp"

namespace sixdof {

struct DriveScaling {
  uint8_t node_id = 1;
  float counts_per_metre = 1e6f;  ///< encoder counts per metre of leg travel
  float offset_m = 0.0f;          ///< leg length at position actual = 0
};

struct DriveMasterConfig {
  DriveScaling drives[kDrives];
  uint16_t heartbeat_ms = 50;            ///< written to each drive's 0x1017; also the master's own period
  uint8_t master_node_id = 0x7F;         ///< the master's heartbeat is COB-ID 0x700 + this
  uint16_t consumer_heartbeat_ms = 150;  ///< written to each drive's 0x1016:01: it stops without the master (3 periods)
  uint32_t heartbeat_timeout_us = 150000;  ///< consumer: three producer periods
  uint32_t sdo_timeout_us = 20000;
  uint8_t sdo_retries = 2;               ///< after the first attempt
  uint32_t boot_timeout_us = 3000000;    ///< from start() until every boot-up
  uint32_t enable_timeout_us = 1000000;  ///< from NMT start until every drive is enabled
  uint8_t tpdo_missing_cycles = 2;       ///< consecutive SYNCs without a TPDO → fault ([drives] tpdo_missing_cycles)
};

enum class MasterState : uint8_t { Idle, WaitBoot, Configuring, Enabling, Operational, Stopping, Stopped, Fault };

enum class MasterFault : uint8_t {
  None,
  BootTimeout,      ///< no boot-up from the drive
  SdoTimeout,       ///< no SDO answer after the retries
  SdoAbort,         ///< the drive refused a configuration write/read (code in detail)
  NotCia402,        ///< 0x1000 is not a CiA 402 device
  NoVelocityMode,   ///< neither csv nor pv supported
  ModeNotAccepted,  ///< 0x6061 does not echo the mode written
  HeartbeatLost,
  TpdoMissing,
  DriveFault,  ///< statusword fault bit or an EMCY (error code in detail)
  EnableTimeout,
  BusOff,
  BusDown,          ///< the controller is not on the bus (CanBusState::Stopped: interface down or gone)
  UnexpectedReset,  ///< a drive sent a boot-up while in use
  DriveDisabled,    ///< in use, a drive left Operation Enabled without a fault (local quick stop, STO, …)
};

const char* to_string(MasterState s);
const char* to_string(MasterFault f);

struct MasterFaultInfo {
  MasterFault fault = MasterFault::None;
  int8_t drive = -1;    ///< leg index 0..5, -1 for the bus
  uint32_t detail = 0;  ///< SDO abort code or EMCY/0x603F error code
};

class DriveMaster {
 public:
  DriveMaster(hal::CanBus& bus, const DriveMasterConfig& config);

  /// Resets communication of every drive and starts the bring-up.
  void start(uint64_t now_us);
  /// Every received frame goes here (frames not for the master are ignored).
  void on_frame(const hal::CanFrame& frame, uint64_t now_us);
  /// The frames on_frame() uses, as exact acceptance filters: each drive's EMCY, TPDO1, TPDO2, SDO
  /// response and heartbeat (kReceiveFilters); writes at most `capacity`, returns how many.
  static constexpr size_t kReceiveFilters = size_t{5} * kDrives;
  size_t receive_filters(hal::CanFilter* out, size_t capacity) const;
  /// Timeouts, SDO steps, heartbeat supervision; call at least once per cycle.
  void poll(uint64_t now_us);
  /// A controlled stop: zero velocity, then disable; state Stopping → Stopped.
  void stop();
  /// An immediate halt ordered by the application (E-stop, a controller fault): from now on every
  /// RPDO carries quick stop and zero velocity, as after a master fault, until reset(). The master
  /// keeps supervising (heartbeats, TPDOs, EMCY) and may still latch a fault of its own.
  void halt() { halted_ = true; }
  bool halted() const { return halted_; }
  /// Clears a latched fault or a halt and brings the drives up again from boot-up.
  void reset(uint64_t now_us);
  /// The bus reported bus-off (or recovered): a fault while it lasts.
  void on_bus_state(hal::CanBusState state, uint64_t now_us);

  // --- the control cycle (Enabling, Operational, Stopping) ---
  /// True when every drive answered the last SYNC with its TPDO1.
  bool feedback_complete() const;
  /// Leg lengths (m) and velocities (m/s) from the last TPDO1.
  float leg_length(int leg) const;
  float leg_velocity(int leg) const;
  /// Sets the velocity set-points sent by the next send_commands() (Operational only).
  void set_leg_velocity(int leg, float v);
  /// RPDO1 to every drive (controlword of the enable sequence and the target velocity), then SYNC.
  /// Also counts missing TPDO1 of the cycle that ends here.
  void send_commands_and_sync(uint64_t now_us);

  MasterState state() const { return state_; }
  const MasterFaultInfo& fault() const { return fault_; }
  canopen::DriveState drive_state(int leg) const { return drives_[leg].state; }
  int8_t drive_mode(int leg) const { return drives_[leg].mode; }
  uint32_t frames_sent() const { return frames_sent_; }
  uint32_t send_failures() const { return send_failures_; }

 private:
  struct SdoStep {
    bool upload;
    uint16_t index;
    uint8_t sub;
    uint8_t size;    ///< bytes for a download
    uint32_t value;  ///< download value
  };
  static constexpr int kMaxSteps = 32;

  struct Drive {
    DriveScaling scaling;
    float metres_per_count = 1e-6f;  ///< 1 / scaling.counts_per_metre, once
    bool booted = false;
    uint8_t nmt_state = 0xFF;
    uint64_t last_heartbeat_us = 0;
    bool heartbeat_supervised = false;
    // configuration by SDO
    SdoStep steps[kMaxSteps]{};
    int step_count = 0, step = 0;
    bool sdo_pending = false;
    uint64_t sdo_deadline_us = 0;
    uint8_t sdo_attempts = 0;
    int8_t mode = 0;
    // cyclic
    uint16_t statusword = 0;
    canopen::DriveState state = canopen::DriveState::Unknown;
    int32_t position_counts = 0, velocity_counts = 0;
    bool tpdo1 = false;
    uint8_t tpdo_misses = 0;
    int32_t target_counts = 0;
    bool fault_reset_pending = false;
    /// The fault reset went out with the last SYNC: the statusword answering that SYNC may still show the
    /// fault (the drive acts on the RPDO at the SYNC it answers). Cleared at the next SYNC.
    bool reset_in_flight = false;
  };

  void latch(MasterFault fault, int drive, uint32_t detail);
  void send(const hal::CanFrame& frame);
  void send_nmt(uint8_t command, uint8_t node);
  void plan_configuration(Drive& d) const;
  void issue_sdo(Drive& d, uint64_t now_us);
  void on_sdo_response(Drive& d, const hal::CanFrame& f, uint64_t now_us);
  bool step_accepts_upload(Drive& d, uint32_t value);
  uint16_t controlword_for(Drive& d);
  int find_drive(uint8_t node) const;

  hal::CanBus& bus_;
  DriveMasterConfig config_;
  Drive drives_[kDrives];
  MasterState state_ = MasterState::Idle;
  MasterFaultInfo fault_;
  uint64_t phase_start_us_ = 0;
  uint64_t last_own_heartbeat_us_ = 0;
  int stop_cycles_ = 0;
  bool sync_sent_ = false;
  bool halted_ = false;
  bool bus_off_ = false;  ///< bus-off or stopped, as last reported by on_bus_state(): nothing gets through
  uint32_t frames_sent_ = 0, send_failures_ = 0;
};

}  // namespace sixdof
