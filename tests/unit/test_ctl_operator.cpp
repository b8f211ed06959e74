// sixdof-ctl's operator commands against the firmware App on the sim board (tools/ctl/client.hpp): the
// frames (pivot, work, tool), the soft limits, check, legs, drives, jog (its key map and a scripted jog),
// and move's MoveResult, re-targeted by a second client.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "firmware/default_image.hpp"
#include "ports/sim/sim_board.hpp"
#include "tests/support/tool_fixtures.hpp"
#include "tools/ctl/client.hpp"

#include <CppUTest/TestHarness.h>

using namespace sixdof;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

/// The number after " `key` " in `text`, after `from`.
double number_after(const std::string& text, const std::string& from, const std::string& key) {
  const size_t start = text.find(from);
  CHECK_TEXT(start != std::string::npos, text.c_str());
  const size_t at = text.find(" " + key + " ", start);
  CHECK_TEXT(at != std::string::npos, text.c_str());
  return std::strtod(text.c_str() + at + key.size() + 2, nullptr);
}

std::string script_error(const std::string& text) {
  std::istringstream in(text);
  try {
    read_jog_script(in, "j.txt");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(nothing thrown)";
}

}  // namespace

TEST_GROUP(CtlOperator) {
  sim::SimBoard board{default_image()};
  std::ostringstream out, err, out2, err2;
  std::unique_ptr<Client> client, other;
  std::function<void()> hook;  // called at each of `client`'s pumps (not of `other`'s)

  void setup() override {
    board.supervisor().heartbeat = false;  // the client is the supervising computer: one heartbeat
    client = std::make_unique<Client>(
        *board.platform().network().attach(),
        [this](uint64_t* now) {
          step();
          if (hook) hook();
          *now = board.now();
          return true;
        },
        out, err, false);
    board.launch(board.geometry().home);
    for (int i = 0; i < 2500 && board.app().supervisor().state() != SupervisorState::Idle; ++i) step();
    CHECK_TRUE_TEXT(board.app().supervisor().state() == SupervisorState::Idle, "not homed in 10 s");
  }
  /// One control period of the board, then the clients' nodes handle what they received.
  void step() {
    board.cycle();
    client->node().cycle(board.now());
    if (other) other->node().cycle(board.now());
  }
  void steps(int n) {
    for (int i = 0; i < n; ++i) step();
  }
  double plant(int axis) { return board.platform().plant().pose()(axis); }
  void clear() {
    out.str("");
    err.str("");
  }
};

// --- frames ----------------------------------------------------------------------------------------

TEST(CtlOperator, APivotSetIsShownBackInMillimetres) {
  Vector6<double> p = Vector6<double>::Zero();
  p << 0.010, -0.020, 0.050, 0, 0, 0;
  CHECK_EQUAL(exit_code::kDone, client->frame(protocol::FrameId::Pivot, &p));
  STRCMP_EQUAL("pivot set: x 10.000 y -20.000 z 50.000 (mm, in the platform frame)\n", out.str().c_str());
  clear();
  CHECK_EQUAL(exit_code::kDone, client->frame(protocol::FrameId::Pivot, nullptr));
  STRCMP_EQUAL("pivot x 10.000 y -20.000 z 50.000 (mm, in the platform frame)\n", out.str().c_str());
  STRCMP_EQUAL("", err.str().c_str());
}

TEST(CtlOperator, APivotBeyondHalfAMetreIsRefusedSayingWhy) {
  Vector6<double> p = Vector6<double>::Zero();
  p[0] = 0.6;
  CHECK_EQUAL(exit_code::kRefused, client->frame(protocol::FrameId::Pivot, &p));
  STRCMP_CONTAINS("sixdof-ctl: refused: LimitExceeded (2)", err.str().c_str());
  STRCMP_EQUAL("", out.str().c_str());
  p[0] = 1.5;  // beyond what the wire can say: bad usage, nothing sent
  clear();
  CHECK_EQUAL(exit_code::kUsage, client->frame(protocol::FrameId::Pivot, &p));
  STRCMP_CONTAINS("outside the protocol's range", err.str().c_str());
}

TEST(CtlOperator, AWorkFrameSetIsShownBackAndNothingMoves) {
  const Vector6<double> before = board.platform().plant().pose();
  Vector6<double> w;
  w << 0.005, -0.012, 0.100, 2 * kDeg, 0, -10 * kDeg;
  CHECK_EQUAL(exit_code::kDone, client->frame(protocol::FrameId::Work, &w));
  STRCMP_CONTAINS("work frame set: x 5.000 y -12.000 z 100.000 roll ", out.str().c_str());
  clear();
  CHECK_EQUAL(exit_code::kDone, client->frame(protocol::FrameId::Work, nullptr));
  const std::string s = out.str();
  STRCMP_CONTAINS("work frame x 5.000 y -12.000 z 100.000 roll ", s.c_str());
  STRCMP_CONTAINS(" (mm, deg; in the base frame)\n", s.c_str());
  DOUBLES_EQUAL(2.0, number_after(s, "work frame", "roll"), 1e-3);  // 10 µrad steps: 0.0006°
  DOUBLES_EQUAL(0.0, number_after(s, "work frame", "pitch"), 1e-9);
  DOUBLES_EQUAL(-10.0, number_after(s, "work frame", "yaw"), 1e-3);
  // The tool frame is still the identity.
  clear();
  CHECK_EQUAL(exit_code::kDone, client->frame(protocol::FrameId::Tool, nullptr));
  STRCMP_EQUAL(
      "tool frame x 0.000 y 0.000 z 0.000 roll 0.00000 pitch 0.00000 yaw 0.00000 (mm, deg; in the platform frame)\n",
      out.str().c_str());
  steps(100);
  for (int i = 0; i < 6; ++i) DOUBLES_EQUAL(before[i], plant(i), 2e-5);
  STRCMP_EQUAL("", err.str().c_str());
}

// --- soft limits -----------------------------------------------------------------------------------

TEST(CtlOperator, SoftLimitsSetAreShownWithTheOthers) {
  CHECK_EQUAL(exit_code::kDone, client->limits(0, -0.050, 0.040));
  STRCMP_EQUAL("limits set: x -50.000 .. 40.000 mm\n", out.str().c_str());
  clear();
  CHECK_EQUAL(exit_code::kDone, client->limits(5, -5 * kDeg, 5 * kDeg));
  STRCMP_EQUAL("limits set: yaw -4.99997 .. 4.99997 deg\n", out.str().c_str());  // 1 µrad steps
  clear();
  CHECK_EQUAL(exit_code::kDone, client->limits(-1, 0, 0));
  const std::string s = out.str();
  STRCMP_CONTAINS("x -50.000 .. 40.000 mm\ny ", s.c_str());
  STRCMP_CONTAINS("\nyaw -4.99997 .. 4.99997 deg\n", s.c_str());
  // The others are the workspace bounds: about ±100 mm about home (and a margin).
  CHECK_TRUE(std::strtod(s.c_str() + s.find("\ny ") + 3, nullptr) <= -99.9);
  STRCMP_EQUAL("", err.str().c_str());
}

TEST(CtlOperator, RefusedSoftLimitsExitOneWithTheReason) {
  CHECK_EQUAL(exit_code::kRefused, client->limits(0, -0.5, 0.5));  // beyond the workspace bounds
  STRCMP_CONTAINS("sixdof-ctl: refused: LimitExceeded (2)", err.str().c_str());
  clear();
  CHECK_EQUAL(exit_code::kRefused, client->limits(1, 0.020, 0.050));  // the held pose (y 0) outside
  STRCMP_CONTAINS("sixdof-ctl: refused: OutOfWorkspace (1)", err.str().c_str());
  clear();
  CHECK_EQUAL(exit_code::kUsage, client->limits(1, 0.050, 0.020));
  STRCMP_EQUAL("sixdof-ctl: limits: LOWER must not be above UPPER\n", err.str().c_str());
  STRCMP_EQUAL("", out.str().c_str());
}

// --- check -----------------------------------------------------------------------------------------

TEST(CtlOperator, AReachableCheckMovesNothing) {
  const Vector6<double> before = board.platform().plant().pose();
  MoveRequest m;
  m.pose[0] = 0.020;
  m.pose[5] = 5 * kDeg;
  CHECK_EQUAL(exit_code::kDone, client->check(m));
  STRCMP_EQUAL("reachable\n", out.str().c_str());
  steps(250);  // a second: no move started
  for (int i = 0; i < 6; ++i) DOUBLES_EQUAL(before[i], plant(i), 2e-5);
  CHECK_TRUE(client->node().last_status().state == protocol::ControllerState::Armed);
  CHECK_EQUAL(0, client->node().last_status().move_id);
  STRCMP_EQUAL("", err.str().c_str());
}

TEST(CtlOperator, AnUnreachableCheckNamesTheSoftLimitAndTheAxis) {
  CHECK_EQUAL(exit_code::kDone, client->limits(1, -0.005, 0.005));
  clear();
  const Vector6<double> before = board.platform().plant().pose();
  MoveRequest m;
  m.pose[1] = 0.020;  // 20 mm in y: the limit at 5 mm is met on the way
  CHECK_EQUAL(exit_code::kRefused, client->check(m));
  const std::string s = out.str();
  STRCMP_CONTAINS("unreachable: OutOfWorkspace: SoftLimit y at ", s.c_str());
  STRCMP_CONTAINS("% of the path\n", s.c_str());
  const double percent = std::strtod(s.c_str() + s.find(" at ") + 4, nullptr);
  CHECK_TEXT(percent > 0 && percent < 100, s.c_str());
  steps(100);
  for (int i = 0; i < 6; ++i) DOUBLES_EQUAL(before[i], plant(i), 2e-5);
  // Beyond the workspace: the Workspace limit, at the end of the path.
  clear();
  m.pose[1] = 0;
  m.pose[0] = 0.15;
  CHECK_EQUAL(exit_code::kRefused, client->check(m));
  STRCMP_CONTAINS("unreachable: OutOfWorkspace: Workspace x at ", out.str().c_str());
}

// --- legs, drives ----------------------------------------------------------------------------------

TEST(CtlOperator, LegLengthsArePrintedToTheMicrometre) {
  CHECK_EQUAL(exit_code::kDone, client->legs());
  const std::string s = out.str();
  STRCMP_CONTAINS(" (mm)\n", s.c_str());
  const Vector6<double>& legs = board.platform().plant().lengths();
  for (int i = 0; i < 6; ++i) {
    const double shown = number_after(s, "legs", std::to_string(i + 1));
    // Two 1 µm quantisations (the drive's encoder counts, the wire's steps) and the hold's µm jitter.
    DOUBLES_EQUAL(legs[i] * 1e3, shown, 2e-3);
  }
  STRCMP_EQUAL("", err.str().c_str());
}

TEST(CtlOperator, DrivesArePrintedByName) {
  CHECK_EQUAL(exit_code::kDone, client->drives());
  STRCMP_EQUAL(
      "drives 1 OperationEnabled 2 OperationEnabled 3 OperationEnabled 4 OperationEnabled 5 OperationEnabled "
      "6 OperationEnabled\n",
      out.str().c_str());
}

// --- move: its MoveResult, re-targeted ------------------------------------------------------------

TEST(CtlOperator, AMovePrintsItsResult) {
  MoveRequest m;
  m.pose[2] = 0.010;
  CHECK_EQUAL(exit_code::kDone, client->move(m));
  const std::string s = out.str();
  STRCMP_CONTAINS(", in position; final error x ", s.c_str());
  STRCMP_CONTAINS("\nresult InPosition, position error ", s.c_str());
  CHECK_TRUE(number_after(s, "result", "error") < 50);  // µm
  STRCMP_CONTAINS(" µm, orientation error ", s.c_str());
  STRCMP_CONTAINS(" µrad\n", s.c_str());
}

TEST(CtlOperator, AMoveReTargetedByAnotherClientEndsSayingBy) {
  other = std::make_unique<Client>(
      *board.platform().network().attach(),
      [this](uint64_t* now) {
        step();
        *now = board.now();
        return true;
      },
      out2, err2, false);
  const uint64_t start = board.now();
  int second = -1;
  hook = [&] {
    if (second >= 0 || board.now() - start < 600000) return;
    second = 0;  // once: the second client's move, while the first one's runs
    MoveRequest b;
    b.pose[1] = 0.020;
    b.absolute = false;
    second = other->move(b);
  };
  MoveRequest a;
  a.pose[0] = 0.050;
  a.speed = 0.2;  // about 1.5 s: still under way when the second comes
  CHECK_EQUAL(exit_code::kDone, client->move(a));
  CHECK_EQUAL(exit_code::kDone, second);
  STRCMP_CONTAINS("re-targeted by move 2 after ", out.str().c_str());
  CHECK_TRUE(out.str().find(" µm") == std::string::npos);  // no error from a target it no longer goes to
  STRCMP_CONTAINS("\nresult InPosition", out2.str().c_str());
  STRCMP_EQUAL("", err.str().c_str());
  STRCMP_EQUAL("", err2.str().c_str());
  CHECK_EQUAL(2, client->node().last_status().move_id);
  // The second move was relative to where the first had got: y +20 mm, x somewhere short of +50 mm.
  DOUBLES_EQUAL(board.geometry().home[1] + 0.020, plant(1), 1e-3);
  CHECK_TRUE(plant(0) > board.geometry().home[0] + 0.001 && plant(0) < board.geometry().home[0] + 0.049);
}

// --- jog -------------------------------------------------------------------------------------------

TEST(CtlOperator, TheJogKeyMap) {
  JogKeys k(0.5, protocol::JogFrame::Work);
  const char minus[6] = {'a', 's', 'f', 'j', 'k', 'u'}, plus[6] = {'d', 'w', 'r', 'l', 'i', 'o'};
  for (int i = 0; i < 6; ++i) {
    CHECK_TRUE(k.press(plus[i], 0) == JogKeys::Effect::Changed);
    CHECK_EQUAL(1, k.direction(i));
    CHECK_TRUE(k.press(plus[i], 10) == JogKeys::Effect::None);  // a repeat
    CHECK_TRUE(k.press(minus[i], 20) == JogKeys::Effect::Changed);
    CHECK_EQUAL(-1, k.direction(i));
    DOUBLES_EQUAL(-0.5, k.command(0).velocity[i], 1e-6);
  }
  STRCMP_EQUAL("jog -x -y -z -roll -pitch -yaw, speed 0.5, frame work", k.describe().c_str());
  CHECK_TRUE(k.press(' ', 30) == JogKeys::Effect::Changed);
  CHECK_FALSE(k.moving());
  CHECK_TRUE(k.press(' ', 30) == JogKeys::Effect::None);
  CHECK_TRUE(k.press('D', 40) == JogKeys::Effect::Changed);  // caps lock: the same key
  CHECK_TRUE(k.press('3', 40) == JogKeys::Effect::Changed);
  DOUBLES_EQUAL(0.3, k.command(7).velocity[0], 1e-6);
  CHECK_EQUAL(7, k.command(7).counter);
  CHECK_TRUE(k.press('0', 40) == JogKeys::Effect::Changed);
  DOUBLES_EQUAL(1.0, k.speed(), 1e-12);
  // Released 0.6 s after the last press.
  CHECK_FALSE(k.expire(40 + JogKeys::kReleaseUs));
  CHECK_TRUE(k.expire(41 + JogKeys::kReleaseUs));
  CHECK_FALSE(k.moving());
  // t stops and toggles the frame.
  k.press('w', 100);
  CHECK_TRUE(k.press('t', 110) == JogKeys::Effect::Changed);
  CHECK_FALSE(k.moving());
  CHECK_TRUE(k.command(0).frame == protocol::JogFrame::Tool);
  STRCMP_EQUAL("jog -, speed 1, frame tool", k.describe().c_str());
  CHECK_TRUE(k.press('q', 0) == JogKeys::Effect::Quit);
  CHECK_TRUE(k.press('\033', 0) == JogKeys::Effect::Quit);
  CHECK_TRUE(k.press('\003', 0) == JogKeys::Effect::Quit);
  CHECK_TRUE(k.press('z', 0) == JogKeys::Effect::Unknown);
}

TEST(CtlOperator, JogScriptsAreReadAndBadOnesRefusedNamingTheLine) {
  std::istringstream in("# x plus\n0 d\n0.05 d\n1 space\r\n1.5 quit\n");
  const std::vector<JogKey> keys = read_jog_script(in, "j.txt");
  CHECK_EQUAL(4, int(keys.size()));
  CHECK_EQUAL('d', keys[1].key);
  DOUBLES_EQUAL(0.05, keys[1].t, 1e-12);
  CHECK_EQUAL(' ', keys[2].key);
  CHECK_EQUAL('q', keys[3].key);
  STRCMP_EQUAL("j.txt:2: times must not decrease", script_error("1 d\n0.5 d\n").c_str());
  STRCMP_EQUAL("j.txt:1: \"-1\" is not a time in seconds from 0", script_error("-1 d\n").c_str());
  STRCMP_EQUAL("j.txt:1: \"dd\" is not a key (one character, space or quit)", script_error("0 dd\n").c_str());
  STRCMP_EQUAL("j.txt:1: `T KEY` expected (seconds, a key or space or quit)", script_error("0 d e\n").c_str());
  STRCMP_EQUAL("j.txt:1: `T KEY` expected (seconds, a key or space or quit)", script_error("0\n").c_str());
  STRCMP_EQUAL("j.txt: no key events", script_error("# nothing\n").c_str());
}

TEST(CtlOperator, AScriptedJogMovesPlusXAndStops) {
  // x plus held for 1 s (the terminal's repeat every 50 ms), then quit; speed 0.2 of the planning
  // velocity (0.8 × 0.30 m/s): 48 mm/s for about 1 s (the ramps up and down cancel out).
  std::vector<JogKey> script;
  for (int i = 0; i < 20; ++i) script.push_back({0.05 * i, 'd'});
  script.push_back({1.0, 'q'});
  ScriptKeys keys(script);
  const Vector6<double> before = board.platform().plant().pose();
  JogOptions o;
  o.speed = 0.2;
  CHECK_EQUAL(exit_code::kDone, client->jog(o, keys));
  const std::string s = out.str();
  STRCMP_CONTAINS("Armed x ", s.c_str());  // the first status line, once it armed
  STRCMP_CONTAINS("; jog +x, speed 0.2, frame work\n", s.c_str());
  STRCMP_CONTAINS("\njog done: Armed x ", s.c_str());
  STRCMP_EQUAL("", err.str().c_str());
  DOUBLES_EQUAL(before[0] + 0.048, plant(0), 0.004);
  for (int i = 1; i < 6; ++i) DOUBLES_EQUAL(before[i], plant(i), 1e-4);
  // Stopped: it stays there.
  const double x = plant(0);
  steps(250);
  DOUBLES_EQUAL(x, plant(0), 2e-5);
  CHECK_TRUE(client->node().last_status().state == protocol::ControllerState::Armed);
  DOUBLES_EQUAL(x * 1e3, number_after(s, "jog done", "x"), 0.01);
}

TEST(CtlOperator, AJogKeyNotRepeatedStopsAfterTheReleaseTime) {
  // One press and no repeat: 0.6 s of jogging, then the script's end once nothing jogs.
  ScriptKeys keys({{0.0, 'w'}});
  const Vector6<double> before = board.platform().plant().pose();
  JogOptions o;
  o.speed = 0.2;
  CHECK_EQUAL(exit_code::kDone, client->jog(o, keys));
  DOUBLES_EQUAL(before[1] + 0.048 * 0.6, plant(1), 0.004);
  DOUBLES_EQUAL(before[0], plant(0), 1e-4);
  STRCMP_CONTAINS("; jog +y, speed 0.2, frame work\n", out.str().c_str());
  STRCMP_CONTAINS("; jog -, speed 0.2, frame work\n", out.str().c_str());
}

TEST(CtlOperator, AJogWhileAMoveRunsIsRefusedBusy) {
  MoveRequest m;
  m.pose[0] = 0.050;
  const uint64_t start = board.now();
  bool done = false;
  int code = -1;
  std::ostringstream jog_out, jog_err;
  other = std::make_unique<Client>(
      *board.platform().network().attach(),
      [this](uint64_t* now) {
        step();
        *now = board.now();
        return true;
      },
      jog_out, jog_err, false);
  hook = [&] {
    if (done || board.now() - start < 600000) return;
    done = true;
    ScriptKeys keys({{0.0, 'd'}, {0.5, 'q'}});
    code = other->jog(JogOptions{}, keys);
  };
  CHECK_EQUAL(exit_code::kDone, client->move(m));
  CHECK_EQUAL(exit_code::kRefused, code);
  STRCMP_CONTAINS("sixdof-ctl: jog: refused: Busy (6); state Moving", jog_err.str().c_str());
}
