// The control cycle of DESIGN §3, top to bottom: App::tick(). The protocol's
// commands are in app_commands.cpp, the telemetry in app_telemetry.cpp.
#include "firmware/app.hpp"

#include <cmath>
#include <cstdio>

namespace sixdof {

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
  return m;
}

ControllerSettings<float> controller_settings(const FirmwareConfig& c, const GainTable& table) {
  ControllerSettings<float> s;
  s.ts = float(c.ts);
  s.kind = ControllerKind::Mpc;
  s.law = VelocityLaw::Paper;
  s.max_leg_velocity = float(c.max_leg_velocity);
  for (int i = 0; i < kAxes; ++i) {
    s.limits[i] = CommandLimits<float>{float(c.max_velocity[i]), float(c.max_acceleration[i])};
    s.mpc[i] = table.axis[i].row;
    s.pi[i] = PiGains<float>{float(c.pi_kp[i]), float(c.pi_ki[i])};
  }
  return s;
}

namespace {

bool all_below(const Vector6<float>& v, float linear, float angular) {
  for (int i = 0; i < kAxes; ++i) {
    if (!(std::fabs(v(i)) <= (i < 3 ? linear : angular))) return false;
  }
  return true;
}

}  // namespace

App::App(hal::CanBus& bus, const AppImage& image, const hal::Clock* clock, hal::Watchdog* watchdog, hal::LogSink* log)
    : image_(image),
      bus_(bus),
      clock_(clock),
      watchdog_(watchdog),
      log_(log),
      master_(bus_, drive_master_config(image.config)) {}

// --- start -------------------------------------------------------------------------------------

bool App::check_image() {
  const FirmwareConfig& c = image_.config;
  config_error_ = validate(c);
  if (config_error_ != FirmwareConfigError::None) {
    boot_error_ = BootError::ConfigInvalid;
    return false;
  }
  GainTable table;
  gain_error_ = image_.gain_table == nullptr ? GainTableError::BadSize
                                             : parse_gain_table(image_.gain_table, image_.gain_table_bytes, &table);
  if (gain_error_ != GainTableError::None) {
    boot_error_ = BootError::GainTableInvalid;
    return false;
  }
  for (const AxisGains& a : table.axis) {
    if (std::fabs(double(a.ts) - c.ts) > 1e-5 * c.ts) {
      boot_error_ = BootError::GainTablePeriod;
      return false;
    }
  }
  if (image_.mpr.centre == nullptr || image_.mpr.scale == nullptr || image_.mpr.coefficients == nullptr ||
      !seed_.load(image_.mpr)) {
    boot_error_ = BootError::MprTableInvalid;
    return false;
  }
  geometry_ = geometry(c).cast<float>();
  settings_ = controller_settings(c, table);
  return true;
}

void App::start(uint64_t now) {
  now = monotonic(now);
  const bool ok = check_image();
  if (config_error_ == FirmwareConfigError::None) ts_us_ = uint64_t(std::llround(image_.config.ts * 1e6));
  supervisor_.boot_checked(boot_error_ != BootError::GainTableInvalid && boot_error_ != BootError::GainTablePeriod,
                           boot_error_ != BootError::ConfigInvalid && boot_error_ != BootError::MprTableInvalid, now);
  if (ok) master_.start(now);
  if (watchdog_ != nullptr) {
    const uint64_t ms = 10 * ts_us_ / 1000;  // ten missed cycles
    watchdog_->start(uint32_t(ms < 50 ? 50 : ms));
  }
  last_tick_us_ = now;
  telemetry_window_start_us_ = now;
  log_transitions();
}

// --- the cycle ---------------------------------------------------------------------------------

void App::tick(uint64_t now) {
  const uint64_t started = clock_ != nullptr ? clock_->now_us() : 0;
  now = monotonic(now);

  // 1. The bus and the six drives: bus state, timeouts, SDO steps, heartbeats (the frames came in poll()).
  const hal::CanBusState bus_state = bus_.state();
  master_.on_bus_state(bus_state, now);
  if (bus_state == hal::CanBusState::BusOff && now - last_recover_us_ >= 100000) {
    bus_.recover();  // at most every 100 ms; the master's BusOff fault stays latched until reset
    last_recover_us_ = now;
  }
  master_.poll(now);
  follow_drive_master(now);

  // 2. The supervising computer: its heartbeat.
  supervise_heartbeat(now);

  // 3. The control period: FK, MPC or PI, eq. 15, the Jacobian, leg set-points; homing, moves, stops.
  control(now);

  // 4. Fail safe: a latched fault or an E-stop halts every drive (quick stop, zero velocity).
  if (supervisor_.must_halt()) master_.halt();

  // 5. Out to the drives: RPDO1 of each, then SYNC.
  master_.send_commands_and_sync(now);

  // 6. Telemetry, statistics, watchdog.
  send_telemetry(now);
  end_cycle(now, started);
}

void App::follow_drive_master(uint64_t now) {
  if (master_.state() == MasterState::Fault) {
    supervisor_.fault(Reason::DriveFault, now);
  } else if (supervisor_.state() == SupervisorState::ConfigureDrives && master_.state() == MasterState::Operational) {
    supervisor_.drives_ready(now);
    homing_started_ = false;
  }
}

bool App::supervisor_heartbeat_ok() const {
  const uint32_t timeout_ms = image_.config.supervisor_heartbeat_timeout_ms;
  // now_us_ is the latest time seen, and no heartbeat is stamped later than it.
  return timeout_ms == 0 || (heartbeat_seen_ && now_us_ - last_heartbeat_us_ <= uint64_t(timeout_ms) * 1000);
}

void App::supervise_heartbeat(uint64_t now) {
  // Supervised once the first heartbeat has come: from then on its loss stops any motion and latches.
  // Before it, the platform homes and holds, but arming is refused (app_commands.cpp).
  if (heartbeat_seen_ && !supervisor_heartbeat_ok() && supervisor_.motion_allowed())
    supervisor_.fault(Reason::SupervisorHeartbeatLost, now);
}

void App::control(uint64_t now) {
  const bool drives_ready = master_.state() == MasterState::Operational && !master_.halted();
  if (!supervisor_.motion_allowed() || !drives_ready) {
    for (int i = 0; i < kDrives; ++i) master_.set_leg_velocity(i, 0.0);
    in_position_ = false;  // Status reports nothing stale while nothing is controlled
    cycle_.saturated = 0;
    cycle_.leg_speed_limited = false;
    return;
  }
  // A cycle without every TPDO1 repeats the previous set-points; the master faults at the second.
  if (!master_.feedback_complete()) return;
  Vector6<float> lengths, rates;
  for (int i = 0; i < kDrives; ++i) {
    lengths(i) = float(master_.leg_length(i));
    rates(i) = float(master_.leg_velocity(i));
  }
  if (supervisor_.state() == SupervisorState::Homing && !homing_started_) {
    start_homing(lengths, now);
    if (!supervisor_.motion_allowed()) return;
  }

  cycle_ = controller_.step(settings_, lengths, rates, motion_time(now));
  stats_.fk_iterations = uint8_t(cycle_.fk_iterations);
  if (cycle_.fk_cold_start) ++stats_.fk_cold_starts;
  if (cycle_.status != CycleStatus::Ok) {  // the controller commanded zero: stop and latch
    supervisor_.fault(cycle_.status == CycleStatus::FkFailed ? Reason::FkFailed : Reason::SingularPose, now);
    for (int i = 0; i < kDrives; ++i) master_.set_leg_velocity(i, 0.0);
    return;
  }
  for (int i = 0; i < kDrives; ++i) master_.set_leg_velocity(i, double(cycle_.leg_velocity(i)));
  track_progress(now);
}

void App::start_homing(const Vector6<float>& lengths, uint64_t now) {
  homing_started_ = true;
  // Where is the platform? A cold start: the MPR seed, then Newton–Raphson.
  const FkResult<float> fk = forward_kinematics(geometry_, lengths, seed_(lengths), settings_.fk);
  if (!fk.converged) return supervisor_.fault(Reason::FkFailed, now);
  controller_.reset(geometry_, &seed_, fk.pose);
  const float k = float(image_.config.homing_speed);
  const auto limits = planning_limits(image_.config, k, k, k);
  Trajectory<float> path;
  if (path.plan(fk.pose, geometry_.home, limits, ProfileShape::Trapezoidal) != PlanError::None ||
      check_path(path, false) != protocol::AckReason::None) {
    return supervisor_.homing_finished(false, now);
  }
  controller_.follow(path, 0.0f);
  target_ = geometry_.home;
  move_id_ = 0;
  begin_motion(now);
}

void App::track_progress(uint64_t now) {
  constexpr MotionTolerances tol{};
  in_position_ =
      all_below(cycle_.pose - target_, tol.position, tol.angle) && all_below(cycle_.pose_rate, tol.velocity, tol.rate);
  const float t = motion_time(now);
  const float end = controller_.trajectory().duration();
  const bool planned_end = t >= end && (in_position_ || t > end + tol.settle_s);
  switch (supervisor_.state()) {
    case SupervisorState::Homing:
      if (t >= end && in_position_) {
        supervisor_.homing_finished(true, now);
        controller_.hold(target_);  // Idle: hold home; restart the clock so it never grows large
        begin_motion(now);
      } else if (t > end + tol.settle_s) {
        supervisor_.homing_finished(false, now);
      }
      break;
    case SupervisorState::Running:
      if (streaming_) {
        if (double(now - last_setpoint_us_) * 1e-6 > double(tol.stream_timeout_s))
          stop_motion(Reason::StreamTimeout, now);
      } else if (planned_end) {
        supervisor_.move_finished(now);
        controller_.hold(target_);  // Idle: hold the target; restart the clock so it never grows large
        begin_motion(now);
      }
      break;
    case SupervisorState::Stopping:
      rest_cycles_ = all_below(cycle_.pose_rate, tol.velocity, tol.rate) ? rest_cycles_ + 1 : 0;
      if (rest_cycles_ >= 5 || t > tol.settle_s) {  // at rest, or holding the stop pose for settle_s
        supervisor_.stopped(now);
        streaming_ = false;
      }
      break;
    default:
      break;
  }
}

void App::end_cycle(uint64_t now, uint64_t started) {
  if (stats_.cycles > 0) {
    const uint64_t period = now - last_tick_us_;
    stats_.period_us = uint32_t(period > 0xFFFFFFFFu ? 0xFFFFFFFFu : period);
    if (2 * period > 3 * ts_us_) ++stats_.overruns;  // a late cycle
  }
  last_tick_us_ = now;
  if (clock_ != nullptr) {
    const uint64_t compute = clock_->now_us() - started + poll_compute_us_;
    poll_compute_us_ = 0;
    stats_.compute_us = uint32_t(compute > 0xFFFFFFFFu ? 0xFFFFFFFFu : compute);
    if (stats_.compute_us > stats_.max_compute_us) stats_.max_compute_us = stats_.compute_us;
    if (compute > ts_us_) ++stats_.overruns;
  }
  ++stats_.cycles;
  setpoint_since_tick_ = false;
  log_transitions();
  if (watchdog_ != nullptr) watchdog_->kick();
}

void App::log_transitions() {
  if (log_ == nullptr || supervisor_.transitions() == logged_transitions_) return;
  logged_transitions_ = supervisor_.transitions();
  const Transition& t = supervisor_.last_transition();
  char line[128];
  const int n = std::snprintf(
      line, sizeof line, "%lu.%06lu supervisor %s -> %s (%s)%s%s", static_cast<unsigned long>(t.time_us / 1000000),
      static_cast<unsigned long>(t.time_us % 1000000), to_string(t.from), to_string(t.to), to_string(t.reason),
      boot_error_ != BootError::None ? " boot: " : "", boot_error_ != BootError::None ? to_string(boot_error_) : "");
  if (n > 0) log_->write(line, size_t(n) < sizeof line ? size_t(n) : sizeof line - 1);
}

// --- the metered bus ---------------------------------------------------------------------------

hal::CanResult App::MeteredBus::send(const hal::CanFrame& f) {
  const hal::CanResult r = inner_.send(f);
  if (r == hal::CanResult::Ok) bits_ += can_frame_bits(f.dlc);
  return r;
}

hal::CanResult App::MeteredBus::receive(hal::CanFrame* f) {
  const hal::CanResult r = inner_.receive(f);
  if (r == hal::CanResult::Ok) bits_ += can_frame_bits(f->dlc);
  return r;
}

uint32_t App::MeteredBus::take_bits() {
  const uint32_t b = bits_;
  bits_ = 0;
  return b;
}

}  // namespace sixdof
