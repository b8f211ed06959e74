#include "tools/ctl/client.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace sixdof {

using protocol::ControllerState;
using protocol::MessageKind;
using protocol::ModeCommandCode;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = 180.0 / kPi;
constexpr const char* kAxisNames[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
/// Display scale: mm for positions, degrees for angles.
double shown(int axis, double si) { return axis < 3 ? si * 1e3 : si * kDeg; }
double from_shown(int axis, double v) { return axis < 3 ? v * 1e-3 : v / kDeg; }
/// An axis as a person reads it, at the telemetry's resolution (1 µm, 1 µrad): mm with 3 decimals,
/// degrees with 5 (0.17 µrad); `extra` more digits for an error.
std::string fixed_shown(int axis, double si, int extra = 0) {
  std::ostringstream o;
  o << std::fixed << std::setprecision((axis < 3 ? 3 : 5) + extra) << shown(axis, si);
  return o.str();
}

const char* state_name(ControllerState s) { return protocol::value_name(MessageKind::Status, "State", int32_t(s)); }
const char* fault_name(protocol::FaultCode f) {
  return protocol::value_name(MessageKind::Status, "FaultCode", int32_t(f));
}
const char* reason_name(protocol::AckReason r) {
  return protocol::value_name(MessageKind::CommandAck, "Reason", int32_t(r));
}

const char* outcome_name(protocol::MoveOutcome o) {
  return protocol::value_name(MessageKind::MoveResult, "Outcome", int32_t(o));
}
const char* limit_name(protocol::LimitKind l) { return protocol::value_name(MessageKind::CheckResult, "Limit", int32_t(l)); }
const char* drive_state_name(protocol::DriveState402 d) {
  return protocol::value_name(MessageKind::DriveStates, "Drive1", int32_t(d));
}

/// Move id `a` is after `b` (8-bit serial numbers, as the controller compares them).
bool later(uint8_t a, uint8_t b) { return a != b && uint8_t(a - b) < 128; }

bool at_rest(const protocol::Status& s) {
  return s.state == ControllerState::Armed || s.state == ControllerState::Disarmed;
}

}  // namespace

std::vector<StreamPoint> read_stream_csv(std::istream& in, const std::string& name) {
  std::vector<StreamPoint> points;
  std::string line;
  int number = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    const std::string where = name + ":" + std::to_string(number) + ": ";
    if (!header) {
      if (line != "t,x,y,z,roll,pitch,yaw")
        throw std::invalid_argument(where + "the header must be t,x,y,z,roll,pitch,yaw (s, mm, deg)");
      header = true;
      continue;
    }
    std::istringstream row(line);
    StreamPoint p;
    double v[7];
    if (std::count(line.begin(), line.end(), ',') != 6) throw std::invalid_argument(where + "7 columns expected");
    for (int i = 0; i < 7; ++i) {
      std::string cell;
      if (!std::getline(row, cell, ',')) throw std::invalid_argument(where + "7 columns expected");
      size_t used = 0;
      try {
        v[i] = std::stod(cell, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != cell.size() || !std::isfinite(v[i]))
        throw std::invalid_argument(where + "column " + std::to_string(i + 1) + " \"" + cell + "\" is not a number");
    }
    std::string extra;
    if (std::getline(row, extra, ',')) throw std::invalid_argument(where + "7 columns expected");
    p.t = v[0];
    for (int i = 0; i < 6; ++i) p.pose[i] = from_shown(i, v[i + 1]);
    if (p.t < 0 || (!points.empty() && p.t <= points.back().t))
      throw std::invalid_argument(where + "times must start at 0 or later and increase");
    points.push_back(p);
  }
  if (!header) throw std::invalid_argument(name + ": no header line (t,x,y,z,roll,pitch,yaw)");
  if (points.empty()) throw std::invalid_argument(name + ": no set-points");
  return points;
}

std::vector<JogKey> read_jog_script(std::istream& in, const std::string& name) {
  std::vector<JogKey> keys;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    const std::string where = name + ":" + std::to_string(number) + ": ";
    std::istringstream row(line);
    std::string t_text, key_text, extra;
    if (!(row >> t_text >> key_text) || (row >> extra))
      throw std::invalid_argument(where + "`T KEY` expected (seconds, a key or space or quit)");
    JogKey k;
    size_t used = 0;
    try {
      k.t = std::stod(t_text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != t_text.size() || !std::isfinite(k.t) || k.t < 0)
      throw std::invalid_argument(where + "\"" + t_text + "\" is not a time in seconds from 0");
    if (!keys.empty() && k.t < keys.back().t) throw std::invalid_argument(where + "times must not decrease");
    if (key_text == "space") {
      k.key = ' ';
    } else if (key_text == "quit") {
      k.key = 'q';
    } else if (key_text.size() == 1 && std::isprint(static_cast<unsigned char>(key_text[0]))) {
      k.key = key_text[0];
    } else {
      throw std::invalid_argument(where + "\"" + key_text + "\" is not a key (one character, space or quit)");
    }
    keys.push_back(k);
  }
  if (keys.empty()) throw std::invalid_argument(name + ": no key events");
  return keys;
}

bool ScriptKeys::next(double t, char* key) {
  if (next_ >= keys_.size() || keys_[next_].t > t) return false;
  *key = keys_[next_++].key;
  return true;
}

namespace {
/// The jog keys: axis k is jogged minus by kJogMinus[k], plus by kJogPlus[k].
constexpr char kJogMinus[6] = {'a', 's', 'f', 'j', 'k', 'u'};
constexpr char kJogPlus[6] = {'d', 'w', 'r', 'l', 'i', 'o'};
}  // namespace

JogKeys::Effect JogKeys::press(char key, uint64_t now_us) {
  const char k = char(std::tolower(static_cast<unsigned char>(key)));
  for (int i = 0; i < 6; ++i) {
    if (k != kJogMinus[i] && k != kJogPlus[i]) continue;
    const int d = k == kJogPlus[i] ? 1 : -1;
    const bool changed = direction_[i] != d;
    direction_[i] = d;
    pressed_us_[i] = now_us;
    return changed ? Effect::Changed : Effect::None;
  }
  if (k == ' ') {
    const bool was = moving();
    stop_all();
    return was ? Effect::Changed : Effect::None;
  }
  if (k >= '0' && k <= '9') {
    const double s = k == '0' ? 1.0 : double(k - '0') / 10.0;
    const bool changed = s != speed_;
    speed_ = s;
    return changed ? Effect::Changed : Effect::None;
  }
  if (k == 't') {  // the velocities are in the frame's axes: a change of frame stops first
    stop_all();
    frame_ = frame_ == protocol::JogFrame::Work ? protocol::JogFrame::Tool : protocol::JogFrame::Work;
    return Effect::Changed;
  }
  if (k == 'q' || k == '\033' || k == '\003' || k == '\004') return Effect::Quit;  // q, Esc, Ctrl-C, Ctrl-D
  return Effect::Unknown;
}

bool JogKeys::expire(uint64_t now_us) {
  bool changed = false;
  for (int i = 0; i < 6; ++i) {
    if (direction_[i] != 0 && now_us - pressed_us_[i] > kReleaseUs) {
      direction_[i] = 0;
      changed = true;
    }
  }
  return changed;
}

bool JogKeys::moving() const {
  return std::any_of(direction_, direction_ + 6, [](int d) { return d != 0; });
}

protocol::JogCommand JogKeys::command(uint8_t counter) const {
  protocol::JogCommand j;
  for (int i = 0; i < 6; ++i) j.velocity[i] = float(direction_[i] * speed_);
  j.frame = frame_;
  j.counter = counter;
  return j;
}

std::string JogKeys::describe() const {
  std::ostringstream o;
  o << "jog";
  for (int i = 0; i < 6; ++i) {
    if (direction_[i] != 0) o << " " << (direction_[i] > 0 ? "+" : "-") << kAxisNames[i];
  }
  if (!moving()) o << " -";
  o << ", speed " << std::setprecision(3) << speed_ << ", frame "
    << (frame_ == protocol::JogFrame::Work ? "work" : "tool");
  return o.str();
}

Client::Client(hal::CanBus& bus, Pump pump, std::ostream& out, std::ostream& err, bool terminal)
    : node_(bus), pump_(std::move(pump)), out_(out), err_(err), terminal_(terminal) {
  node_.listener = this;
}

void Client::on_telemetry(const sim::TelemetryRow& r) {
  last_row_ = r;
  ++rows_;
  if (on_row_) on_row_(r);
}

void Client::on_ack(const protocol::CommandAck& a) {
  if (a.acked_id == protocol::kIdJogCommand && !a.accepted) jog_refusal_ = a;
}

void Client::on_frame(const hal::CanFrame& f) {
  protocol::MoveResult r;
  if (watched_ >= 0 && protocol::classify(f) == MessageKind::MoveResult && protocol::decode(f, &r) == protocol::Result::Ok &&
      r.move_id == watched_) {
    result_ = r;
    have_result_ = true;
  }
}

std::string Client::pose_text() const {
  std::ostringstream o;
  for (int i = 0; i < 6; ++i) o << (i > 0 ? " " : "") << kAxisNames[i] << " " << fixed_shown(i, last_row_.actual[i]);
  o << " (mm, deg)";
  return o.str();
}

bool Client::pump(uint64_t* now) {
  if (!pump_(now)) return false;
  now_ = *now;
  return true;
}

bool Client::wait(const std::function<bool()>& done, uint64_t timeout_us) {
  const uint64_t start = now_;
  uint64_t t = now_;
  while (!done()) {
    if (!pump(&t) || t - start > timeout_us) return false;
  }
  return true;
}

int Client::connect() {
  // The heartbeat goes out at the first pump; the controller is there when a Status says it heard it.
  uint64_t t = 0;
  if (!pump(&t)) return exit_code::kTimeout;
  const uint32_t before = node_.statuses();
  if (!wait([&] { return node_.statuses() > before && node_.last_status().heartbeat_ok; }, answer_timeout_us)) {
    err_ << "sixdof-ctl: no controller answered on the bus"
         << (node_.statuses() > before ? " (its Status does not report our heartbeat)" : "") << "\n";
    return exit_code::kTimeout;
  }
  return exit_code::kDone;
}

bool Client::faulted() const {
  const ControllerState s = node_.last_status().state;
  return s == ControllerState::Fault || s == ControllerState::EStop;
}

int Client::fault_exit(const char* during) {
  const protocol::Status& s = node_.last_status();
  err_ << "sixdof-ctl: " << during << ": controller in " << state_name(s.state) << ", fault " << fault_name(s.fault)
       << " (" << int(s.fault) << ")";
  if (s.fault_node != 0) err_ << " on node " << int(s.fault_node);
  err_ << "\n";
  return exit_code::kFault;
}

std::string Client::describe(const protocol::Status& s) const {
  std::ostringstream o;
  o << "state " << state_name(s.state) << ", fault " << fault_name(s.fault) << ", controller "
    << (s.controller == protocol::ControllerType::Mpc ? "mpc" : "pi") << ", drives "
    << (s.drives_enabled ? "enabled" : "disabled") << (s.move_active ? ", moving" : "")
    << (s.in_position ? ", in position" : "") << (s.limit_active ? ", limit active" : "");
  if (s.fault_node != 0) o << ", fault node " << int(s.fault_node);
  return o.str();
}

int Client::command(const hal::CanFrame& f, uint8_t tag) {
  const uint32_t serial = node_.acks();
  if (!node_.send(f)) {
    err_ << "sixdof-ctl: the bus did not take the frame\n";
    return exit_code::kTimeout;
  }
  protocol::CommandAck ack;
  const bool answered = wait(
      [&] {
        ack = node_.ack_after(serial, f.id);
        return ack.acked_id == f.id && ack.tag == tag;
      },
      answer_timeout_us);
  if (!answered) {
    err_ << "sixdof-ctl: no answer to 0x" << std::hex << f.id << std::dec << "\n";
    return exit_code::kTimeout;
  }
  if (!ack.accepted) {
    err_ << "sixdof-ctl: refused: " << reason_name(ack.reason) << " (" << int(ack.reason) << "); "
         << describe(node_.last_status()) << "\n";
    return exit_code::kRefused;
  }
  return exit_code::kDone;
}

int Client::status() {
  if (const int c = connect()) return c;
  const uint32_t before = rows_;
  wait([&] { return rows_ > before; }, 300000);  // a pose, when telemetry runs
  out_ << describe(node_.last_status()) << "\n";
  if (rows_ > before) {
    out_ << "pose";
    for (int i = 0; i < 6; ++i) out_ << " " << kAxisNames[i] << " " << fixed_shown(i, last_row_.actual[i]);
    out_ << " (mm, deg)\n";
  }
  return faulted() ? exit_code::kFault : exit_code::kDone;
}

int Client::mode(ModeCommandCode code) {
  if (const int c = connect()) return c;
  const hal::CanFrame f = node_.mode_frame(code);
  const int r = command(f, f.data[1]);
  if (r == exit_code::kDone) out_ << describe(node_.last_status()) << "\n";
  return r;
}

int Client::reset() {
  if (const int c = connect()) return c;
  const hal::CanFrame f = node_.mode_frame(ModeCommandCode::ResetFault);
  if (const int r = command(f, f.data[1])) return r;
  // Bring-up and homing: out of the fault, then until the controller is Disarmed (or faults again).
  bool left = false;
  const bool homed = wait(
      [&] {
        left = left || !faulted();
        return left && (faulted() || node_.last_status().state == ControllerState::Disarmed);
      },
      60000000);
  if (homed && faulted()) return fault_exit("reset");
  if (!homed) {
    err_ << "sixdof-ctl: reset: not homed in 60 s (" << describe(node_.last_status()) << ")\n";
    return exit_code::kTimeout;
  }
  out_ << describe(node_.last_status()) << "\n";
  return exit_code::kDone;
}

int Client::estop() {
  // No handshake: the E-stop goes out at once, then the controller's Status confirms it.
  uint64_t t = 0;
  if (!pump(&t)) return exit_code::kTimeout;
  if (!node_.send(protocol::EStop{protocol::EStopReason::SupervisorSoftware, 0})) {
    err_ << "sixdof-ctl: the bus did not take the E-stop frame\n";
    return exit_code::kTimeout;
  }
  if (!wait([&] { return node_.statuses() > 0 && node_.last_status().state == ControllerState::EStop; },
            answer_timeout_us)) {
    err_ << "sixdof-ctl: E-stop sent; no controller confirmed it\n";
    return exit_code::kTimeout;
  }
  out_ << describe(node_.last_status()) << "\n";
  return exit_code::kDone;
}

int Client::silent_exit(const char* during) {
  err_ << "sixdof-ctl: " << during << ": the controller went silent (no Status for " << std::fixed
       << std::setprecision(1) << double(answer_timeout_us) / 1e6 << " s)\n";
  return exit_code::kTimeout;
}

int Client::ready(const char* during) {
  if (const int c = connect()) return c;
  if (faulted()) return fault_exit(during);
  const uint32_t before = rows_;
  if (!wait([&] { return rows_ > before; }, answer_timeout_us)) {
    err_ << "sixdof-ctl: " << during << ": no pose telemetry from the controller\n";
    return exit_code::kTimeout;
  }
  return exit_code::kDone;
}

int Client::arm_if_disarmed() {
  if (node_.last_status().state != ControllerState::Disarmed) return exit_code::kDone;
  const hal::CanFrame arm = node_.mode_frame(ModeCommandCode::Arm);
  return command(arm, arm.data[1]);
}

int Client::latch(const MoveRequest& m, const char* during, uint8_t* id, Vector6<double>* target) {
  if (!(m.speed >= 0.005 && m.speed <= 1)) {
    err_ << "sixdof-ctl: --speed must be 0.005..1\n";
    return exit_code::kUsage;
  }
  if (const int r = ready(during)) return r;
  *target = m.pose;
  if (!m.absolute) {
    for (int i = 0; i < 6; ++i) (*target)[i] += double(last_row_.actual[i]);
  }
  if (const int r = arm_if_disarmed()) return r;  // a move arms the platform first
  // The next move id: Status.MoveId is the last executed move (the running one, when this re-targets it).
  *id = uint8_t(node_.last_status().move_id + 1);
  const Vector6<float> t = target->cast<float>();
  protocol::MoveTargetPosition p{t[0], t[1], t[2], *id};
  protocol::MoveTargetOrientation o{t[3], t[4], t[5], *id};
  hal::CanFrame fp, fo;
  if (protocol::encode(p, &fp) != protocol::Result::Ok || protocol::encode(o, &fo) != protocol::Result::Ok) {
    err_ << "sixdof-ctl: " << during << ": the target is outside the protocol's range (±1 m, ±1.3 rad)\n";
    return exit_code::kUsage;
  }
  if (const int r = command(fp, *id)) return r;
  return command(fo, *id);
}

int Client::move(const MoveRequest& m) {
  uint8_t id = 0;
  Vector6<double> target;
  if (const int r = latch(m, "move", &id, &target)) return r;
  watched_ = id;
  have_result_ = false;
  if (const int r = command(node_.execute_frame(id, float(m.speed), m.profile), id)) return r;

  // Until the move's MoveResult (or, should that frame be lost, a Status at rest with this move done, or
  // with a later move running: re-targeted).
  const uint64_t start = now_;
  uint64_t last_line = 0;
  const bool ended = wait(
      [&] {
        const protocol::Status& s = node_.last_status();
        if (terminal_ && now_ - last_line >= 100000 && rows_ > 0) {
          last_line = now_;
          double d = 0;
          for (int i = 0; i < 3; ++i) d += std::pow(target[i] - double(last_row_.actual[i]), 2);
          out_ << "\r\033[Kmoving " << std::fixed << std::setprecision(1) << double(now_ - start) / 1e6 << " s, "
               << std::setprecision(3) << std::sqrt(d) * 1e3 << " mm to go" << std::flush;
        }
        return have_result_ || faulted() || silent() || later(s.move_id, id) ||
               (s.move_id == id && !s.move_active && at_rest(s));
      },
      move_timeout_us);
  if (terminal_) out_ << "\r\033[K";
  watched_ = -1;
  if (faulted()) return fault_exit("move");
  if (silent()) return silent_exit("move");
  if (!ended) {
    err_ << "sixdof-ctl: move: not finished in " << move_timeout_us / 1000000 << " s\n";
    return exit_code::kTimeout;
  }
  const bool retargeted = have_result_ ? result_.outcome == protocol::MoveOutcome::Retargeted
                                       : later(node_.last_status().move_id, id);
  if (retargeted) {
    // Another client's MoveExecute took the move over; its Status names the new move (the Status after
    // the MoveResult may come a period later).
    wait([&] { return later(node_.last_status().move_id, id); }, answer_timeout_us);
    // (Its MoveResult's errors are the distance from the target it no longer goes to: not printed.)
    out_ << "re-targeted by move " << int(node_.last_status().move_id) << " after " << std::fixed
         << std::setprecision(2) << double(now_ - start) / 1e6 << " s\n";
    return exit_code::kDone;
  }
  // A stopped move brakes on after its MoveResult: until the controller is at rest.
  if (!wait([&] { return faulted() || silent() || (!node_.last_status().move_active && at_rest(node_.last_status())); },
            move_timeout_us)) {
    err_ << "sixdof-ctl: move: not at rest in " << move_timeout_us / 1000000 << " s\n";
    return exit_code::kTimeout;
  }
  if (faulted()) return fault_exit("move");
  if (silent()) return silent_exit("move");
  // The final pose: the next telemetry row after the move ended.
  const uint32_t after = rows_;
  wait([&] { return rows_ > after; }, answer_timeout_us);
  out_ << "done in " << std::fixed << std::setprecision(2) << double(now_ - start) / 1e6 << " s"
       << (node_.last_status().in_position ? ", in position" : ", NOT in position") << "; final error";
  for (int i = 0; i < 6; ++i)
    out_ << " " << kAxisNames[i] << " " << fixed_shown(i, double(last_row_.actual[i]) - target[i], 1);
  out_ << " (mm, deg)\n";
  if (have_result_) {
    out_ << "result " << outcome_name(result_.outcome) << ", position error " << std::setprecision(0)
         << double(result_.position_error) * 1e6 << " µm, orientation error " << double(result_.orientation_error) * 1e6
         << " µrad\n";
  } else {
    out_ << "result not received (no MoveResult from the controller)\n";
  }
  return exit_code::kDone;
}

int Client::check(const MoveRequest& m) {
  uint8_t id = 0;
  Vector6<double> target;
  if (const int r = latch(m, "check", &id, &target)) return r;
  const uint32_t before = node_.reports().checks;
  protocol::MoveCheck c{id, m.profile, float(m.speed), float(m.speed), float(m.speed)};
  if (!node_.send(c)) {
    err_ << "sixdof-ctl: the bus did not take the frame\n";
    return exit_code::kTimeout;
  }
  const protocol::CheckResult& r = node_.reports().check;
  if (!wait([&] { return node_.reports().checks > before && r.move_id == id; }, answer_timeout_us)) {
    err_ << "sixdof-ctl: check: no CheckResult from the controller\n";
    return exit_code::kTimeout;
  }
  if (r.reachable) {
    out_ << "reachable\n";
    return exit_code::kDone;
  }
  out_ << "unreachable: " << reason_name(r.reason);
  if (r.limit != protocol::LimitKind::None) {
    out_ << ": " << limit_name(r.limit);
    if (r.limit == protocol::LimitKind::Leg) {
      out_ << " " << int(r.index) + 1;  // legs 1..6, as the DBC's Leg1..Leg6
    } else if (r.limit != protocol::LimitKind::Singularity && r.index < 6) {
      out_ << " " << kAxisNames[r.index];
    }
    out_ << " at " << std::fixed << std::setprecision(0) << double(r.path_fraction) * 100 << "% of the path";
  }
  out_ << "\n";
  return exit_code::kRefused;
}

int Client::query(protocol::QueryItem item, const std::function<uint32_t()>& count) {
  const uint32_t before = count();
  const uint8_t tag = query_tag_++;
  hal::CanFrame f;
  protocol::encode(protocol::Query{item, tag}, &f);
  if (const int r = command(f, tag)) return r;
  if (!wait([&] { return count() != before; }, answer_timeout_us)) {
    err_ << "sixdof-ctl: no report after the query's ack\n";
    return exit_code::kTimeout;
  }
  return exit_code::kDone;
}

int Client::frame(protocol::FrameId id, const Vector6<double>* value) {
  using protocol::FrameId;
  const bool pivot = id == FrameId::Pivot;
  const char* name = id == FrameId::Work ? "work frame" : (id == FrameId::Tool ? "tool frame" : "pivot");
  const char* in = id == FrameId::Work ? "in the base frame" : "in the platform frame";
  const int axes = pivot ? 3 : 6;
  const auto print = [&](const char* label, const float* v) {
    out_ << label;
    for (int i = 0; i < axes; ++i) out_ << " " << kAxisNames[i] << " " << fixed_shown(i, v[i]);
    out_ << (pivot ? " (mm, " : " (mm, deg; ") << in << ")\n";
  };
  if (value == nullptr) {
    if (const int c = connect()) return c;
    const protocol::QueryItem item = id == FrameId::Work   ? protocol::QueryItem::WorkFrame
                                     : id == FrameId::Tool ? protocol::QueryItem::ToolFrame
                                                           : protocol::QueryItem::Pivot;
    if (const int r = query(item, [&] { return node_.reports().frame_reports; })) return r;
    print(name, node_.reports().frame[int(id)]);
    return exit_code::kDone;
  }
  const Vector6<double>& v = *value;
  protocol::FrameSetPosition p{id, float(v[0]), float(v[1]), float(v[2])};
  protocol::FrameSetOrientation o{id, float(v[3]), float(v[4]), float(v[5])};
  hal::CanFrame fp, fo;
  if (protocol::encode(p, &fp) != protocol::Result::Ok ||
      (!pivot && protocol::encode(o, &fo) != protocol::Result::Ok)) {
    err_ << "sixdof-ctl: " << name << ": outside the protocol's range (±1000 mm, ±74.48 deg)\n";
    return exit_code::kUsage;
  }
  if (const int c = connect()) return c;
  if (const int r = command(fp, uint8_t(id))) return r;
  if (!pivot) {
    if (const int r = command(fo, uint8_t(id))) {
      if (r == exit_code::kRefused) err_ << "sixdof-ctl: " << name << ": its position was set, its orientation not\n";
      return r;
    }
  }
  // What went on the wire (10 µm, 10 µrad steps).
  float sent[6] = {};
  protocol::decode(fp, &p);
  sent[0] = p.x, sent[1] = p.y, sent[2] = p.z;
  if (!pivot) {
    protocol::decode(fo, &o);
    sent[3] = o.roll, sent[4] = o.pitch, sent[5] = o.yaw;
  }
  print((std::string(name) + " set:").c_str(), sent);
  return exit_code::kDone;
}

int Client::limits(int axis, double lower, double upper) {
  const auto print = [&](int i, float lo, float up) {
    out_ << kAxisNames[i] << " " << fixed_shown(i, lo) << " .. " << fixed_shown(i, up) << (i < 3 ? " mm\n" : " deg\n");
  };
  if (axis < 0) {
    if (const int c = connect()) return c;
    if (const int r = query(protocol::QueryItem::SoftLimits, [&] { return node_.reports().limit_reports; })) return r;
    for (int i = 0; i < 6; ++i) print(i, node_.reports().lower[i], node_.reports().upper[i]);
    return exit_code::kDone;
  }
  if (!(lower <= upper)) {
    err_ << "sixdof-ctl: limits: LOWER must not be above UPPER\n";
    return exit_code::kUsage;
  }
  protocol::SoftLimitSet l{uint8_t(axis), float(lower), float(upper)};
  hal::CanFrame f;
  if (axis > 5 || protocol::encode(l, &f) != protocol::Result::Ok) {
    err_ << "sixdof-ctl: limits: outside the protocol's range (±4000 mm, ±183 deg)\n";
    return exit_code::kUsage;
  }
  if (const int c = connect()) return c;
  if (const int r = command(f, uint8_t(axis))) return r;
  protocol::decode(f, &l);
  out_ << "limits set: ";
  print(axis, l.lower, l.upper);
  return exit_code::kDone;
}

int Client::legs() {
  if (const int c = connect()) return c;
  if (const int r = query(protocol::QueryItem::LegLengths, [&] { return node_.reports().leg_reports; })) return r;
  out_ << "legs";
  for (int i = 0; i < 6; ++i)
    out_ << " " << i + 1 << " " << std::fixed << std::setprecision(3) << double(node_.reports().legs[i]) * 1e3;
  out_ << " (mm)\n";
  return exit_code::kDone;
}

int Client::drives() {
  if (const int c = connect()) return c;
  if (const int r = query(protocol::QueryItem::DriveStates, [&] { return node_.reports().drive_reports; })) return r;
  out_ << "drives";
  for (int i = 0; i < 6; ++i) out_ << " " << i + 1 << " " << drive_state_name(node_.reports().drives.drive[i]);
  out_ << "\n";
  return exit_code::kDone;
}

void Client::send_jog(const protocol::JogCommand& j) { node_.send(j); }

int Client::jog(const JogOptions& options, KeySource& keys) {
  if (!(options.speed >= 0.05 && options.speed <= 1)) {
    err_ << "sixdof-ctl: --speed must be 0.05..1\n";
    return exit_code::kUsage;
  }
  if (const int r = ready("jog")) return r;
  if (const int r = arm_if_disarmed()) return r;
  JogKeys k(options.speed, options.frame);
  jog_refusal_ = protocol::CommandAck{};
  const uint64_t start = now_;
  uint64_t last_send = 0, last_line = 0;
  uint8_t counter = 0;
  bool was_moving = false, zeros_due = false, quit = false, interrupted = false;
  uint64_t zeros_until = 0;
  const auto line = [&] {
    if (terminal_) out_ << "\r\033[K";
    out_ << state_name(node_.last_status().state) << " " << pose_text() << "; " << k.describe();
    out_ << (terminal_ ? "" : "\n") << std::flush;
  };
  if (!terminal_) line();
  uint64_t t = now_;
  while (!quit) {
    if (!pump(&t)) {
      interrupted = true;
      break;
    }
    if (faulted()) {
      if (terminal_) out_ << "\n";
      return fault_exit("jog");
    }
    if (silent()) {
      if (terminal_) out_ << "\n";
      return silent_exit("jog");
    }
    if (jog_refusal_.acked_id != 0) {
      k.stop_all();
      send_jog(k.command(counter++));
      if (terminal_) out_ << "\n";
      err_ << "sixdof-ctl: jog: refused: " << reason_name(jog_refusal_.reason) << " (" << int(jog_refusal_.reason)
           << "); " << describe(node_.last_status()) << "\n";
      return exit_code::kRefused;
    }
    bool changed = false;
    char key = 0;
    while (!quit && keys.next(double(t - start) / 1e6, &key)) {
      const JogKeys::Effect e = k.press(key, t);
      quit = e == JogKeys::Effect::Quit;
      changed = changed || e == JogKeys::Effect::Changed;
    }
    if (quit) break;
    changed = k.expire(t) || changed;
    const bool moving = k.moving();
    if (was_moving && !moving) {  // stopped: zeros with fresh counters for a while, so it brakes at once
      zeros_due = true;
      zeros_until = t + 2 * kJogPeriodUs;
    }
    if (moving && (changed || t - last_send >= kJogPeriodUs)) {
      send_jog(k.command(counter++));
      last_send = t;
    } else if (!moving && zeros_due && (changed || t - last_send >= kJogPeriodUs)) {
      send_jog(k.command(counter++));
      last_send = t;
      zeros_due = t < zeros_until;
    }
    was_moving = moving;
    if (terminal_ ? t - last_line >= 100000 : changed) {
      line();
      last_line = t;
    }
    if (keys.ended() && !moving && !zeros_due) break;  // a script's end, once nothing jogs
  }
  // Quit (or interrupted): stop every axis, then until the controller has braked to rest.
  if (k.moving() || was_moving) {
    k.stop_all();
    send_jog(k.command(counter++));
  }
  if (interrupted) {
    if (terminal_) out_ << "\n";
    return exit_code::kDone;
  }
  const bool rested = wait(
      [&] { return faulted() || silent() || node_.last_status().state != ControllerState::Jogging; }, 10000000);
  if (terminal_) out_ << "\r\033[K";
  if (faulted()) return fault_exit("jog");
  if (silent()) return silent_exit("jog");
  if (!rested) {
    err_ << "sixdof-ctl: jog: not at rest 10 s after the last key\n";
    return exit_code::kTimeout;
  }
  const uint32_t after = rows_;
  wait([&] { return rows_ > after; }, answer_timeout_us);
  out_ << "jog done: " << state_name(node_.last_status().state) << " " << pose_text() << "\n";
  return exit_code::kDone;
}

int Client::stream(const std::vector<StreamPoint>& points) {
  if (const int c = connect()) return c;
  if (faulted()) return fault_exit("stream");
  if (node_.last_status().state == ControllerState::Disarmed) {
    const hal::CanFrame arm = node_.mode_frame(ModeCommandCode::Arm);
    if (const int r = command(arm, arm.data[1])) return r;
  }
  const uint32_t serial = node_.acks();
  const uint64_t start = now_;
  uint8_t sequence = 0;
  for (size_t k = 0; k < points.size();) {
    uint64_t t = now_;
    if (t - start >= uint64_t(points[k].t * 1e6)) {
      node_.stream(points[k].pose.cast<float>(), sequence++);
      ++k;
      continue;
    }
    if (!pump(&t)) return exit_code::kTimeout;
    const protocol::CommandAck refused = node_.ack_after(serial, protocol::kIdStreamSetpointOrientation);
    if (refused.acked_id != 0 && !refused.accepted) {
      err_ << "sixdof-ctl: stream: set-point " << int(refused.tag) << " refused: " << reason_name(refused.reason)
           << "\n";
      return exit_code::kRefused;
    }
    if (faulted()) return fault_exit("stream");
    if (silent()) return silent_exit("stream");
  }
  // The last set-point was sent: a controlled stop there, then at rest.
  const hal::CanFrame stop = node_.mode_frame(ModeCommandCode::Stop);
  node_.send(stop);
  if (!wait([&] { return faulted() || silent() || at_rest(node_.last_status()); }, 10000000) || silent()) {
    if (silent()) return silent_exit("stream");
    err_ << "sixdof-ctl: stream: not at rest 10 s after the last set-point\n";
    return exit_code::kTimeout;
  }
  if (faulted()) return fault_exit("stream");
  out_ << "streamed " << points.size() << " set-points in " << std::fixed << std::setprecision(2)
       << double(now_ - start) / 1e6 << " s\n";
  return exit_code::kDone;
}

int Client::watch(RecordSink* csv, double seconds) {
  if (const int c = connect()) return c;
  const uint64_t start = now_;
  uint64_t flushed = now_;
  if (csv != nullptr) {
    std::string header = "t";
    for (const char* k : {"ref", "act"})
      for (const char* a : kAxisNames) header += std::string(",") + k + "_" + a;
    csv->line(header + ",state,fault\n");
    csv->flush();
  }
  on_row_ = [&](const sim::TelemetryRow& r) {
    const protocol::Status& s = node_.last_status();
    if (csv != nullptr) {
      std::ostringstream row;
      row << std::setprecision(9) << double(r.time_us - start) / 1e6;
      // SI units at 0.1 µm / 0.1 µrad: the telemetry's 1 µm steps survive the text.
      row << std::fixed << std::setprecision(7);
      for (float v : r.reference) row << "," << double(v);
      for (float v : r.actual) row << "," << double(v);
      row << "," << state_name(s.state) << "," << fault_name(s.fault) << "\n";
      csv->line(row.str());
      if (now_ - flushed >= 1000000) {
        csv->flush();
        flushed = now_;
      }
      return;
    }
    if (terminal_) out_ << "\r\033[K";
    out_ << std::fixed << std::setprecision(3) << double(r.time_us - start) / 1e6 << " s " << state_name(s.state);
    for (int i = 0; i < 6; ++i) out_ << " " << kAxisNames[i] << " " << fixed_shown(i, r.actual[i]);
    if (s.fault != protocol::FaultCode::None) out_ << " fault " << fault_name(s.fault);
    if (terminal_) {
      out_ << std::flush;
    } else {
      out_ << "\n";
    }
  };
  uint64_t t = now_;
  while (seconds <= 0 || double(t - start) < seconds * 1e6) {
    if (!pump(&t)) break;
  }
  on_row_ = nullptr;
  if (terminal_ && csv == nullptr) out_ << "\n";
  if (csv != nullptr) {
    csv->flush();
    if (csv->failed()) {
      err_ << "sixdof-ctl: record: a write to the CSV file failed (disk full?)\n";
      return exit_code::kUsage;
    }
  }
  return exit_code::kDone;
}

}  // namespace sixdof
