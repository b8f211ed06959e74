#include "firmware/drive_master.hpp"

#include <cmath>
#include <initializer_list>

#include "platform/round_to_int.hpp"

namespace sixdof {

using namespace canopen;

const char* to_string(MasterState s) {
  switch (s) {
    case MasterState::Idle:
      return "idle";
    case MasterState::WaitBoot:
      return "wait_boot";
    case MasterState::Configuring:
      return "configuring";
    case MasterState::Enabling:
      return "enabling";
    case MasterState::Operational:
      return "operational";
    case MasterState::Stopping:
      return "stopping";
    case MasterState::Stopped:
      return "stopped";
    case MasterState::Fault:
      return "fault";
  }
  return "unknown";
}

const char* to_string(MasterFault f) {
  switch (f) {
    case MasterFault::None:
      return "none";
    case MasterFault::BootTimeout:
      return "boot_timeout";
    case MasterFault::SdoTimeout:
      return "sdo_timeout";
    case MasterFault::SdoAbort:
      return "sdo_abort";
    case MasterFault::NotCia402:
      return "not_cia402";
    case MasterFault::NoVelocityMode:
      return "no_velocity_mode";
    case MasterFault::ModeNotAccepted:
      return "mode_not_accepted";
    case MasterFault::HeartbeatLost:
      return "heartbeat_lost";
    case MasterFault::TpdoMissing:
      return "tpdo_missing";
    case MasterFault::DriveFault:
      return "drive_fault";
    case MasterFault::EnableTimeout:
      return "enable_timeout";
    case MasterFault::BusOff:
      return "bus_off";
    case MasterFault::BusDown:
      return "bus_down";
    case MasterFault::UnexpectedReset:
      return "unexpected_reset";
    case MasterFault::DriveDisabled:
      return "drive_disabled";
  }
  return "unknown";
}

DriveMaster::DriveMaster(hal::CanBus& bus, const DriveMasterConfig& config) : bus_(bus), config_(config) {
  for (int i = 0; i < kDrives; ++i) {
    drives_[i].scaling = config.drives[i];
    drives_[i].metres_per_count = 1.0f / config.drives[i].counts_per_metre;
  }
}

void DriveMaster::send(const hal::CanFrame& frame) {
  if (bus_.send(frame) == hal::CanResult::Ok) {
    ++frames_sent_;
  } else {
    ++send_failures_;
  }
}

void DriveMaster::send_nmt(uint8_t command, uint8_t node) {
  hal::CanFrame f;
  f.id = kNmt;
  f.dlc = 2;
  f.data[0] = command;
  f.data[1] = node;
  send(f);
}

void DriveMaster::latch(MasterFault fault, int drive, uint32_t detail) {
  if (fault_.fault != MasterFault::None) return;  // the first fault is the one that counts
  fault_ = MasterFaultInfo{fault, int8_t(drive), detail};
  state_ = MasterState::Fault;
}

int DriveMaster::find_drive(uint8_t node) const {
  for (int i = 0; i < kDrives; ++i) {
    if (drives_[i].scaling.node_id == node) return i;
  }
  return -1;
}

void DriveMaster::start(uint64_t now_us) {
  for (Drive& d : drives_) {
    const DriveScaling s = d.scaling;
    const float m = d.metres_per_count;
    d = Drive();
    d.scaling = s;
    d.metres_per_count = m;
  }
  fault_ = MasterFaultInfo();
  halted_ = false;
  state_ = MasterState::WaitBoot;
  phase_start_us_ = now_us;
  sync_sent_ = false;
  send_nmt(kNmtResetCommunication, 0);  // every drive answers with a boot-up
}

void DriveMaster::reset(uint64_t now_us) {
  if (halted_ || state_ == MasterState::Fault || state_ == MasterState::Stopped || state_ == MasterState::Idle)
    start(now_us);
}

void DriveMaster::stop() {
  if (state_ == MasterState::Operational || state_ == MasterState::Enabling) {
    state_ = MasterState::Stopping;
    stop_cycles_ = 0;
  }
}

void DriveMaster::on_bus_state(hal::CanBusState state, uint64_t) {
  bus_off_ = state == hal::CanBusState::BusOff || state == hal::CanBusState::Stopped;
  if (bus_off_ && state_ != MasterState::Idle)
    latch(state == hal::CanBusState::BusOff ? MasterFault::BusOff : MasterFault::BusDown, -1, 0);
}

void DriveMaster::plan_configuration(Drive& d) const {
  const uint32_t id = d.scaling.node_id;
  int n = 0;
  auto up = [&](uint16_t index, uint8_t sub) { d.steps[n++] = SdoStep{true, index, sub, 0, 0}; };
  auto down = [&](uint16_t index, uint8_t sub, uint8_t size, uint32_t value) {
    d.steps[n++] = SdoStep{false, index, sub, size, value};
  };
  up(kDeviceType, 0);
  up(kSupportedModes, 0);
  down(kModesOfOperation, 0, 1, 0);  // the mode is filled in once 0x6502 is known
  // A PDO is remapped while disabled: COB-ID invalid, count 0, entries, count, type, [event timer], COB-ID valid.
  auto remap = [&](uint16_t communication, uint16_t map, uint32_t cob_id, std::initializer_list<uint32_t> entries,
                   uint8_t transmission_type, uint16_t event_timer_ms) {
    down(communication, 1, 4, cob_id | kCobIdDisabled);
    down(map, 0, 1, 0);
    uint8_t sub = 0;
    for (uint32_t entry : entries) down(map, ++sub, 4, entry);
    down(map, 0, 1, sub);
    down(communication, 2, 1, transmission_type);
    if (event_timer_ms != 0) down(communication, 5, 2, event_timer_ms);
    down(communication, 1, 4, cob_id);
  };
  // RPDO1: controlword + target velocity, applied at SYNC.
  remap(kRpdo1Communication, kRpdo1Mapping, kRpdo1Base + id,
        {mapping(kControlword, 0, 16), mapping(kTargetVelocity, 0, 32)}, 1, 0);
  // TPDO1: position + velocity actual on every SYNC; TPDO2: the statusword when it changes.
  remap(kTpdo1Communication, kTpdo1Mapping, kTpdo1Base + id,
        {mapping(kPositionActual, 0, 32), mapping(kVelocityActual, 0, 32)}, 1, 0);
  remap(kTpdo2Communication, kTpdo2Mapping, kTpdo2Base + id, {mapping(kStatusword, 0, 16)}, 255,
        kStatuswordEventTimerMs);
  down(kProducerHeartbeat, 0, 2, config_.heartbeat_ms);
  // The drive watches the master's heartbeat and stops by itself when it ends
  // (a master that went bus-off or died cannot command the stop).
  down(kConsumerHeartbeat, 1, 4, uint32_t(config_.master_node_id) << 16 | config_.consumer_heartbeat_ms);
  up(kModesDisplay, 0);
  d.step_count = n;
  d.step = 0;
}

void DriveMaster::issue_sdo(Drive& d, uint64_t now_us) {
  const SdoStep& s = d.steps[d.step];
  send(sdo_request(d.scaling.node_id, s.upload, s.index, s.sub, s.size, s.value));
  d.sdo_pending = true;
  d.sdo_deadline_us = now_us + config_.sdo_timeout_us;
  ++d.sdo_attempts;
}

bool DriveMaster::step_accepts_upload(Drive& d, uint32_t value) {
  const int leg = int(&d - drives_);
  const SdoStep& s = d.steps[d.step];
  if (s.index == kDeviceType && (value & 0xFFFF) != kCia402Profile) {
    latch(MasterFault::NotCia402, leg, value);
    return false;
  }
  if (s.index == kSupportedModes) {
    d.mode = (value & kSupportsCsv) ? kModeCsv : (value & kSupportsPv) ? kModePv : int8_t(0);
    if (d.mode == 0) {
      latch(MasterFault::NoVelocityMode, leg, value);
      return false;
    }
    for (int i = d.step + 1; i < d.step_count; ++i) {
      if (d.steps[i].index == kModesOfOperation) d.steps[i].value = uint8_t(d.mode);
    }
  }
  if (s.index == kModesDisplay && int8_t(value & 0xFF) != d.mode) {
    latch(MasterFault::ModeNotAccepted, leg, value);
    return false;
  }
  return true;
}

void DriveMaster::on_sdo_response(Drive& d, const hal::CanFrame& f, uint64_t now_us) {
  if (!d.sdo_pending || f.dlc != 8) return;
  const SdoStep& s = d.steps[d.step];
  if (get_u16(f.data + 1) != s.index || f.data[3] != s.sub) return;  // not the answer to our request
  const int leg = int(&d - drives_);
  const uint8_t cs = f.data[0];
  if (cs == kSdoAbort) {
    d.sdo_pending = false;
    latch(MasterFault::SdoAbort, leg, get_u32(f.data + 4));
    return;
  }
  if (s.upload) {
    if (!is_expedited_upload_response(cs)) return;
    uint32_t value = get_u32(f.data + 4);
    const int size = upload_response_size(cs);
    if (size < 4) value &= (1u << (8 * size)) - 1;
    if (!step_accepts_upload(d, value)) return;
  } else if (cs != kSdoDownloadResponse) {
    return;
  }
  d.sdo_pending = false;
  d.sdo_attempts = 0;
  if (++d.step < d.step_count) issue_sdo(d, now_us);
}

size_t DriveMaster::receive_filters(hal::CanFilter* out, size_t capacity) const {
  size_t n = 0;
  for (const Drive& d : drives_) {
    for (uint32_t base : {kEmcyBase, kTpdo1Base, kTpdo2Base, kSdoTxBase, kHeartbeatBase}) {
      if (n < capacity) out[n++] = hal::CanFilter{base + d.scaling.node_id, 0x7FF};
    }
  }
  return n;
}

void DriveMaster::on_frame(const hal::CanFrame& f, uint64_t now_us) {
  if (f.extended || f.rtr || state_ == MasterState::Idle) return;
  const uint32_t function = f.id & 0x780;
  const int leg = find_drive(uint8_t(f.id & 0x7F));
  if (leg < 0) return;
  Drive& d = drives_[leg];
  switch (function) {
    case kHeartbeatBase:
      if (f.dlc < 1) return;
      d.nmt_state = f.data[0] & 0x7F;
      d.last_heartbeat_us = now_us;
      if (d.nmt_state == kStateBootUp) {
        if (state_ == MasterState::WaitBoot) {
          d.booted = true;
        } else if (state_ != MasterState::Fault && state_ != MasterState::Stopped) {
          latch(MasterFault::UnexpectedReset, leg, 0);
        }
      }
      return;
    case kSdoTxBase:
      if (state_ == MasterState::Configuring) on_sdo_response(d, f, now_us);
      return;
    case kTpdo1Base:
      if (f.dlc < 8) return;
      d.position_counts = int32_t(get_u32(f.data));
      d.velocity_counts = int32_t(get_u32(f.data + 4));
      d.tpdo1 = true;
      return;
    case kTpdo2Base:
      if (f.dlc < 2) return;
      d.statusword = get_u16(f.data);
      d.state = decode_statusword(d.statusword);
      if (d.state == DriveState::Fault || d.state == DriveState::FaultReactionActive) {
        // A drive still in the fault that made the master reset is expected until Enabling resets it once:
        // its statusword may be on the wire before it has seen the NMT reset, or come from an event timer.
        const bool resetting = state_ == MasterState::WaitBoot || state_ == MasterState::Configuring ||
                               (state_ == MasterState::Enabling && (d.fault_reset_pending || d.reset_in_flight));
        if (!resetting && state_ != MasterState::Stopped) latch(MasterFault::DriveFault, leg, 0);
      } else if (state_ == MasterState::Operational && !halted_ && d.state != DriveState::OperationEnabled) {
        latch(MasterFault::DriveDisabled, leg, d.statusword);  // never re-enabled behind the application's back
      }
      return;
    case kEmcyBase:
      if (f.id == kSync || f.dlc < 2) return;
      // An EMCY sent before the drive saw the NMT reset is old news; the drive's state is checked when enabling.
      if (state_ == MasterState::WaitBoot && !d.booted) return;
      if (get_u16(f.data) != 0) latch(MasterFault::DriveFault, leg, get_u16(f.data));
      return;
    default:
      return;
  }
}

void DriveMaster::poll(uint64_t now_us) {
  // The master's own heartbeat, from the configuration on (drives consume it).
  if (state_ != MasterState::Idle && state_ != MasterState::WaitBoot && fault_.fault != MasterFault::BusOff &&
      fault_.fault != MasterFault::BusDown &&
      now_us - last_own_heartbeat_us_ >= uint64_t(config_.heartbeat_ms) * 1000) {
    hal::CanFrame hb;
    hb.id = kHeartbeatBase + config_.master_node_id;
    hb.dlc = 1;
    hb.data[0] = kStateOperational;
    send(hb);
    last_own_heartbeat_us_ = now_us;
  }
  switch (state_) {
    case MasterState::WaitBoot: {
      bool all = true;
      for (int i = 0; i < kDrives; ++i) {
        if (drives_[i].booted) continue;
        all = false;
        if (now_us - phase_start_us_ > config_.boot_timeout_us) {
          latch(MasterFault::BootTimeout, i, 0);
          return;
        }
      }
      if (!all) return;
      state_ = MasterState::Configuring;
      for (Drive& d : drives_) {
        plan_configuration(d);
        issue_sdo(d, now_us);
      }
      return;
    }
    case MasterState::Configuring: {
      bool done = true;
      for (int i = 0; i < kDrives; ++i) {
        Drive& d = drives_[i];
        if (d.step >= d.step_count) continue;
        done = false;
        if (d.sdo_pending && now_us > d.sdo_deadline_us) {
          if (d.sdo_attempts > config_.sdo_retries) {
            latch(MasterFault::SdoTimeout, i, uint32_t(d.steps[d.step].index) << 8 | d.steps[d.step].sub);
            return;
          }
          issue_sdo(d, now_us);
        }
      }
      if (!done) return;
      send_nmt(kNmtStart, 0);
      state_ = MasterState::Enabling;
      phase_start_us_ = now_us;
      for (Drive& d : drives_) {
        d.heartbeat_supervised = true;
        d.last_heartbeat_us = now_us;
        d.fault_reset_pending = true;
      }
      return;
    }
    case MasterState::Enabling: {
      bool all = true;
      for (int i = 0; i < kDrives; ++i) {
        if (drives_[i].state == DriveState::OperationEnabled) continue;
        all = false;
        if (now_us - phase_start_us_ > config_.enable_timeout_us) {
          latch(MasterFault::EnableTimeout, i, drives_[i].statusword);
          return;
        }
      }
      if (all) state_ = MasterState::Operational;
      break;
    }
    default:
      break;
  }
  for (int i = 0; i < kDrives; ++i) {
    const Drive& d = drives_[i];
    if (d.heartbeat_supervised && state_ != MasterState::Fault &&
        now_us - d.last_heartbeat_us > config_.heartbeat_timeout_us) {
      latch(MasterFault::HeartbeatLost, i, 0);
      return;
    }
  }
}

bool DriveMaster::feedback_complete() const {
  for (const Drive& d : drives_) {
    if (!d.tpdo1) return false;
  }
  return true;
}

float DriveMaster::leg_length(int leg) const {
  const Drive& d = drives_[leg];
  return d.scaling.offset_m + float(d.position_counts) * d.metres_per_count;
}

float DriveMaster::leg_velocity(int leg) const {
  const Drive& d = drives_[leg];
  return float(d.velocity_counts) * d.metres_per_count;
}

void DriveMaster::set_leg_velocity(int leg, float v) {
  Drive& d = drives_[leg];
  const float counts = v * d.scaling.counts_per_metre;
  // Non-finite or absurd set-points become 0: the caller validates, this is the last guard.
  d.target_counts = std::fabs(counts) < 2e9f ? round_to_int(counts) : 0;  // (false for NaN)
}

uint16_t DriveMaster::controlword_for(Drive& d) {
  if (halted_) return kCwQuickStop;
  switch (state_) {
    case MasterState::Enabling:
      switch (d.state) {
        case DriveState::Fault:
        case DriveState::FaultReactionActive:
          if (d.fault_reset_pending) {
            d.fault_reset_pending = false;
            d.reset_in_flight = true;
            return kCwFaultReset;
          }
          return kCwDisableVoltage;
        case DriveState::ReadyToSwitchOn:
          return kCwSwitchOn;
        case DriveState::SwitchedOn:
        case DriveState::OperationEnabled:
          return kCwEnableOperation;
        default:
          return kCwShutdown;
      }
    case MasterState::Operational:
    case MasterState::Stopping:
      return kCwEnableOperation;
    case MasterState::Stopped:
      return kCwShutdown;
    default:
      return kCwQuickStop;  // Fault: decelerate and drop the power stage
  }
}

void DriveMaster::send_commands_and_sync(uint64_t now_us) {
  (void)now_us;
  if (state_ != MasterState::Enabling && state_ != MasterState::Operational && state_ != MasterState::Stopping &&
      state_ != MasterState::Stopped && state_ != MasterState::Fault) {
    return;
  }
  // Nothing gets through while bus-off; once the bus is back, the drives hear quick stop (and SYNC) again.
  if (bus_off_) return;
  // The cycle that ends here: did every drive answer the last SYNC?
  if (sync_sent_) {
    for (int i = 0; i < kDrives; ++i) {
      Drive& d = drives_[i];
      d.tpdo_misses = d.tpdo1 ? 0 : uint8_t(d.tpdo_misses + 1);
      if (d.tpdo_misses >= config_.tpdo_missing_cycles && state_ != MasterState::Fault &&
          state_ != MasterState::Stopped)
        latch(MasterFault::TpdoMissing, i, 0);
    }
  }
  if (state_ == MasterState::Stopping && ++stop_cycles_ > 3) state_ = MasterState::Stopped;
  for (Drive& d : drives_) {
    d.tpdo1 = false;
    d.reset_in_flight = false;  // a statusword from now on answers a SYNC after the reset
    hal::CanFrame f;
    f.id = kRpdo1Base + d.scaling.node_id;
    f.dlc = 6;
    put_u16(f.data, controlword_for(d));
    const bool moving = state_ == MasterState::Operational && !halted_ && d.state == DriveState::OperationEnabled;
    put_u32(f.data + 2, uint32_t(moving ? d.target_counts : 0));
    send(f);
  }
  hal::CanFrame sync;
  sync.id = kSync;
  sync.dlc = 0;
  send(sync);
  sync_sent_ = true;
}

}  // namespace sixdof
