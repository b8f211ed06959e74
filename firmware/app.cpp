// The control cycle of DESIGN §3, top to bottom: App::tick(). Then what each
// command of the supervising computer does (the session has decoded and paired
// it), and the boot checks. The parts: drive_master (the six drives),
// supervisor (the states), command_session (the protocol's commands and their
// answers), motion (the controller and what it is doing), telemetry.
#include "firmware/app.hpp"

#include <cmath>
#include <cstring>

namespace sixdof {

using protocol::AckReason;
using protocol::MessageKind;

namespace {

/// Frames handled per poll() at most, so a flooded bus cannot starve the cycle.
constexpr int kMaxFramesPerPoll = 256;
/// Bus-off recovery (or rejoining a stopped bus) is started at most this often; the master's fault
/// stays latched until reset.
constexpr uint64_t kRecoverEveryUs = 100000;
/// Acceptance filters for the supervisor's messages (14 today) and the drive master's.
constexpr size_t kCommandFilters = 16;

AckReason refusal_reason(Refusal r) { return r == Refusal::None ? AckReason::None : AckReason::WrongState; }

uint32_t saturated(uint64_t v) { return uint32_t(v > 0xFFFFFFFFu ? 0xFFFFFFFFu : v); }

}  // namespace

const char* to_string(BootError e) {
  switch (e) {
    case BootError::None:
      return "none";
    case BootError::ConfigInvalid:
      return "config_invalid";
    case BootError::GainTableInvalid:
      return "gain_table_invalid";
    case BootError::GainTablePeriod:
      return "gain_table_period";
    case BootError::MprTableInvalid:
      return "mpr_table_invalid";
  }
  return "unknown";
}

DriveMasterConfig drive_master_config(const FirmwareConfig& c) {
  DriveMasterConfig m;
  for (int i = 0; i < kDrives; ++i) {
    m.drives[i].node_id = c.node_id[i];
    m.drives[i].counts_per_metre = c.counts_per_metre[i];
    m.drives[i].offset_m = c.offset_m[i];
  }
  m.heartbeat_ms = c.drive_heartbeat_ms;
  m.heartbeat_timeout_us = 3u * 1000u * c.drive_heartbeat_ms;     // three producer periods
  m.consumer_heartbeat_ms = uint16_t(3u * c.drive_heartbeat_ms);  // the drives' view of the master, the same
  m.tpdo_missing_cycles = c.tpdo_missing_cycles;
  return m;
}

App::App(hal::CanBus& bus, const AppImage& image, const hal::Clock* clock, hal::Watchdog* watchdog, hal::LogSink* log)
    : image_(image),
      bus_(bus),
      clock_(clock),
      watchdog_(watchdog),
      log_(log),
      master_(bus_, drive_master_config(image.config)),
      session_(bus_),
      telemetry_(bus_, image.config.bitrate, image.config.telemetry_divider) {}

// --- start -------------------------------------------------------------------------------------

bool App::check_image() {
  const FirmwareConfig& c = image_.config;
  if (image_.config_block != ConfigBlockError::None) {  // config is a placeholder, not the platform's
    boot_error_ = BootError::ConfigInvalid;
    return false;
  }
  config_error_ = validate(c);
  if (config_error_ != FirmwareConfigError::None) {
    boot_error_ = BootError::ConfigInvalid;
    return false;
  }
  GainTable table;
  int axis = -1;
  gain_error_ = image_.gain_table == nullptr
                    ? GainTableError::BadSize
                    : parse_gain_table(image_.gain_table, image_.gain_table_bytes, &table, &axis);
  gain_axis_ = int8_t(axis);
  if (gain_error_ != GainTableError::None) {
    boot_error_ = BootError::GainTableInvalid;
    return false;
  }
  for (const AxisGains& a : table.axis) {
    if (std::fabs(a.ts - c.ts) > 1e-5f * c.ts) {
      boot_error_ = BootError::GainTablePeriod;
      return false;
    }
  }
  if (image_.mpr.centre == nullptr || image_.mpr.scale == nullptr || image_.mpr.coefficients == nullptr ||
      !motion_.load(c, table, image_.mpr)) {
    boot_error_ = BootError::MprTableInvalid;
    return false;
  }
  return true;
}

void App::set_receive_filters() {
  hal::CanFilter filters[kCommandFilters + DriveMaster::kReceiveFilters];
  size_t n = 0, count = 0;
  const protocol::MessageDef* defs = protocol::message_defs(&count);
  for (size_t i = 0; i < count && n < kCommandFilters; ++i) {
    if (std::strcmp(defs[i].receiver, "CONTROLLER") != 0) continue;
    // The E-stop's own filter is a priority one: no flood on the other identifiers can drop it.
    filters[n++] = hal::CanFilter{defs[i].id, 0x7FF, defs[i].kind == protocol::MessageKind::EStop};
  }
  n += master_.receive_filters(filters + n, DriveMaster::kReceiveFilters);
  // A controller with fewer filters takes everything; poll() sorts it out in software.
  if (bus_.set_filters(filters, n) != hal::CanResult::Ok) bus_.set_filters(nullptr, 0);
}

void App::start(uint64_t now) {
  now = monotonic(now);
  set_receive_filters();
  const bool ok = check_image();
  if (boot_error_ != BootError::ConfigInvalid) ts_us_ = period_us(image_.config);
  supervisor_.boot_checked(boot_error_ != BootError::GainTableInvalid && boot_error_ != BootError::GainTablePeriod,
                           boot_error_ != BootError::ConfigInvalid && boot_error_ != BootError::MprTableInvalid, now);
  if (ok) master_.start(now);
  if (watchdog_ != nullptr) {
    const uint64_t ms = 10 * ts_us_ / 1000;  // ten missed cycles
    watchdog_->start(uint32_t(ms < 50 ? 50 : ms));
  }
  last_tick_us_ = now;
  telemetry_.start(now);
  log_transitions();
}

// --- the cycle ---------------------------------------------------------------------------------

void App::poll(uint64_t now) {
  const uint64_t started = clock_ != nullptr ? clock_->now_us() : 0;
  now = monotonic(now);
  hal::CanFrame f;
  for (int n = 0; n < kMaxFramesPerPoll && bus_.receive(&f) == hal::CanResult::Ok; ++n) {
    if (protocol::is_estop(f)) {  // acted on whether or not it decodes
      estop(now);
      continue;
    }
    const MessageKind kind = protocol::classify(f);
    if (kind == MessageKind::None) {
      master_.on_frame(f, now);  // CANopen traffic of the drives (the master ignores anything else)
    } else {
      act(session_.receive(f, kind, now), now);
    }
  }
  if (clock_ != nullptr) poll_compute_us_ += clock_->now_us() - started;  // counts in the cycle's compute time
}

void App::tick(uint64_t now) {
  const uint64_t started = clock_ != nullptr ? clock_->now_us() : 0;
  now = monotonic(now);

  // 1. The bus and the six drives: bus state, timeouts, SDO steps, heartbeats (the frames came in poll()).
  const hal::CanBusState bus_state = bus_.status().state;
  master_.on_bus_state(bus_state, now);
  const bool off_bus = bus_state == hal::CanBusState::BusOff || bus_state == hal::CanBusState::Stopped;
  if (off_bus && now - last_recover_us_ >= kRecoverEveryUs) {
    bus_.recover();
    last_recover_us_ = now;
  }
  master_.poll(now);
  follow_drive_master(now);

  // 2. The supervising computer: its heartbeat.
  supervise_heartbeat(now);

  // 3. The control period: FK, MPC or PI, eq. 15, the Jacobian, leg set-points; homing, moves, stops.
  if (motion_.control(now, master_, supervisor_)) session_.forget_halves();  // a stream timed out: stopped

  // 4. Fail safe: a latched fault or an E-stop halts every drive (quick stop, zero velocity).
  if (supervisor_.must_halt()) master_.halt();

  // 5. Out to the drives: RPDO1 of each, then SYNC.
  master_.send_commands_and_sync(now);

  // 6. Telemetry (the poses in the operator's coordinates), a finished move's result, statistics, watchdog.
  protocol::MoveResult result;
  if (motion_.take_move_result(&result)) session_.send(result);
  const uint32_t cycle = timing_.cycles;
  if (telemetry_.status_due(cycle, controller_state(supervisor_, motion_.streaming(), motion_.jogging()), fault_code()))
    telemetry_.publish_status(status());
  if (telemetry_.poses_due(cycle))
    telemetry_.publish_poses(now, cycle, motion_.operator_pose(), motion_.operator_reference(), stats());
  end_cycle(now, started);
}

void App::follow_drive_master(uint64_t now) {
  if (master_.state() == MasterState::Fault) {
    supervisor_.fault(Reason::DriveFault, now);
  } else if (supervisor_.state() == SupervisorState::ConfigureDrives && master_.state() == MasterState::Operational) {
    supervisor_.drives_ready(now);
    motion_.restart();
  }
}

bool App::supervisor_heartbeat_ok() const {
  // now_us_ is the latest time seen, and no heartbeat is stamped later than it.
  return session_.heartbeat_ok(now_us_, image_.config.supervisor_heartbeat_timeout_ms);
}

void App::supervise_heartbeat(uint64_t now) {
  // Supervised once the first heartbeat has come: from then on its loss in motion (a move, a stream, a
  // stop) latches a fault; at rest it disarms, so a client that comes and goes (sixdof-ctl) leaves the
  // platform holding, disarmed. Before the first heartbeat the platform homes and holds, but arming is
  // refused (on_mode).
  if (!session_.heartbeat_seen() || supervisor_heartbeat_ok()) return;
  const SupervisorState s = supervisor_.state();
  if (s == SupervisorState::Running || s == SupervisorState::Stopping) {
    supervisor_.fault(Reason::SupervisorHeartbeatLost, now);
  } else if (s == SupervisorState::Idle && supervisor_.armed()) {
    supervisor_.disarm(now);
  }
}

void App::shut_down(uint64_t now) {
  estop(now);
  tick(now);
}

void App::end_cycle(uint64_t now, uint64_t started) {
  if (timing_.cycles > 0) {
    const uint64_t period = now - last_tick_us_;
    timing_.period_us = saturated(period);
    if (2 * period > 3 * ts_us_) ++timing_.overruns;  // a late cycle
  }
  last_tick_us_ = now;
  if (clock_ != nullptr) {
    const uint64_t compute = clock_->now_us() - started + poll_compute_us_;
    poll_compute_us_ = 0;
    timing_.compute_us = saturated(compute);
    if (timing_.compute_us > timing_.max_compute_us) timing_.max_compute_us = timing_.compute_us;
    if (compute > ts_us_) ++timing_.overruns;
  }
  ++timing_.cycles;
  motion_.end_period();
  log_transitions();
  if (watchdog_ != nullptr) watchdog_->kick();
}

CycleStatistics App::stats() const {
  CycleStatistics s = timing_;
  s.fk_iterations = uint8_t(last_cycle().fk_iterations);
  s.fk_cold_starts = motion_.fk_cold_starts();
  s.commands = session_.commands();
  s.rejected = session_.rejected();
  s.telemetry_errors = telemetry_.errors() + session_.send_failures();
  s.bus_load = telemetry_.bus_load();
  return s;
}

protocol::Status App::status() const {
  const SupervisorState s = supervisor_.state();
  protocol::Status m;
  m.state = controller_state(supervisor_, motion_.streaming(), motion_.jogging());
  m.fault = fault_code();
  m.controller =
      motion_.controller() == ControllerKind::Mpc ? protocol::ControllerType::Mpc : protocol::ControllerType::Pi;
  m.drives_enabled = master_.state() == MasterState::Operational && !master_.halted();
  m.move_active = s == SupervisorState::Homing || s == SupervisorState::Running || s == SupervisorState::Stopping;
  m.in_position = motion_.in_position();
  m.limit_active = last_cycle().saturated != 0 || last_cycle().leg_speed_limited;
  m.heartbeat_ok = supervisor_heartbeat_ok();
  m.move_id = last_move_id_;  // the last executed move, kept across homing and resets: a new one must be ahead

  m.fault_node = fault_node();
  return m;
}

uint8_t App::fault_node() const {
  const int8_t d = master_.fault().drive;
  if (supervisor_.state() != SupervisorState::Fault || supervisor_.reason() != Reason::DriveFault || d < 0) return 0;
  return image_.config.node_id[d];
}

void App::log_transitions() {
  if (log_ == nullptr || supervisor_.transitions() == logged_transitions_) return;
  logged_transitions_ = supervisor_.transitions();
  const Transition& t = supervisor_.last_transition();
  hal::LogEvent e;
  e.time_us = t.time_us;
  e.source = "supervisor";
  e.from = to_string(t.from);
  e.to = to_string(t.to);
  e.reason = to_string(t.reason);
  if (boot_error_ == BootError::GainTableInvalid) {  // why the table was refused (an old version: regenerate it)
    // Which axis record, when it is one: "gain_table.roll: its rows do not stabilise …".
    static const char* const where[7] = {"gain_table",      "gain_table.x",     "gain_table.y",  "gain_table.z",
                                         "gain_table.roll", "gain_table.pitch", "gain_table.yaw"};
    e.detail_name = where[gain_axis_ >= 0 && gain_axis_ < 6 ? gain_axis_ + 1 : 0];
    e.detail = to_string(gain_error_);
  } else if (boot_error_ != BootError::None) {
    e.detail_name = "boot";
    e.detail = to_string(boot_error_);
  } else if (t.to == SupervisorState::Fault && t.reason == Reason::DriveFault) {
    e.detail_name = "master";
    e.detail = to_string(master_.fault().fault);
    e.node = fault_node();
  }
  log_->log(e);
}

// --- the commands (decoded and paired by the session) ------------------------------------------------

void App::act(const Command& c, uint64_t now) {
  switch (c.kind) {
    case Command::Kind::Mode:
      return session_.acknowledge(c.id, on_mode(c.mode, now), c.mode.counter);
    case Command::Kind::Move:
      return session_.acknowledge(c.id, on_move(c.execute, now), c.execute.move_id);
    case Command::Kind::Check:
      return on_check(c.execute, now);
    case Command::Kind::Stream: {
      const AckReason reason = on_stream(c.setpoint, now);
      if (reason != AckReason::None) session_.acknowledge(c.id, reason, c.sequence);  // streams: refusals only
      return;
    }
    case Command::Kind::Jog:
      return on_jog(c.id, c.jog, now);
    case Command::Kind::FramePosition: {
      const protocol::FrameSetPosition& f = c.frame_position;
      const AckReason r = motion_.set_frame(f.frame, false, Vector3<float>(f.x, f.y, f.z), at_rest(), now);
      return session_.acknowledge(c.id, r, uint8_t(f.frame));
    }
    case Command::Kind::FrameOrientation: {
      const protocol::FrameSetOrientation& f = c.frame_orientation;
      const AckReason r = motion_.set_frame(f.frame, true, Vector3<float>(f.roll, f.pitch, f.yaw), at_rest(), now);
      return session_.acknowledge(c.id, r, uint8_t(f.frame));
    }
    case Command::Kind::SoftLimits: {
      const protocol::SoftLimitSet& l = c.limits;
      return session_.acknowledge(c.id, motion_.set_soft_limits(l.axis, l.lower, l.upper, at_rest()), l.axis);
    }
    case Command::Kind::Query:
      session_.acknowledge(c.id, AckReason::None, c.query.tag);
      return report(c.query.item);
    case Command::Kind::None:
      return;
  }
}

bool App::at_rest() const {
  const SupervisorState s = supervisor_.state();
  return s != SupervisorState::Homing && s != SupervisorState::Running && s != SupervisorState::Stopping;
}

void App::report(protocol::QueryItem item) {
  using protocol::FrameId;
  using protocol::QueryItem;
  const OperatorFrames<float>& f = motion_.frames();
  switch (item) {
    case QueryItem::WorkFrame:
    case QueryItem::ToolFrame: {
      const bool work = item == QueryItem::WorkFrame;
      const Vector6<float>& p = work ? f.work() : f.tool();
      const FrameId id = work ? FrameId::Work : FrameId::Tool;
      session_.send(protocol::FrameReportPosition{id, p(0), p(1), p(2)});
      return session_.send(protocol::FrameReportOrientation{id, p(3), p(4), p(5)});
    }
    case QueryItem::Pivot:
      return session_.send(protocol::FrameReportPosition{FrameId::Pivot, f.pivot()(0), f.pivot()(1), f.pivot()(2)});
    case QueryItem::SoftLimits:
      for (int i = 0; i < kAxes; ++i)
        session_.send(protocol::SoftLimitReport{uint8_t(i), motion_.soft_lower()(i), motion_.soft_upper()(i)});
      return;
    case QueryItem::LegLengths: {
      protocol::LegLengths123 a;
      protocol::LegLengths456 b;
      for (int i = 0; i < 3; ++i) {
        a.leg[i] = master_.leg_length(i);
        b.leg[i] = master_.leg_length(3 + i);
      }
      session_.send(a);
      return session_.send(b);
    }
    case QueryItem::DriveStates: {
      protocol::DriveStates d;
      for (int i = 0; i < kDrives; ++i) d.drive[i] = static_cast<protocol::DriveState402>(master_.drive_state(i));
      return session_.send(d);
    }
  }
}

AckReason App::on_mode(const protocol::ModeCommand& m, uint64_t now) {
  using protocol::ModeCommandCode;
  const SupervisorState s = supervisor_.state();
  switch (m.command) {
    case ModeCommandCode::Arm:
      if (!supervisor_heartbeat_ok()) return AckReason::WrongState;  // not without a live supervisor
      return refusal_reason(supervisor_.arm(now));
    case ModeCommandCode::Disarm:
      return refusal_reason(supervisor_.disarm(now));
    case ModeCommandCode::ResetFault:
      if (supervisor_.reset(now) != Refusal::None) return AckReason::WrongState;
      master_.reset(now);  // bring-up from boot-up, then homing again
      motion_.restart();
      session_.forget_halves();
      return AckReason::None;
    case ModeCommandCode::SelectMpc:
    case ModeCommandCode::SelectPi:
      if (s == SupervisorState::Homing || s == SupervisorState::Running || s == SupervisorState::Stopping)
        return AckReason::Busy;
      motion_.select(m.command == ModeCommandCode::SelectMpc ? ControllerKind::Mpc : ControllerKind::Pi,
                     s == SupervisorState::Idle, now);
      return AckReason::None;
    case ModeCommandCode::Stop:
      return refusal_reason(stop_motion(Reason::StopCommanded, now));
  }
  return AckReason::UnknownCommand;
}

AckReason App::move_preconditions(const protocol::MoveExecute& m, Vector6<float>* target) const {
  // A move may start from Idle (armed, supervised) or re-target a running move; a stream, a jog or a stop
  // is not interrupted by one.
  const SupervisorState s = supervisor_.state();
  const bool running = s == SupervisorState::Running;
  if (s == SupervisorState::Stopping || (running && (motion_.streaming() || motion_.jogging()))) return AckReason::Busy;
  if ((s != SupervisorState::Idle && !running) || !supervisor_.armed() || !supervisor_heartbeat_ok())
    return AckReason::WrongState;
  // A move's id must be ahead of the last executed one (8-bit serial-number arithmetic, RFC 1982: up to
  // 127 ahead), so neither a replayed Execute nor the three frames of an earlier move replayed later start
  // it again (README "Who can command the platform").
  if (moved_ && (m.move_id == last_move_id_ || uint8_t(m.move_id - last_move_id_) >= 128))
    return AckReason::MoveIdMismatch;
  if (!session_.target(m.move_id, target)) return AckReason::MoveIdMismatch;
  return AckReason::None;
}

void App::on_check(const protocol::MoveExecute& m, uint64_t now) {
  Vector6<float> target;
  PoseCheck c;
  c.reason = move_preconditions(m, &target);
  if (c.reason == AckReason::None) c = motion_.check(target, m, now, supervisor_);
  session_.send(protocol::CheckResult{m.move_id, c.reason == AckReason::None, c.reason, c.limit, c.index, c.fraction});
}

void App::on_jog(uint32_t id, const protocol::JogCommand& j, uint64_t now) {
  const SupervisorState s = supervisor_.state();
  const bool jogging = s == SupervisorState::Running && motion_.jogging();
  AckReason reason = AckReason::None;
  if (jogging) {
    if (j.counter == last_jog_counter_) return;  // a repeated frame (a stuck sender) does not renew the deadman
  } else if (s == SupervisorState::Running || s == SupervisorState::Stopping) {
    reason = AckReason::Busy;
  } else if (s != SupervisorState::Idle || !supervisor_.armed() || !supervisor_heartbeat_ok()) {
    reason = AckReason::WrongState;
  }
  if (reason == AckReason::None) reason = motion_.jog(j, now, supervisor_);
  if (reason == AckReason::None) last_jog_counter_ = j.counter;
  if (reason != AckReason::None || !jogging) session_.acknowledge(id, reason, j.counter);  // refusals, and the start
}

AckReason App::on_move(const protocol::MoveExecute& m, uint64_t now) {
  Vector6<float> target;
  const AckReason ready = move_preconditions(m, &target);
  if (ready != AckReason::None) return ready;
  const AckReason reason = motion_.move(target, m, now, supervisor_);
  if (reason == AckReason::None) {
    session_.use_target();  // a target is executed once
    moved_ = true;
    last_move_id_ = m.move_id;
  }
  return reason;
}

AckReason App::on_stream(const Vector6<float>& setpoint, uint64_t now) {
  const SupervisorState s = supervisor_.state();
  if ((s == SupervisorState::Running && !motion_.streaming()) || s == SupervisorState::Stopping) return AckReason::Busy;
  if ((s != SupervisorState::Idle && s != SupervisorState::Running) || !supervisor_.armed() ||
      !supervisor_heartbeat_ok())
    return AckReason::WrongState;
  return motion_.stream(setpoint, now, supervisor_);
}

Refusal App::stop_motion(Reason reason, uint64_t now) {
  const bool running = supervisor_.state() == SupervisorState::Running;
  const Refusal r = motion_.stop(reason, now, supervisor_);
  if (running && r == Refusal::None) session_.forget_halves();
  return r;
}

void App::estop(uint64_t now) {
  supervisor_.estop(now);
  master_.halt();  // at once, not at the next tick
  motion_.end_stream();
  session_.forget_halves();
}

}  // namespace sixdof
