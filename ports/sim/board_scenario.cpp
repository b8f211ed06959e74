#include "ports/sim/board_scenario.hpp"

#include <cmath>
#include <cstring>

#include "firmware/protocol/protocol.hpp"

namespace sixdof::sim {

namespace {

/// A line being written: fixed capacity, no printf (the target image links none).
class Line {
 public:
  Line& text(const char* s) {
    while (*s != '\0' && n_ < kCapacity - 1) buf_[n_++] = *s++;
    buf_[n_] = '\0';
    return *this;
  }
  Line& number(uint64_t v) {
    char digits[24];
    int k = 0;
    do {
      digits[k++] = char('0' + v % 10);
      v /= 10;
    } while (v != 0);
    while (k > 0) ch(digits[--k]);
    return *this;
  }
  /// `v` with `decimals` digits after the point, rounded half away from zero.
  Line& fixed(double v, int decimals) {
    if (!std::isfinite(v)) return text("nan");
    if (v < 0) text("-");
    double scale = 1;
    for (int i = 0; i < decimals; ++i) scale *= 10;
    const uint64_t all = uint64_t(std::round(std::fabs(v) * scale)), unit = uint64_t(scale);
    number(all / unit);
    if (decimals == 0) return *this;
    text(".");
    uint64_t frac = all % unit;
    for (uint64_t d = unit / 10; d > 0; d /= 10) {
      ch(char('0' + frac / d));
      frac %= d;
    }
    return *this;
  }
  Line& ch(char c) {
    const char s[2] = {c, '\0'};
    return text(s);
  }
  const char* str() const { return buf_; }
  void clear() { n_ = 0, buf_[0] = '\0'; }

 private:
  static constexpr int kCapacity = 640;
  char buf_[kCapacity] = {};
  int n_ = 0;
};

double shown(int axis, double v) { return axis < 3 ? v * 1e3 : v * 180.0 / 3.14159265358979323846; }

class Scenario {
 public:
  Scenario(SimBoard& board, const ScenarioHooks& hooks) : b_(board), h_(hooks) {}

  bool run() {
    const Vector6<double> home = home_pose();
    Vector6<double> offset;
    offset << 0.040, -0.030, 0.030, 0.08, -0.06, 0.10;  // the firmware demo's move
    const Vector6<double> target = home + offset;

    begin("boot");
    b_.launch(home);
    end(run_until(SupervisorState::Idle, 10.0));

    begin("move_mpc");
    bool ok = mode(protocol::ModeCommandCode::Arm);
    ok = ok && move(target, 1) && run_until(SupervisorState::Idle, 5.0, true);
    final_errors(target);
    ok = ok && move(home, 2) && run_until(SupervisorState::Idle, 5.0);
    end(ok);
    print_errors("move_mpc");

    begin("move_pi");
    ok = mode(protocol::ModeCommandCode::SelectPi);
    ok = ok && move(target, 3) && run_until(SupervisorState::Idle, 5.0, true);
    final_errors(target);
    ok = ok && move(home, 4) && run_until(SupervisorState::Idle, 5.0);
    ok = ok && mode(protocol::ModeCommandCode::SelectMpc);
    end(ok);
    print_errors("move_pi");

    begin("fault");
    ok = move(target, 5) && run_for(0.2);
    b_.platform().drive(2).inject_fault(0x2310);
    ok = ok && run_until(SupervisorState::Fault, 0.5);
    ok = ok && mode(protocol::ModeCommandCode::ResetFault) && run_until(SupervisorState::Idle, 10.0);
    end(ok);

    begin("estop");
    ok = mode(protocol::ModeCommandCode::Arm) && move(target, 6) && run_for(0.2);
    hal::CanFrame estop;
    estop.id = protocol::kIdEStop;
    estop.dlc = 0;
    ok = ok && b_.supervisor().send(estop) && run_until(SupervisorState::EStop, 0.05);
    ok = ok && mode(protocol::ModeCommandCode::ResetFault) && run_until(SupervisorState::Idle, 10.0);
    end(ok);

    if (h_.counter != nullptr && measured_ > 0) {
      line_.clear();
      line_.text("instructions_per_cycle min=").number(min_).text(" mean=").number(sum_ / measured_);
      line_.text(" max=").number(max_).text(" cycles=").number(measured_);
      line_.text(" bus_mean=").number(bus_sum_ / measured_);
      h_.print(line_.str());
    }
    line_.clear();
    line_.text("scenario ok=").number(all_ok_ ? 1 : 0);
    h_.print(line_.str());
    return all_ok_;
  }

 private:
  Vector6<double> home_pose() { return b_.geometry().home; }
  template <class M>
  static hal::CanFrame frame_of(const M& m) {
    hal::CanFrame f;
    protocol::encode(m, &f);
    return f;
  }

  void begin(const char* name) {
    name_ = name;
    cycles_ = 0;
    line_.clear();
    line_.text("phase=").text(name).text(" ok=? cycles=? transitions=");
    first_transition_ = true;
    for (double& c : cumulative_) c = 0;
    phase_sum_ = phase_max_ = phase_measured_ = phase_bus_sum_ = 0;
  }
  void end(bool ok) {
    all_ok_ = all_ok_ && ok;
    // The placeholders become the figures: rebuild the line's head, keep the transitions.
    Line out;
    const char* rest = std::strstr(line_.str(), " transitions=");
    out.text("phase=").text(name_).text(" ok=").number(ok ? 1 : 0).text(" cycles=").number(cycles_);
    if (h_.counter != nullptr && phase_measured_ > 0) {  // the target only: the host has no counter
      out.text(" instructions_mean=").number(phase_sum_ / phase_measured_).text(" instructions_max=").number(phase_max_);
      out.text(" bus_mean=").number(phase_bus_sum_ / phase_measured_);
    }
    out.text(rest);
    h_.print(out.str());
  }
  /// Appends the supervisor's transitions since the last look.
  void track() {
    if (!b_.launched()) return;
    const Supervisor& s = b_.app().supervisor();
    if (s.transitions() == seen_transitions_) return;
    const bool missed = s.transitions() > seen_transitions_ + 1;  // two in one cycle: only the last is kept
    seen_transitions_ = s.transitions();
    const Transition& t = s.last_transition();
    line_.text(first_transition_ ? "" : ",").text(missed ? "...," : "");
    line_.text(to_string(t.from)).text(">").text(to_string(t.to)).text(":").text(to_string(t.reason));
    first_transition_ = false;
  }
  void step(bool accumulate) {
    b_.begin_cycle();
    const uint32_t a = h_.counter != nullptr ? h_.counter() : 0;
    const uint32_t bus_before = b_.bus_counts();
    b_.run_app();
    if (h_.counter != nullptr) {
      // The App's own instructions: the simulated bus's share (the hardware's, SimBoard::measure_bus) out.
      const uint64_t all = uint64_t(h_.counter() - a) * h_.per_count;
      const uint64_t bus = uint64_t(b_.bus_counts() - bus_before) * h_.per_count;
      const uint64_t n = all > bus ? all - bus : 0;
      bus_sum_ += bus;
      phase_bus_sum_ += bus;
      min_ = measured_ == 0 || n < min_ ? n : min_;
      max_ = n > max_ ? n : max_;
      sum_ += n;
      ++measured_;
      phase_sum_ += n;
      phase_max_ = n > phase_max_ ? n : phase_max_;
      ++phase_measured_;
    }
    b_.end_cycle();
    ++cycles_;
    if (accumulate && b_.app().supervisor().state() == SupervisorState::Running) {
      const Vector6<double> pose = b_.platform().plant().pose();
      for (int i = 0; i < 6; ++i)
        cumulative_[i] += std::fabs(shown(i, pose(i)) - shown(i, double(b_.app().last_cycle().reference(i))));
    }
    track();
  }
  bool run_until(SupervisorState s, double seconds, bool accumulate = false) {
    const uint64_t n = uint64_t(seconds * 1e6) / b_.period_us();
    for (uint64_t i = 0; i < n; ++i) {
      step(accumulate);
      if (b_.app().supervisor().state() == s) return true;
    }
    return false;
  }
  bool run_for(double seconds) {
    const uint64_t n = uint64_t(seconds * 1e6) / b_.period_us();
    for (uint64_t i = 0; i < n; ++i) step(false);
    return true;
  }
  bool mode(protocol::ModeCommandCode c) {
    const protocol::CommandAck a = b_.answer(b_.supervisor().mode_frame(c));
    track();
    return a.accepted;
  }
  bool move(const Vector6<double>& p, uint8_t id) {
    bool ok = b_.answer(frame_of(protocol::MoveTargetPosition{float(p(0)), float(p(1)), float(p(2)), id})).accepted;
    ok = b_.answer(frame_of(protocol::MoveTargetOrientation{float(p(3)), float(p(4)), float(p(5)), id})).accepted && ok;
    ok = b_.answer(b_.supervisor().execute_frame(id)).accepted && ok;
    track();
    return ok;
  }
  void final_errors(const Vector6<double>& target) {
    const Vector6<double> pose = b_.platform().plant().pose();
    for (int i = 0; i < 6; ++i) final_[i] = shown(i, pose(i) - target(i));
  }
  void print_errors(const char* name) {
    Line out;
    out.text("errors=").text(name).text(" cumulative=");
    for (int i = 0; i < 6; ++i) out.text(i ? "," : "").fixed(cumulative_[i], 3);
    out.text(" final=");
    for (int i = 0; i < 6; ++i) out.text(i ? "," : "").fixed(final_[i], 4);
    h_.print(out.str());
  }

  SimBoard& b_;
  const ScenarioHooks& h_;
  Line line_;
  const char* name_ = "";
  bool first_transition_ = true, all_ok_ = true;
  uint32_t seen_transitions_ = 0;
  uint64_t cycles_ = 0, measured_ = 0, min_ = 0, max_ = 0, sum_ = 0;
  uint64_t phase_measured_ = 0, phase_max_ = 0, phase_sum_ = 0, bus_sum_ = 0, phase_bus_sum_ = 0;
  double cumulative_[6] = {}, final_[6] = {};
};

}  // namespace

bool run_board_scenario(SimBoard& board, const ScenarioHooks& hooks) {
  board.measure_bus(hooks.counter);
  Scenario scenario(board, hooks);  // about 1.4 KB of stack (two lines being written)
  return scenario.run();
}

}  // namespace sixdof::sim
