#include "ports/sim/cia402_drive.hpp"

#include <cmath>
#include <cstring>

#include "platform/little_endian.hpp"

namespace sixdof::sim {

using hal::CanFrame;
using hal::CanResult;

namespace {

constexpr uint32_t kCobInvalid = 0x80000000u;
constexpr uint32_t kCobExtended = 0x20000000u;
constexpr uint32_t kCobRtr = 0x40000000u;
constexpr uint32_t kIdNmt = 0x000, kIdSync = 0x080, kIdEmcy = 0x080, kIdSdoRx = 0x600, kIdSdoTx = 0x580,
                   kIdHeartbeat = 0x700;
constexpr uint16_t kEmcyRpdoLength = 0x8210;
constexpr uint16_t kEmcyHeartbeat = 0x8130;  ///< life guard / heartbeat error

double approach(double from, double to, double step) {
  if (from < to) return from + step >= to ? to : from + step;
  if (from > to) return from - step <= to ? to : from - step;
  return to;
}

/// Size in bytes of an object a PDO may map, 0 when it may not (the object table's PDO flag).
uint8_t mappable_size(uint32_t mapping, bool rx) {
  const od::Entry* e = od::find(uint16_t(mapping >> 16), uint8_t(mapping >> 8));
  if (e == nullptr || e->pdo != (rx ? od::Pdo::Rx : od::Pdo::Tx)) return 0;
  return uint8_t(od::size_of(*e));
}

/// Total length in bytes of a PDO's mapping (its entries were validated when written).
uint8_t mapped_bytes(const uint32_t* map, uint8_t count) {
  uint32_t bits = 0;
  for (uint8_t i = 0; i < count; ++i) bits += map[i] & 0xFFu;
  return uint8_t(bits / 8);
}

uint8_t error_register_for(uint16_t code) {
  uint8_t reg = 0x01;  // generic
  switch (code >> 12) {
    case 0x2:
      reg |= 0x02;
      break;  // current
    case 0x3:
      reg |= 0x04;
      break;  // voltage
    case 0x4:
      reg |= 0x08;
      break;  // temperature
    case 0x8:
      reg |= 0x10;
      break;  // communication
    case 0xF:
      reg |= 0x80;
      break;  // manufacturer
    default:
      break;
  }
  return reg;
}

}  // namespace

// ------------------------------------------------------- object table

namespace od {
namespace {

using T = DataType;
using A = Access;
using O = ObjectType;

constexpr Entry var(uint16_t index, T type, A access, Pdo pdo, uint32_t value) {
  return {index, 0, O::Var, type, access, pdo, false, value, nullptr};
}
constexpr Entry text(uint16_t index, const char* value) {
  return {index, 0, O::Var, T::VisibleString, A::Const, Pdo::No, false, 0, value};
}
/// A sub-object of an ARRAY or RECORD (never PDO-mappable here).
constexpr Entry member(uint16_t index, uint8_t sub, O object, T type, A access, uint32_t value, bool relative = false) {
  return {index, sub, object, type, access, Pdo::No, relative, value, nullptr};
}

// The defaults are the power-on values of reset_communication() and reset_application() with the
// default Cia402DriveConfig, read right after boot-up (switch on disabled, no axis movement).
constexpr Entry kEntries[] = {
    var(0x1000, T::Unsigned32, A::Ro, Pdo::No, kDeviceType),
    var(0x1001, T::Unsigned8, A::Ro, Pdo::No, 0),
    text(0x1008, kDeviceName),
    text(0x1009, kHardwareVersion),
    text(0x100A, kSoftwareVersion),
    member(0x1016, 0, O::Array, T::Unsigned8, A::Ro, 1),
    member(0x1016, 1, O::Array, T::Unsigned32, A::Rw, 0),
    var(0x1017, T::Unsigned16, A::Rw, Pdo::No, 0),
    member(0x1018, 0, O::Record, T::Unsigned8, A::Ro, 4),
    member(0x1018, 1, O::Record, T::Unsigned32, A::Ro, kVendorId),
    member(0x1018, 2, O::Record, T::Unsigned32, A::Ro, kProductCode),
    member(0x1018, 3, O::Record, T::Unsigned32, A::Ro, kRevision),
    member(0x1018, 4, O::Record, T::Unsigned32, A::Ro, 0, true),  // serial number = node-id
    member(0x1400, 0, O::Record, T::Unsigned8, A::Ro, 2),
    member(0x1400, 1, O::Record, T::Unsigned32, A::Rw, 0x200, true),
    member(0x1400, 2, O::Record, T::Unsigned8, A::Rw, 255),
    member(0x1600, 0, O::Record, T::Unsigned8, A::Rw, 1),
    member(0x1600, 1, O::Record, T::Unsigned32, A::Rw, 0x60400010),
    member(0x1600, 2, O::Record, T::Unsigned32, A::Rw, 0),
    member(0x1600, 3, O::Record, T::Unsigned32, A::Rw, 0),
    member(0x1600, 4, O::Record, T::Unsigned32, A::Rw, 0),
    member(0x1600, 5, O::Record, T::Unsigned32, A::Rw, 0),
    member(0x1600, 6, O::Record, T::Unsigned32, A::Rw, 0),
    member(0x1600, 7, O::Record, T::Unsigned32, A::Rw, 0),
    member(0x1600, 8, O::Record, T::Unsigned32, A::Rw, 0),
    member(0x1800, 0, O::Record, T::Unsigned8, A::Ro, 5),
    member(0x1800, 1, O::Record, T::Unsigned32, A::Rw, 0x180, true),
    member(0x1800, 2, O::Record, T::Unsigned8, A::Rw, 1),
    member(0x1800, 5, O::Record, T::Unsigned16, A::Rw, 0),
    member(0x1801, 0, O::Record, T::Unsigned8, A::Ro, 5),
    member(0x1801, 1, O::Record, T::Unsigned32, A::Rw, 0x280, true),
    member(0x1801, 2, O::Record, T::Unsigned8, A::Rw, 1),
    member(0x1801, 5, O::Record, T::Unsigned16, A::Rw, 0),
    member(0x1A00, 0, O::Record, T::Unsigned8, A::Rw, 1),
    member(0x1A00, 1, O::Record, T::Unsigned32, A::Rw, 0x60410010),
    member(0x1A00, 2, O::Record, T::Unsigned32, A::Rw, 0),
    member(0x1A00, 3, O::Record, T::Unsigned32, A::Rw, 0),
    member(0x1A00, 4, O::Record, T::Unsigned32, A::Rw, 0),
    member(0x1A00, 5, O::Record, T::Unsigned32, A::Rw, 0),
    member(0x1A00, 6, O::Record, T::Unsigned32, A::Rw, 0),
    member(0x1A00, 7, O::Record, T::Unsigned32, A::Rw, 0),
    member(0x1A00, 8, O::Record, T::Unsigned32, A::Rw, 0),
    member(0x1A01, 0, O::Record, T::Unsigned8, A::Rw, 0),
    member(0x1A01, 1, O::Record, T::Unsigned32, A::Rw, 0),
    member(0x1A01, 2, O::Record, T::Unsigned32, A::Rw, 0),
    member(0x1A01, 3, O::Record, T::Unsigned32, A::Rw, 0),
    member(0x1A01, 4, O::Record, T::Unsigned32, A::Rw, 0),
    member(0x1A01, 5, O::Record, T::Unsigned32, A::Rw, 0),
    member(0x1A01, 6, O::Record, T::Unsigned32, A::Rw, 0),
    member(0x1A01, 7, O::Record, T::Unsigned32, A::Rw, 0),
    member(0x1A01, 8, O::Record, T::Unsigned32, A::Rw, 0),
    var(0x603F, T::Unsigned16, A::Ro, Pdo::Tx, 0),
    var(0x6040, T::Unsigned16, A::Rw, Pdo::Rx, 0),
    var(0x6041, T::Unsigned16, A::Ro, Pdo::Tx, 0x0240),  // switch on disabled
    var(0x6060, T::Integer8, A::Rw, Pdo::Rx, 0),
    var(0x6061, T::Integer8, A::Ro, Pdo::Tx, 0),
    var(0x6064, T::Integer32, A::Ro, Pdo::Tx, 0),
    var(0x606C, T::Integer32, A::Ro, Pdo::Tx, 0),
    var(0x60FF, T::Integer32, A::Rw, Pdo::Rx, 0),
    var(0x6502, T::Unsigned32, A::Ro, Pdo::No, 0x104),  // csv (bit 8) + pv (bit 2)
};
constexpr size_t kCount = sizeof(kEntries) / sizeof(kEntries[0]);

constexpr uint32_t key(const Entry& e) { return uint32_t(e.index) << 8 | e.sub; }

/// Sorted and unique (find() searches by halves); one object type per index; VAR only at :00; only
/// numeric :00 objects mappable; writable objects fit the SDO download buffer (4 bytes).
constexpr bool well_formed() {
  for (size_t i = 0; i < kCount; ++i) {
    const Entry& e = kEntries[i];
    if (i > 0 && key(kEntries[i - 1]) >= key(e)) return false;
    if (i > 0 && kEntries[i - 1].index == e.index && kEntries[i - 1].object != e.object) return false;
    if (e.object == O::Var && e.sub != 0) return false;
    if (e.pdo != Pdo::No && (e.sub != 0 || e.type == T::VisibleString)) return false;
    if (e.type == T::VisibleString && (e.text == nullptr || e.access != A::Const)) return false;
  }
  return true;
}
static_assert(well_formed(), "the object table must be sorted, unique and consistent");

}  // namespace

uint32_t size_of(const Entry& e) {
  switch (e.type) {
    case T::Boolean:
    case T::Integer8:
    case T::Unsigned8:
      return 1;
    case T::Integer16:
    case T::Unsigned16:
      return 2;
    case T::Integer32:
    case T::Unsigned32:
      return 4;
    case T::VisibleString:
      return uint32_t(std::strlen(e.text));
  }
  return 0;
}

Table table() { return {kEntries, kCount}; }

namespace {
/// The first entry whose key is not below `k` (kCount when none).
size_t lower_bound(uint32_t k) {
  size_t lo = 0, hi = kCount;
  while (lo < hi) {
    const size_t mid = (lo + hi) / 2;
    if (key(kEntries[mid]) < k) {
      lo = mid + 1;
    } else {
      hi = mid;
    }
  }
  return lo;
}
}  // namespace

const Entry* find(uint16_t index, uint8_t sub) {
  const uint32_t k = uint32_t(index) << 8 | sub;
  const size_t i = lower_bound(k);
  return i < kCount && key(kEntries[i]) == k ? &kEntries[i] : nullptr;
}

bool has_index(uint16_t index) {
  const size_t i = lower_bound(uint32_t(index) << 8);
  return i < kCount && kEntries[i].index == index;
}

}  // namespace od

const char* to_string(Cia402State s) {
  switch (s) {
    case Cia402State::NotReadyToSwitchOn:
      return "not ready to switch on";
    case Cia402State::SwitchOnDisabled:
      return "switch on disabled";
    case Cia402State::ReadyToSwitchOn:
      return "ready to switch on";
    case Cia402State::SwitchedOn:
      return "switched on";
    case Cia402State::OperationEnabled:
      return "operation enabled";
    case Cia402State::QuickStopActive:
      return "quick stop active";
    case Cia402State::FaultReactionActive:
      return "fault reaction active";
    case Cia402State::Fault:
      return "fault";
  }
  return "unknown";
}

// ------------------------------------------------------------ life cycle

void Cia402Drive::configure(const Cia402DriveConfig& config, hal::CanBus* bus, DriveAxis* axis) {
  config_ = config;
  bus_ = bus;
  axis_ = axis;
  powered_ = false;
}

void Cia402Drive::power_on(uint64_t now_us) {
  powered_ = true;
  now_us_ = now_us;
  have_sync_ = false;
  sync_count_ = 0;
  reset_application();
  state_ = Cia402State::NotReadyToSwitchOn;
  nmt_ = NmtState::Initialising;
  boot_at_us_ = now_us + config_.boot_delay_us;
  if (axis_ != nullptr) {
    const DriveAxis::Sample s = axis_->sync(now_us);
    position_counts_ = to_counts(s.position_m + encoder_error_m_ - config_.position_offset_m);
    velocity_counts_ = to_counts(s.velocity_mps);
  }
}

void Cia402Drive::reset_communication() {
  const uint32_t id = config_.node_id;
  heartbeat_ms_ = config_.heartbeat_ms;
  hb_consumer_ = 0;
  hb_supervised_ = false;
  hb_lost_ = false;
  rpdo1_ = Pdo{};
  rpdo1_.cob_id = 0x200 + id;
  rpdo1_.type = 255;
  rpdo1_.count = 1;
  rpdo1_.map[0] = 0x60400010;
  tpdo1_ = Pdo{};
  tpdo1_.cob_id = 0x180 + id;
  tpdo1_.type = 1;
  tpdo1_.count = 1;
  tpdo1_.map[0] = 0x60410010;
  tpdo2_ = Pdo{};
  tpdo2_.cob_id = 0x280 + id;
  tpdo2_.type = 1;
  tpdo2_.count = 0;
  rpdo_has_pending_ = false;
  rpdo_length_error_ = false;
  sdo_ = SdoTransfer{};
  update_filters();
}

void Cia402Drive::reset_application() {
  reset_communication();
  controlword_ = 0;
  mode_ = 0;
  target_velocity_ = 0;
  setpoint_ = 0;
  error_code_ = 0;
  error_register_ = 0;
  state_ = Cia402State::SwitchOnDisabled;
  fault_ramp_ = false;
  if (axis_ != nullptr) axis_->command(0.0);
}

void Cia402Drive::update_filters() {
  if (bus_ == nullptr) return;
  hal::CanFilter f[5];
  size_t n = 0;
  f[n++] = {kIdNmt, 0x7FF};
  f[n++] = {kIdSync, 0x7FF};
  f[n++] = {kIdSdoRx + config_.node_id, 0x7FF};
  if ((rpdo1_.cob_id & kCobInvalid) == 0) f[n++] = {rpdo1_.cob_id & 0x7FFu, 0x7FF};
  if (consumed_node() != 0) f[n++] = {kIdHeartbeat + consumed_node(), 0x7FF};
  bus_->set_filters(f, n);
}

void Cia402Drive::enter_preop_after_boot(uint64_t now_us) {
  nmt_ = NmtState::PreOperational;
  // From power-on (and reset node) to switch on disabled; a reset communication leaves the 402 state
  // (an application object) as it was: a fault stays latched, with its error code, until a fault reset.
  if (state_ == Cia402State::NotReadyToSwitchOn) state_ = Cia402State::SwitchOnDisabled;
  send_heartbeat(0x00);  // boot-up
  next_heartbeat_us_ = now_us + uint64_t(heartbeat_ms_) * 1000u;
  if (fault_cause_ != 0) enter_fault_reaction(fault_cause_);
}

void Cia402Drive::poll(uint64_t now_us) {
  if (bus_ == nullptr) return;
  CanFrame f;
  while (bus_->receive(&f) == CanResult::Ok) {
    tick(f.timestamp_us);
    handle(f);
  }
  tick(now_us);
}

void Cia402Drive::tick(uint64_t now_us) {
  if (!powered_) return;
  if (now_us > now_us_) now_us_ = now_us;
  // A ramping fault reaction is the drive's own doing: it goes on whatever the bus does (also while booting).
  if (state_ == Cia402State::FaultReactionActive && fault_ramp_) {
    if (axis_ != nullptr) {
      const DriveAxis::Sample s = axis_->sync(now_us_);
      position_counts_ = to_counts(s.position_m + encoder_error_m_ - config_.position_offset_m);
      velocity_counts_ = to_counts(s.velocity_mps);
    }
    fault_ramp_to(now_us_);
    if (axis_ != nullptr) axis_->command(setpoint_);
  }
  if (nmt_ == NmtState::Initialising) {
    if (now_us_ < boot_at_us_) return;
    enter_preop_after_boot(now_us_);
  }
  if (heartbeat_ms_ > 0 && now_us_ >= next_heartbeat_us_) {
    if (!heartbeat_off_) send_heartbeat(uint8_t(nmt_));
    const uint64_t period = uint64_t(heartbeat_ms_) * 1000u;
    next_heartbeat_us_ += period;
    if (next_heartbeat_us_ <= now_us_) next_heartbeat_us_ = now_us_ + period;  // far behind: no burst
  }
  if (state_ == Cia402State::FaultReactionActive && !fault_ramp_) state_ = Cia402State::Fault;
  check_consumed_heartbeat();  // after the step above: a fresh fault reaction shows until the next tick()
  check_sdo_timeout();
  service_event_tpdos();
}

// ------------------------------------------------- heartbeat consumer

uint8_t Cia402Drive::consumed_node() const {
  const uint32_t node = (hb_consumer_ >> 16) & 0xFFu;
  const uint32_t time_ms = hb_consumer_ & 0xFFFFu;
  return node >= 1 && node <= 127 && time_ms != 0 ? uint8_t(node) : 0;
}

void Cia402Drive::on_consumed_heartbeat(const CanFrame& f) {
  if (f.dlc < 1) return;
  hb_supervised_ = true;
  hb_lost_ = false;
  hb_last_us_ = f.timestamp_us > now_us_ ? f.timestamp_us : now_us_;
}

void Cia402Drive::check_consumed_heartbeat() {
  if (!hb_supervised_ || consumed_node() == 0) return;
  const uint64_t timeout_us = uint64_t(hb_consumer_ & 0xFFFFu) * 1000u;
  if (now_us_ <= hb_last_us_ + timeout_us) return;
  hb_supervised_ = false;  // restarts with the next heartbeat
  hb_lost_ = true;
  if (state_ == Cia402State::Fault || state_ == Cia402State::FaultReactionActive) {
    error_code_ = kEmcyHeartbeat;
    error_register_ = error_register_for(kEmcyHeartbeat);
    send_emcy(kEmcyHeartbeat);
    return;
  }
  enter_fault_reaction(kEmcyHeartbeat, true);
}

// ------------------------------------------------------------- sending

void Cia402Drive::send(uint32_t id, const uint8_t* data, uint8_t dlc) {
  if (silent_ || bus_ == nullptr) return;
  CanFrame f;
  f.id = id;
  f.dlc = dlc;
  for (uint8_t i = 0; i < dlc; ++i) f.data[i] = data[i];
  if (bus_->send(f) == CanResult::Ok) {
    ++stats_.tx_frames;
  } else {
    ++stats_.tx_failed;
  }
}

void Cia402Drive::send_heartbeat(uint8_t state_byte) {
  if (!silent_) ++stats_.heartbeats;
  send(kIdHeartbeat + config_.node_id, &state_byte, 1);
}

void Cia402Drive::send_emcy(uint16_t code) {
  // CiA 301: no EMCY while stopped.
  if (nmt_ != NmtState::PreOperational && nmt_ != NmtState::Operational) return;
  uint8_t d[8] = {};
  put_le(d, code, 2);
  d[2] = error_register_;
  if (code == kEmcyRpdoLength) d[2] = uint8_t(error_register_ | 0x11);
  if (!silent_) ++stats_.emcys;
  send(kIdEmcy + config_.node_id, d, 8);
}

// ------------------------------------------------------------ receiving

void Cia402Drive::handle(const CanFrame& f) {
  if (!powered_ || silent_) return;
  if (f.timestamp_us > now_us_) now_us_ = f.timestamp_us;
  if (nmt_ == NmtState::Initialising || f.extended || f.rtr) return;
  ++stats_.rx_frames;
  if (f.id == kIdNmt) {
    on_nmt(f);
  } else if (f.id == kIdSync) {
    on_sync(f);
  } else if (f.id == kIdSdoRx + config_.node_id) {
    on_sdo(f);
  } else if ((rpdo1_.cob_id & kCobInvalid) == 0 && f.id == (rpdo1_.cob_id & 0x7FFu)) {
    on_rpdo(f);
  } else if (consumed_node() != 0 && f.id == kIdHeartbeat + consumed_node()) {
    on_consumed_heartbeat(f);
  }
  service_event_tpdos();
}

void Cia402Drive::local_quick_stop() {
  if (state_ != Cia402State::OperationEnabled) return;
  state_ = Cia402State::QuickStopActive;
  service_event_tpdos();
}

void Cia402Drive::leave_operational() {
  if (state_ == Cia402State::OperationEnabled) state_ = Cia402State::QuickStopActive;
  rpdo_has_pending_ = false;
}

void Cia402Drive::on_nmt(const CanFrame& f) {
  if (f.dlc < 2) return;
  if (f.data[1] != 0 && f.data[1] != config_.node_id) return;
  switch (f.data[0]) {
    case 0x01:
      if (nmt_ != NmtState::Operational) {
        tpdo1_.event_pending = true;
        tpdo2_.event_pending = true;
      }
      nmt_ = NmtState::Operational;
      break;
    case 0x02:
      if (nmt_ == NmtState::Operational) leave_operational();
      nmt_ = NmtState::Stopped;
      sdo_.kind = SdoTransfer::Kind::None;  // no SDO while stopped
      break;
    case 0x80:
      if (nmt_ == NmtState::Operational) leave_operational();
      nmt_ = NmtState::PreOperational;
      break;
    case 0x81:
      reset_application();
      nmt_ = NmtState::Initialising;
      boot_at_us_ = now_us_ + config_.boot_delay_us;
      break;
    case 0x82:
      if (nmt_ == NmtState::Operational) leave_operational();
      reset_communication();
      nmt_ = NmtState::Initialising;
      boot_at_us_ = now_us_ + config_.boot_delay_us;
      break;
    default:
      break;
  }
}

void Cia402Drive::on_sync(const CanFrame& f) {
  ++stats_.syncs;
  const uint64_t t = f.timestamp_us;
  const double dt = have_sync_ && t > last_sync_us_ ? double(t - last_sync_us_) * 1e-6 : 0.0;
  have_sync_ = true;
  last_sync_us_ = t;
  if (axis_ != nullptr) {
    const DriveAxis::Sample s = axis_->sync(t);
    position_counts_ = to_counts(s.position_m + encoder_error_m_ - config_.position_offset_m);
    velocity_counts_ = to_counts(s.velocity_mps);
  }
  ++sync_count_;
  if (nmt_ == NmtState::Operational) {
    if (!drop_tpdo_) {
      send_tpdo(tpdo1_, sync_count_);
      send_tpdo(tpdo2_, sync_count_);
    }
    if (rpdo_has_pending_) {
      rpdo_has_pending_ = false;
      apply_rpdo(rpdo_pending_);
    }
  }
  update_setpoint(dt);
}

void Cia402Drive::on_rpdo(const CanFrame& f) {
  if (nmt_ != NmtState::Operational || rpdo1_.count == 0) return;
  const uint8_t len = mapped_bytes(rpdo1_.map, rpdo1_.count);
  if (f.dlc < len) {
    if (!rpdo_length_error_) send_emcy(kEmcyRpdoLength);
    rpdo_length_error_ = true;
    return;
  }
  rpdo_length_error_ = false;
  ++stats_.rpdos;
  if (rpdo1_.type <= 240) {
    for (int i = 0; i < 8; ++i) rpdo_pending_[i] = f.data[i];
    rpdo_has_pending_ = true;
  } else {
    apply_rpdo(f.data);
  }
}

void Cia402Drive::apply_rpdo(const uint8_t* data) {
  int offset = 0;
  bool have_cw = false;
  uint16_t cw = 0;
  for (uint8_t i = 0; i < rpdo1_.count; ++i) {
    const uint32_t m = rpdo1_.map[i];
    const int bytes = int((m & 0xFFu) / 8);
    const uint32_t v = get_le(data + offset, bytes);
    offset += bytes;
    switch (m >> 16) {
      case 0x6040:
        have_cw = true;
        cw = uint16_t(v);
        break;
      case 0x60FF:
        target_velocity_ = int32_t(v);
        break;
      case 0x6060: {
        const int8_t requested = int8_t(uint8_t(v));
        if (requested == 3 || requested == 0 || (requested == 9 && !reject_mode_9_)) mode_ = requested;
        break;
      }
      default:
        break;
    }
  }
  if (have_cw) set_controlword(cw);
}

bool Cia402Drive::object_value(uint32_t mapping, uint32_t* value) const {
  switch (mapping >> 16) {
    case 0x6041:
      *value = statusword();
      return true;
    case 0x6064:
      *value = uint32_t(position_counts_);
      return true;
    case 0x606C:
      *value = uint32_t(velocity_counts_);
      return true;
    case 0x6061:
      *value = uint8_t(mode_);
      return true;
    case 0x603F:
      *value = error_code_;
      return true;
    default:
      return false;
  }
}

uint8_t Cia402Drive::pack_tpdo(const Pdo& pdo, uint8_t* data) const {
  int offset = 0;
  for (uint8_t i = 0; i < pdo.count; ++i) {
    const int bytes = int((pdo.map[i] & 0xFFu) / 8);
    uint32_t v = 0;
    object_value(pdo.map[i], &v);
    put_le(data + offset, v, bytes);
    offset += bytes;
  }
  return uint8_t(offset);
}

void Cia402Drive::transmit_tpdo(Pdo& pdo) {
  if (drop_tpdo_) return;  // not sent, not remembered: a change made meanwhile goes out afterwards
  uint8_t d[8] = {};
  const uint8_t len = pack_tpdo(pdo, d);
  for (int i = 0; i < 8; ++i) pdo.last[i] = d[i];
  pdo.last_len = len;
  pdo.sent_once = true;
  pdo.event_pending = false;
  pdo.last_tx_us = now_us_;
  if (!silent_) ++stats_.tpdos;
  send(pdo.cob_id & 0x7FFu, d, len);
}

void Cia402Drive::send_tpdo(Pdo& pdo, uint32_t sync_count) {
  if ((pdo.cob_id & kCobInvalid) != 0 || pdo.count == 0 || pdo.type == 0 || event_driven(pdo)) return;
  if (sync_count % pdo.type != 0) return;
  transmit_tpdo(pdo);
}

void Cia402Drive::service_event_tpdo(Pdo& pdo) {
  if ((pdo.cob_id & kCobInvalid) != 0 || pdo.count == 0 || !event_driven(pdo)) return;
  bool due = pdo.event_pending || !pdo.sent_once;
  if (!due && pdo.event_timer_ms != 0) due = now_us_ >= pdo.last_tx_us + uint64_t(pdo.event_timer_ms) * 1000u;
  if (!due) {
    uint8_t d[8] = {};
    const uint8_t len = pack_tpdo(pdo, d);
    due = len != pdo.last_len;
    for (uint8_t i = 0; i < len && !due; ++i) due = d[i] != pdo.last[i];
  }
  if (due) transmit_tpdo(pdo);
}

void Cia402Drive::service_event_tpdos() {
  if (!powered_ || nmt_ != NmtState::Operational) return;
  service_event_tpdo(tpdo1_);
  service_event_tpdo(tpdo2_);
}

// ------------------------------------------------------------------ SDO

void Cia402Drive::on_sdo(const CanFrame& f) {
  if (nmt_ != NmtState::PreOperational && nmt_ != NmtState::Operational) return;
  if (sdo_mute_ || f.dlc < 4) return;
  const uint8_t cs = f.data[0];
  const uint8_t ccs = uint8_t(cs >> 5);
  const bool segment = ccs == 0 || ccs == 3;
  // The multiplexer of an answer: the request's for an initiate, the transfer's (0 when none) for a segment.
  const bool in_transfer = sdo_.kind != SdoTransfer::Kind::None;
  const uint16_t index = segment ? (in_transfer ? sdo_.index : uint16_t(0)) : get_u16(f.data + 1);
  const uint8_t sub = segment ? (in_transfer ? sdo_.sub : uint8_t(0)) : f.data[3];
  uint8_t r[8] = {};
  if (!segment) {
    put_u16(r + 1, index);
    r[3] = sub;
  }
  uint32_t abort = 0;
  switch (ccs) {
    case 0:
      abort = sdo_download_segment(f, r);
      break;
    case 1:
      abort = sdo_initiate_download(f, r);
      break;
    case 2:
      abort = sdo_initiate_upload(index, sub, r);
      break;
    case 3:
      abort = sdo_upload_segment(cs, r);
      break;
    case 4:  // abort from the client: it ends the transfer, nothing to answer
      sdo_.kind = SdoTransfer::Kind::None;
      return;
    default:  // block upload (5), block download (6), reserved (7)
      abort = sdo_abort::kUnknownCommand;
      break;
  }
  if (abort != 0) {
    sdo_.kind = SdoTransfer::Kind::None;
    r[0] = 0x80;
    put_u16(r + 1, index);
    r[3] = sub;
    put_u32(r + 4, abort);
    ++stats_.sdo_aborts;
  }
  ++stats_.sdo_requests;
  send(kIdSdoTx + config_.node_id, r, 8);
}

uint32_t Cia402Drive::sdo_initiate_download(const CanFrame& f, uint8_t* r) {
  sdo_.kind = SdoTransfer::Kind::None;  // a new initiate cancels a transfer in progress
  if (f.dlc < 8) return sdo_abort::kUnknownCommand;
  const uint8_t cs = f.data[0];
  const uint16_t index = get_u16(f.data + 1);
  const uint8_t sub = f.data[3];
  const bool size_given = (cs & 0x01) != 0;
  if ((cs & 0x02) != 0) {  // expedited
    const uint8_t size = size_given ? uint8_t(4 - ((cs >> 2) & 0x03)) : 0;
    const uint32_t abort = sdo_write(index, sub, get_u32(f.data + 4), size, size_given);
    if (abort == 0) r[0] = 0x60;
    return abort;
  }
  const od::Entry* e = nullptr;
  const uint32_t abort = sdo_entry(index, sub, &e);
  if (abort != 0) return abort;
  if (e->access != od::Access::Rw) return sdo_abort::kReadOnly;
  const uint32_t size = od::size_of(*e);
  if (size_given && get_u32(f.data + 4) != size) return sdo_abort::kSizeMismatch;
  sdo_ = SdoTransfer{};
  sdo_.kind = SdoTransfer::Kind::Download;
  sdo_.index = index;
  sdo_.sub = sub;
  sdo_.size = size;
  sdo_.last_us = now_us_;
  r[0] = 0x60;
  return 0;
}

uint32_t Cia402Drive::sdo_download_segment(const CanFrame& f, uint8_t* r) {
  const uint8_t cs = f.data[0];
  if (sdo_.kind != SdoTransfer::Kind::Download) return sdo_abort::kUnknownCommand;
  if (((cs >> 4) & 1u) != sdo_.toggle) return sdo_abort::kToggle;
  const uint32_t bytes = 7u - ((cs >> 1) & 0x07u);
  if (f.dlc < 1 + bytes) return sdo_abort::kUnknownCommand;
  if (sdo_.done + bytes > sdo_.size) return sdo_abort::kSizeMismatch;
  for (uint32_t i = 0; i < bytes; ++i) sdo_.buffer[sdo_.done + i] = f.data[1 + i];
  sdo_.done += bytes;
  sdo_.last_us = now_us_;
  r[0] = uint8_t(0x20 | sdo_.toggle << 4);
  sdo_.toggle ^= 1u;
  if ((cs & 0x01) == 0) return 0;
  sdo_.kind = SdoTransfer::Kind::None;  // the last segment: write the object
  if (sdo_.done != sdo_.size) return sdo_abort::kSizeMismatch;
  return sdo_write(sdo_.index, sdo_.sub, get_le(sdo_.buffer, int(sdo_.size)), uint8_t(sdo_.size), true);
}

uint32_t Cia402Drive::sdo_initiate_upload(uint16_t index, uint8_t sub, uint8_t* r) {
  sdo_.kind = SdoTransfer::Kind::None;  // a new initiate cancels a transfer in progress
  const od::Entry* e = nullptr;
  const uint32_t abort = sdo_entry(index, sub, &e);
  if (abort != 0) return abort;
  const uint32_t size = od::size_of(*e);
  if (e->text == nullptr) {  // numeric: at most 4 bytes, expedited
    r[0] = uint8_t(0x43 | (4 - size) << 2);
    put_u32(r + 4, sdo_read(*e));
    return 0;
  }
  if (size >= 1 && size <= 4) {
    r[0] = uint8_t(0x43 | (4 - size) << 2);
    for (uint32_t i = 0; i < size; ++i) r[4 + i] = uint8_t(e->text[i]);
    return 0;
  }
  sdo_ = SdoTransfer{};
  sdo_.kind = SdoTransfer::Kind::Upload;
  sdo_.index = index;
  sdo_.sub = sub;
  sdo_.size = size;
  sdo_.source = e->text;
  sdo_.last_us = now_us_;
  r[0] = 0x41;  // segmented, size indicated
  put_u32(r + 4, size);
  return 0;
}

uint32_t Cia402Drive::sdo_upload_segment(uint8_t cs, uint8_t* r) {
  if (sdo_.kind != SdoTransfer::Kind::Upload) return sdo_abort::kUnknownCommand;
  if (((cs >> 4) & 1u) != sdo_.toggle) return sdo_abort::kToggle;
  const uint32_t left = sdo_.size - sdo_.done;
  const uint32_t bytes = left < 7 ? left : 7;
  const bool last = bytes == left;
  r[0] = uint8_t(sdo_.toggle << 4 | (7 - bytes) << 1 | (last ? 1u : 0u));
  // cppcheck-suppress knownConditionTrueFalse ; 1..7 bytes are left in a running upload
  for (uint32_t i = 0; i < bytes; ++i) r[1 + i] = uint8_t(sdo_.source[sdo_.done + i]);
  sdo_.done += bytes;
  sdo_.toggle ^= 1u;
  sdo_.last_us = now_us_;
  if (last) sdo_.kind = SdoTransfer::Kind::None;
  return 0;
}

void Cia402Drive::check_sdo_timeout() {
  if (sdo_.kind == SdoTransfer::Kind::None || now_us_ <= sdo_.last_us + kSdoTimeoutUs) return;
  sdo_.kind = SdoTransfer::Kind::None;
  if (sdo_mute_) return;  // a mute server says nothing, not even this
  uint8_t r[8] = {0x80};
  put_u16(r + 1, sdo_.index);
  r[3] = sdo_.sub;
  put_u32(r + 4, sdo_abort::kTimeout);
  ++stats_.sdo_aborts;
  send(kIdSdoTx + config_.node_id, r, 8);
}

uint32_t Cia402Drive::sdo_entry(uint16_t index, uint8_t sub, const od::Entry** entry) {
  *entry = od::find(index, sub);
  if (*entry != nullptr) return 0;
  return od::has_index(index) ? sdo_abort::kNoSubindex : sdo_abort::kNoObject;
}

uint32_t Cia402Drive::sdo_read(const od::Entry& e) const {
  const Pdo* comm = e.index == 0x1400 ? &rpdo1_ : e.index == 0x1800 ? &tpdo1_ : e.index == 0x1801 ? &tpdo2_ : nullptr;
  const Pdo* map = e.index == 0x1600 ? &rpdo1_ : e.index == 0x1A00 ? &tpdo1_ : e.index == 0x1A01 ? &tpdo2_ : nullptr;
  if (comm != nullptr && e.sub != 0) {  // :00 (the highest sub-index) is the table's constant
    return e.sub == 1 ? comm->cob_id : e.sub == 2 ? comm->type : comm->event_timer_ms;
  }
  if (map != nullptr) return e.sub == 0 ? map->count : map->map[e.sub - 1];
  switch (e.index) {
    case 0x1000:
      return config_.device_type;
    case 0x1001:
      return error_register_;
    case 0x1016:
      if (e.sub == 1) return hb_consumer_;
      break;
    case 0x1017:
      return heartbeat_ms_;
    case 0x603F:
      return error_code_;
    case 0x6040:
      return controlword_;
    case 0x6041:
      return statusword();
    case 0x6060:
    case 0x6061:
      return uint8_t(mode_);
    case 0x6064:
      return uint32_t(position_counts_);
    case 0x606C:
      return uint32_t(velocity_counts_);
    case 0x60FF:
      return uint32_t(target_velocity_);
    case 0x6502:
      return reject_mode_9_ ? e.value & ~0x100u : e.value;  // bit 8: csv
    default:
      break;
  }
  return e.value + (e.node_id_relative ? config_.node_id : 0u);  // a constant of the table
}

uint32_t Cia402Drive::sdo_write(uint16_t index, uint8_t sub, uint32_t value, uint8_t size, bool size_given) {
  const od::Entry* e = nullptr;
  const uint32_t exists = sdo_entry(index, sub, &e);
  if (exists != 0) return exists;
  if (e->access != od::Access::Rw) return sdo_abort::kReadOnly;
  const uint32_t object_size = od::size_of(*e);
  if (size_given && size != object_size) return sdo_abort::kSizeMismatch;
  if (object_size < 4) value &= (1u << (8 * object_size)) - 1u;
  switch (index) {
    case 0x1017:
      heartbeat_ms_ = uint16_t(value);
      next_heartbeat_us_ = now_us_ + uint64_t(heartbeat_ms_) * 1000u;
      return 0;
    case 0x1016:  // a fresh entry: supervision (re)starts with the first heartbeat from now on
      hb_consumer_ = value;
      hb_supervised_ = false;
      hb_lost_ = false;
      update_filters();
      return 0;
    case 0x6040:
      set_controlword(uint16_t(value));
      return 0;
    case 0x6060: {
      const int8_t requested = int8_t(uint8_t(value));
      if (requested == 9 && reject_mode_9_) return sdo_abort::kValueRange;
      if (requested != 0 && requested != 3 && requested != 9) return sdo_abort::kValueRange;
      mode_ = requested;
      return 0;
    }
    case 0x60FF:
      target_velocity_ = int32_t(value);
      return 0;
    case 0x1400:
      return pdo_comm_write(rpdo1_, true, sub, value);
    case 0x1800:
      return pdo_comm_write(tpdo1_, false, sub, value);
    case 0x1801:
      return pdo_comm_write(tpdo2_, false, sub, value);
    case 0x1600:
      return pdo_map_write(rpdo1_, true, sub, value);
    case 0x1A00:
      return pdo_map_write(tpdo1_, false, sub, value);
    case 0x1A01:
      return pdo_map_write(tpdo2_, false, sub, value);
    default:
      return sdo_abort::kReadOnly;
  }
}

namespace {
// CiA 301's restricted identifiers, which no PDO may use: NMT (0x000), 0x001-0x07F, 0x101-0x180, the SDO channels
// (0x581-0x5FF, 0x601-0x67F), 0x6E0-0x6FF, NMT error control (0x701-0x77F) and 0x780-0x7FF. A PDO on one of them would
// be taken for another service's frame (the fuzzer remapped a TPDO onto the drive's own SDO answers).
bool restricted_cob_id(uint32_t id) {
  return id <= 0x07F || (id >= 0x101 && id <= 0x180) || (id >= 0x581 && id <= 0x5FF) || (id >= 0x601 && id <= 0x67F) ||
         (id >= 0x6E0 && id <= 0x6FF) || id >= 0x701;
}
}  // namespace

uint32_t Cia402Drive::pdo_comm_write(Pdo& pdo, bool rx, uint8_t sub, uint32_t value) {
  if (nmt_ != NmtState::PreOperational) return sdo_abort::kDeviceState;
  if (sub == 1) {
    if ((value & kCobExtended) != 0 || (value & 0x1FFFF800u) != 0) return sdo_abort::kValueRange;
    const bool now_valid = (pdo.cob_id & kCobInvalid) == 0;
    const bool new_valid = (value & kCobInvalid) == 0;
    if (new_valid && restricted_cob_id(value & 0x7FFu)) return sdo_abort::kValueRange;
    if (now_valid && new_valid && value != pdo.cob_id) return sdo_abort::kValueRange;
    pdo.cob_id = value & (kCobInvalid | kCobRtr | 0x7FFu);
    if (rx) update_filters();
    return 0;
  }
  if (sub == 5) {  // TPDO event timer, ms (0 = off); only event-driven types use it
    pdo.event_timer_ms = uint16_t(value);
    return 0;
  }
  // sub 2: transmission type
  const bool ok = rx ? (value <= 240 || value == 254 || value == 255)
                     : ((value >= 1 && value <= 240) || value == 254 || value == 255);
  if (!ok) return sdo_abort::kValueRange;
  pdo.type = uint8_t(value);
  return 0;
}

uint32_t Cia402Drive::pdo_map_write(Pdo& pdo, bool rx, uint8_t sub, uint32_t value) {
  if (nmt_ != NmtState::PreOperational) return sdo_abort::kDeviceState;
  if ((pdo.cob_id & kCobInvalid) == 0) return sdo_abort::kDeviceState;
  if (sub == 0) {
    if (value > kMaxPdoEntries) return sdo_abort::kValueRange;
    uint32_t bits = 0;
    for (uint32_t i = 0; i < value; ++i) {
      const uint8_t bytes = mappable_size(pdo.map[i], rx);
      if (bytes == 0 || (pdo.map[i] & 0xFFu) != uint32_t(bytes) * 8u) return sdo_abort::kNotMappable;
      bits += bytes * 8u;
    }
    if (bits > 64) return sdo_abort::kMappingTooLong;
    pdo.count = uint8_t(value);
    return 0;
  }
  if (pdo.count != 0) return sdo_abort::kDeviceState;
  if (value != 0) {
    const uint8_t bytes = mappable_size(value, rx);
    if (bytes == 0 || (value & 0xFFu) != uint32_t(bytes) * 8u) return sdo_abort::kNotMappable;
  }
  pdo.map[sub - 1] = value;
  return 0;
}

// ------------------------------------------------------ CiA 402 machine

uint16_t Cia402Drive::statusword() const {
  constexpr uint16_t kRemote = 0x0200, kVoltage = 0x0010;
  switch (state_) {
    case Cia402State::NotReadyToSwitchOn:
      return kRemote;  // no state bit set
    case Cia402State::SwitchOnDisabled:
      return kRemote | 0x0040;
    case Cia402State::ReadyToSwitchOn:
      return kRemote | kVoltage | 0x0021;
    case Cia402State::SwitchedOn:
      return kRemote | kVoltage | 0x0023;
    case Cia402State::OperationEnabled:
      return kRemote | kVoltage | 0x0027;
    case Cia402State::QuickStopActive:
      return kRemote | kVoltage | 0x0007;
    case Cia402State::FaultReactionActive:
      return kRemote | 0x000F;
    case Cia402State::Fault:
      return kRemote | 0x0008;
  }
  return 0;
}

void Cia402Drive::set_controlword(uint16_t cw) {
  const uint16_t previous = controlword_;
  controlword_ = cw;
  const bool reset_edge = (cw & 0x80) != 0 && (previous & 0x80) == 0;
  if (state_ == Cia402State::Fault) {
    if (reset_edge && fault_cause_ == 0 && !hb_lost_) {
      state_ = Cia402State::SwitchOnDisabled;
      error_code_ = 0;
      error_register_ = 0;
      send_emcy(0x0000);
    }
    return;
  }
  if (state_ == Cia402State::FaultReactionActive || state_ == Cia402State::NotReadyToSwitchOn) return;
  if ((cw & 0x80) != 0) return;
  const bool disable_voltage = (cw & 0x02) == 0;
  const bool quick_stop = (cw & 0x06) == 0x02;
  const bool shutdown = (cw & 0x07) == 0x06;
  const bool switch_on = (cw & 0x0F) == 0x07;
  const bool enable = (cw & 0x0F) == 0x0F;
  for (int step = 0; step < 3; ++step) {
    Cia402State next = state_;
    switch (state_) {
      case Cia402State::SwitchOnDisabled:
        if (shutdown) next = Cia402State::ReadyToSwitchOn;
        break;
      case Cia402State::ReadyToSwitchOn:
        if (disable_voltage || quick_stop)
          next = Cia402State::SwitchOnDisabled;
        else if (switch_on || enable)
          next = Cia402State::SwitchedOn;
        break;
      case Cia402State::SwitchedOn:
        if (disable_voltage || quick_stop)
          next = Cia402State::SwitchOnDisabled;
        else if (shutdown)
          next = Cia402State::ReadyToSwitchOn;
        else if (enable)
          next = Cia402State::OperationEnabled;
        break;
      case Cia402State::OperationEnabled:
        if (disable_voltage)
          next = Cia402State::SwitchOnDisabled;
        else if (quick_stop)
          next = Cia402State::QuickStopActive;
        else if (shutdown)
          next = Cia402State::ReadyToSwitchOn;
        else if (switch_on)
          next = Cia402State::SwitchedOn;
        break;
      case Cia402State::QuickStopActive:
        if (disable_voltage) next = Cia402State::SwitchOnDisabled;
        break;
      default:
        break;
    }
    if (next == state_) break;
    state_ = next;
  }
  if (state_ != Cia402State::OperationEnabled && state_ != Cia402State::QuickStopActive && setpoint_ != 0.0) {
    setpoint_ = 0.0;
    if (axis_ != nullptr) axis_->command(0.0);
  }
}

void Cia402Drive::inject_fault(uint16_t code, bool persistent) {
  fault_cause_ = persistent ? code : 0;
  if (!powered_ || nmt_ == NmtState::Initialising) return;  // a persistent cause shows at boot
  if (state_ == Cia402State::Fault || state_ == Cia402State::FaultReactionActive) {
    error_code_ = code;
    error_register_ = error_register_for(code);
    send_emcy(code);
    return;
  }
  enter_fault_reaction(code);
  service_event_tpdos();  // the statusword (fault reaction active) follows the EMCY
}

void Cia402Drive::enter_fault_reaction(uint16_t code, bool ramp) {
  state_ = Cia402State::FaultReactionActive;
  error_code_ = code;
  error_register_ = error_register_for(code);
  fault_ramp_ = ramp;
  fault_ramp_us_ = now_us_;
  if (!ramp) {
    setpoint_ = 0.0;
    if (axis_ != nullptr) axis_->command(0.0);
  }
  send_emcy(code);
}

void Cia402Drive::fault_ramp_to(uint64_t t_us) {
  const double dt = t_us > fault_ramp_us_ ? double(t_us - fault_ramp_us_) * 1e-6 : 0.0;
  if (t_us > fault_ramp_us_) fault_ramp_us_ = t_us;
  setpoint_ = approach(setpoint_, 0.0, config_.max_acceleration * dt);
  if (setpoint_ == 0.0) {
    fault_ramp_ = false;
    state_ = Cia402State::Fault;
  }
}

void Cia402Drive::reject_mode_9(bool on) {
  reject_mode_9_ = on;
  if (on && mode_ == 9) mode_ = 0;
}

void Cia402Drive::update_setpoint(double dt) {
  const double step = config_.max_acceleration * dt;
  const double target = double(target_velocity_) / config_.counts_per_metre;
  switch (state_) {
    case Cia402State::OperationEnabled:
      if (mode_ == 9) {
        setpoint_ = target;
      } else if (mode_ == 3) {
        setpoint_ = approach(setpoint_, target, step);
      } else {
        setpoint_ = 0.0;
      }
      break;
    case Cia402State::QuickStopActive:
      setpoint_ = approach(setpoint_, 0.0, step);
      if (setpoint_ == 0.0) state_ = Cia402State::SwitchOnDisabled;  // quick stop option 2
      break;
    case Cia402State::FaultReactionActive:
      if (fault_ramp_) {
        fault_ramp_to(last_sync_us_);  // by time, as the ramp in tick(): the axis is at the SYNC's time
      } else {
        setpoint_ = 0.0;
      }
      break;
    default:
      setpoint_ = 0.0;
      break;
  }
  if (axis_ != nullptr) axis_->command(setpoint_);
}

int32_t Cia402Drive::to_counts(double metres) const {
  const double c = std::round(metres * config_.counts_per_metre);
  if (!(c == c)) return 0;
  if (c >= 2147483647.0) return INT32_MAX;
  if (c <= -2147483648.0) return INT32_MIN;
  return int32_t(c);
}

}  // namespace sixdof::sim
