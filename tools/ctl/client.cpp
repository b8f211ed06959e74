#include "tools/ctl/client.hpp"

#include <algorithm>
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

Client::Client(hal::CanBus& bus, Pump pump, std::ostream& out, std::ostream& err, bool terminal)
    : node_(bus), pump_(std::move(pump)), out_(out), err_(err), terminal_(terminal) {
  node_.listener = this;
}

void Client::on_telemetry(const sim::TelemetryRow& r) {
  last_row_ = r;
  ++rows_;
  if (on_row_) on_row_(r);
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

int Client::move(const MoveRequest& m) {
  if (!(m.speed >= 0.005 && m.speed <= 1)) {
    err_ << "sixdof-ctl: --speed must be 0.005..1\n";
    return exit_code::kUsage;
  }
  if (const int c = connect()) return c;
  if (faulted()) return fault_exit("move");
  const uint32_t before = rows_;
  if (!wait([&] { return rows_ > before; }, answer_timeout_us)) {
    err_ << "sixdof-ctl: move: no pose telemetry from the controller\n";
    return exit_code::kTimeout;
  }
  Vector6<double> target = m.pose;
  if (!m.absolute) {
    for (int i = 0; i < 6; ++i) target[i] += double(last_row_.actual[i]);
  }
  if (node_.last_status().state == ControllerState::Disarmed) {  // a move arms the platform first
    const hal::CanFrame arm = node_.mode_frame(ModeCommandCode::Arm);
    if (const int r = command(arm, arm.data[1])) return r;
  }
  const uint8_t id = uint8_t(node_.last_status().move_id + 1);
  const Vector6<float> t = target.cast<float>();
  protocol::MoveTargetPosition p{t[0], t[1], t[2], id};
  protocol::MoveTargetOrientation o{t[3], t[4], t[5], id};
  hal::CanFrame fp, fo;
  if (protocol::encode(p, &fp) != protocol::Result::Ok || protocol::encode(o, &fo) != protocol::Result::Ok) {
    err_ << "sixdof-ctl: move: the target is outside the protocol's range (±1 m, ±1.3 rad)\n";
    return exit_code::kUsage;
  }
  if (const int r = command(fp, id)) return r;
  if (const int r = command(fo, id)) return r;
  if (const int r = command(node_.execute_frame(id, float(m.speed), m.profile), id)) return r;

  // Until the controller is at rest with this move done, in position.
  const uint64_t start = now_;
  uint64_t last_line = 0;
  const bool done = wait(
      [&] {
        const protocol::Status& s = node_.last_status();
        if (terminal_ && now_ - last_line >= 100000 && rows_ > 0) {
          last_line = now_;
          double d = 0;
          for (int i = 0; i < 3; ++i) d += std::pow(target[i] - double(last_row_.actual[i]), 2);
          out_ << "\r\033[Kmoving " << std::fixed << std::setprecision(1) << double(now_ - start) / 1e6 << " s, "
               << std::setprecision(3) << std::sqrt(d) * 1e3 << " mm to go" << std::flush;
        }
        return faulted() || silent() || (s.move_id == id && !s.move_active && at_rest(s));
      },
      move_timeout_us);
  if (terminal_) out_ << "\r\033[K";
  if (faulted()) return fault_exit("move");
  if (silent()) return silent_exit("move");
  if (!done) {
    err_ << "sixdof-ctl: move: not finished in " << move_timeout_us / 1000000 << " s\n";
    return exit_code::kTimeout;
  }
  // The final pose: the next telemetry row after the move ended.
  const uint32_t after = rows_;
  wait([&] { return rows_ > after; }, answer_timeout_us);
  out_ << "done in " << std::fixed << std::setprecision(2) << double(now_ - start) / 1e6 << " s"
       << (node_.last_status().in_position ? ", in position" : ", NOT in position") << "; final error";
  for (int i = 0; i < 6; ++i)
    out_ << " " << kAxisNames[i] << " " << fixed_shown(i, double(last_row_.actual[i]) - target[i], 1);
  out_ << " (mm, deg)\n";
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
