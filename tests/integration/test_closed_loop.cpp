// The closed loop (controller in float around the plant model) on the paper's
// scenario (ts = 0.1 s, its own table in firmware/generated/paper/) and on the
// firmware's (ts = 0.004 s, the compiled-in table of firmware/generated/), and the
// ADE tuner that produces both tables.
#include <cmath>
#include <fstream>
#include <iterator>
#include <vector>

#include "firmware/generated/gain_table.hpp"
#include "firmware/generated/paper/gain_table.hpp"
#include "tools/gaingen/comparison.hpp"

#include <CppUTest/TestHarness.h>

using namespace sixdof;

namespace {

const std::string kRoot = SIXDOF_SOURCE_DIR;

const Scenario& paper() {
  static const Scenario s = load_scenario(kRoot + "/tools/scenarios/paper.toml");
  return s;
}

const GainTable& paper_table() {
  static const GainTable t = load_gain_table(kRoot + "/firmware/generated/paper/gain_table.bin");
  return t;
}

const Scenario& firmware() {
  static const Scenario s = load_scenario(kRoot + "/tools/scenarios/firmware.toml");
  return s;
}

const GainTable& firmware_table() {
  static const GainTable t = load_gain_table(kRoot + "/firmware/generated/gain_table.bin");
  return t;
}

SimResult simulate(ControllerKind kind) {
  Scenario s = paper();
  s.controller = kind;
  return run_closed_loop(s, controller_settings(s, &paper_table()), true);
}

SimResult simulate_firmware(ControllerKind kind) {
  Scenario s = firmware();
  s.controller = kind;
  return run_closed_loop(s, controller_settings(s, &firmware_table()), false);
}

std::vector<uint8_t> file_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

}  // namespace

TEST_GROUP(ClosedLoop){};

TEST(ClosedLoop, MpcBeatsPiOnEveryAxisOfThePaperScenario) {
  const SimResult mpc = simulate(ControllerKind::Mpc);
  const SimResult pi = simulate(ControllerKind::Pi);
  CHECK_TRUE(mpc.ok && pi.ok);
  for (int i = 0; i < kAxes; ++i) {
    CHECK_TRUE(mpc.axes[i].cumulative_abs_error < pi.axes[i].cumulative_abs_error);
    CHECK_TRUE(mpc.axes[i].peak_error < pi.axes[i].peak_error);
  }
  // (Rows are tuned for one velocity law: the exact law is tuned with its own, Comparison.*.)
}

TEST(ClosedLoop, MpcBeatsPiOnEveryAxisOfTheFirmwareScenario) {
  // The compiled-in table is for the firmware's period, which the App checks at boot.
  for (const AxisGains& a : firmware_table().axis) DOUBLES_EQUAL(firmware().platform.control.ts, a.ts, 1e-9);
  DOUBLES_EQUAL(firmware().platform.control.ts, firmware().ts, 0);
  const SimResult mpc = simulate_firmware(ControllerKind::Mpc);
  const SimResult pi = simulate_firmware(ControllerKind::Pi);
  CHECK_TRUE(mpc.ok && pi.ok);
  for (int i = 0; i < kAxes; ++i) {
    CHECK_TRUE(mpc.axes[i].cumulative_abs_error < pi.axes[i].cumulative_abs_error);
    CHECK_TRUE(mpc.axes[i].peak_error < pi.axes[i].peak_error);
  }
}

TEST(ClosedLoop, TheOffsetFreeMpcStopsOnTargetAndStaysStill) {
  // The firmware's default law on the default plant (Coulomb friction and stiction, 1 µm encoder + noise):
  // from 0.2 s after each planned end every axis within 5 µm and 0.001° of its target, the leg set-points
  // 0 by then and 0 from then on (held; no hunting).
  for (const AxisGains& a : firmware_table().axis) CHECK_TRUE(a.row.law == MpcLaw::OffsetFree);
  const SimResult r = simulate_firmware(ControllerKind::Mpc);
  CHECK_TRUE(r.ok);
  CHECK_EQUAL(firmware().moves.size(), r.move_ends.size());
  for (const MoveEnd& m : r.move_ends) {
    for (int i = 0; i < kAxes; ++i) CHECK_TRUE(m.max_error_after_200ms[i] <= (i < 3 ? 0.005 : 0.001));
    CHECK_TRUE(m.settle_s >= 0 && m.settle_s <= 0.2);
    CHECK_EQUAL(0, m.command_restarts);
  }
  // The paper's law with rows tuned the same way (the same tuning file, its law switched, the same
  // budget) stops short and keeps commanding the legs (stiction: its set-point creeps through the
  // break-away), and follows the moves worse on every axis.
  TuneConfig c = load_tune_config(kRoot + "/firmware/config/tuning.toml");
  c.law = MpcLaw::Paper;
  c.horizon_min = 1;
  const GainTable paper_rows = tune(c).table;
  Scenario s = firmware();
  const SimResult p = run_closed_loop(s, controller_settings(s, &paper_rows), false);
  CHECK_TRUE(p.ok);
  double paper_worst = 0;
  for (const MoveEnd& m : p.move_ends) paper_worst = std::fmax(paper_worst, m.max_error_after_200ms[0]);
  CHECK_TRUE(paper_worst > 0.005);
  for (int i = 0; i < kAxes; ++i) CHECK_TRUE(r.axes[i].cumulative_abs_error < p.axes[i].cumulative_abs_error);
}

TEST(ClosedLoop, BothControllersArriveAndStayWithinTheLimits) {
  for (ControllerKind kind : {ControllerKind::Mpc, ControllerKind::Pi}) {
    const SimResult r = simulate(kind);
    CHECK_TRUE(r.ok);
    const SimSample& last = r.samples.back();
    const Vector6<double> target = paper().moves.back().target;
    // After the settling second: within 1 mm and 0.2° of the target. Coulomb friction
    // (stiction) is what is left: the MPC has no integral action and the PI's integral
    // is slow (measured: MPC 0.28 mm / 0.056°, PI 0.79 mm / 0.10°).
    CHECK_TRUE((last.actual - target).head<3>().cwiseAbs().maxCoeff() < 1e-3);
    CHECK_TRUE((last.actual - target).tail<3>().cwiseAbs().maxCoeff() < 0.2 * M_PI / 180);
    for (const SimSample& s : r.samples) {
      for (int i = 0; i < kAxes; ++i) {
        CHECK_TRUE(std::fabs(s.axis_velocity(i)) <= paper().platform.motion.velocity[size_t(i)] * (1 + 1e-6));
        CHECK_TRUE(std::fabs(s.leg_command(i)) <= paper().platform.motion.leg_velocity * (1 + 1e-6));
      }
      CHECK_TRUE(s.fk_iterations <= 3);
    }
  }
}

TEST(ClosedLoop, IsDeterministic) {
  const SimResult a = simulate(ControllerKind::Mpc);
  const SimResult b = simulate(ControllerKind::Mpc);
  CHECK_EQUAL(a.samples.size(), b.samples.size());
  for (size_t k = 0; k < a.samples.size(); ++k) CHECK_TRUE(a.samples[k].actual == b.samples[k].actual);
}

TEST(ClosedLoop, WrongGainsAreNoticed) {
  // A table that commands the wrong sign diverges or saturates: far worse than the tuned one.
  GainTable bad = paper_table();
  for (AxisGains& a : bad.axis) {
    a.row.kx[0] = -a.row.kx[0];
    for (float& k : a.row.kr) k = -k;
  }
  Scenario s = paper();
  const SimResult r = run_closed_loop(s, controller_settings(s, &bad), false);
  const SimResult good = simulate(ControllerKind::Mpc);
  CHECK_TRUE(!r.ok || r.axes[0].cumulative_abs_error > 10 * good.axes[0].cumulative_abs_error);
}

TEST_GROUP(Tuning){};

namespace {

/// Tunes with `config` (relative to the source tree) and compares with `dir`/gain_table.bin
/// and with the array compiled in from `dir`/gain_table.hpp.
void check_generated(const std::string& config, const std::string& dir, const uint8_t* blob, size_t blob_size) {
  const TuneConfig c = load_tune_config(kRoot + "/" + config);
  const std::vector<uint8_t> produced = serialize(tune(c).table);
  const std::vector<uint8_t> stored = file_bytes(kRoot + "/" + dir + "/gain_table.bin");
  CHECK_EQUAL(stored.size(), produced.size());
  CHECK_TRUE(stored == produced);
  // The compiled-in header carries the same bytes, and they validate.
  CHECK_EQUAL(stored.size(), blob_size);
  CHECK_TRUE(std::equal(stored.begin(), stored.end(), blob));
  GainTable t;
  CHECK_TRUE(parse_gain_table(blob, blob_size, &t) == GainTableError::None);
  for (const AxisGains& a : t.axis) DOUBLES_EQUAL(c.scenario.ts, a.ts, 1e-6 * c.scenario.ts);
}

}  // namespace

TEST(Tuning, CheckedInFirmwareTableIsWhatTheGeneratorProduces) {
  // firmware/generated/ must be regenerated whenever the tuning, the firmware scenario,
  // the plant or the controller changes:
  //   build/host/tools/sixdof-gaingen tune --config firmware/config/tuning.toml --out firmware/generated
  check_generated("firmware/config/tuning.toml", "firmware/generated", generated::kGainTableBlob,
                  sizeof generated::kGainTableBlob);
}

TEST(Tuning, CheckedInPaperTableIsWhatTheGeneratorProduces) {
  // Likewise firmware/generated/paper/ for the paper's scenario (ts = 0.1 s):
  //   build/host/tools/sixdof-gaingen tune --config tools/scenarios/paper_tuning.toml --out firmware/generated/paper
  check_generated("tools/scenarios/paper_tuning.toml", "firmware/generated/paper", generated::paper::kGainTableBlob,
                  sizeof generated::paper::kGainTableBlob);
}

TEST(Tuning, SameSeedSameTableOnAnyThreadCountAndBothStrategiesWork) {
  TuneConfig c = load_tune_config(kRoot + "/firmware/config/tuning.toml");
  c.ade.max_evaluations = 400;
  c.ade.threads = 1;
  const std::vector<uint8_t> one = serialize(tune(c).table);
  c.ade.threads = 2;
  CHECK_TRUE(one == serialize(tune(c).table));
  c.ade.seed = 2;
  CHECK_FALSE(one == serialize(tune(c).table));

  c.ade.seed = 1;
  c.ade.strategy = ade::Strategy::Paper;
  const TuneResult paper_result = tune(c);
  CHECK_EQUAL(2u, paper_result.groups.size());
  for (const GroupResult& g : paper_result.groups) {
    CHECK_TRUE(std::isfinite(g.loss));
    CHECK_EQUAL(400, g.ade.evaluations);
    CHECK_TRUE(g.weights.horizon >= c.horizon_min && g.weights.horizon <= c.horizon_max);
  }
}

TEST(Tuning, ReportCarriesParametersBreakdownAndConvergence) {
  TuneConfig c = load_tune_config(kRoot + "/firmware/config/tuning.toml");
  c.ade.max_evaluations = 300;
  const TuneResult r = tune(c);
  const nlohmann::json j = tune_report(c, r);
  CHECK_EQUAL(2u, j["groups"].size());
  const nlohmann::json& g = j["groups"][0];
  STRCMP_EQUAL("translation", g["group"].get<std::string>().c_str());
  CHECK_TRUE(g["loss_breakdown"].contains("x") && g["loss_breakdown"].contains("horizon"));
  CHECK_TRUE(g["margins"].contains("delay_periods"));
  CHECK_TRUE(g["convergence"].size() > 1);
}

// The loss (eq. 14) of a closed loop worked out by hand: a PI with zero gains commands nothing, so the
// platform stays at home while x's reference moves 20 mm away. The reference is the triangular velocity
// profile of a = 0.05 m/s² (v never reaches its 0.05 m/s limit): x(t) = a t²/2 up to T = √(d/a), then
// d − a (2T − t)²/2; every period costs w_s·(1e3·x)² + w_v·(1e3·ẋ)² (no input: U = 0), and from
// settle_s after the end at_rest·(1e3·d)² instead. The other axes cost nothing.
TEST(Tuning, TheLossOfALoopThatStaysAtHomeIsTheSumOverItsReference) {
  Scenario s = paper();
  s.controller = ControllerKind::Pi;
  for (auto& g : s.pi) g = {0.0, 0.0, 0.0};
  const double d = 0.02, a = 0.05;
  Move m;
  m.target = s.platform.geometry.home;
  m.target(0) += d;
  s.moves = {m};
  s.settle = 1.0;
  LossWeights w;
  w.position = 1;
  w.velocity = 0.01;
  w.input = 1e-6;
  w.at_rest = 1000;
  w.settle_s = 0.2;
  const SimResult r = run_closed_loop(s, controller_settings(s, nullptr), false, w);
  CHECK_TRUE(r.ok);
  const double half = std::sqrt(d / a), end = 2 * half;
  double expected = 0;
  const int steps = int(std::ceil((end + s.settle) / s.ts));
  for (int k = 0; k <= steps; ++k) {
    const double t = k * s.ts;
    double x = d, v = 0;
    if (t < half) {
      x = a * t * t / 2;
      v = a * t;
    } else if (t < end) {
      x = d - a * (end - t) * (end - t) / 2;
      v = a * (end - t);
    }
    const double weight = t >= end + w.settle_s - 1e-9 ? w.at_rest : w.position;
    expected += weight * (1e3 * x) * (1e3 * x) + w.velocity * (1e3 * v) * (1e3 * v);
  }
  DOUBLES_EQUAL(expected, r.loss[0], 1e-4 * expected);
  for (int i = 1; i < kAxes; ++i) DOUBLES_EQUAL(0.0, r.loss[i], 1e-3);  // float round-off of home: ~1e-5 mm
}

TEST_GROUP(Comparison){};

TEST(Comparison, AStreamedCircleIsTheReferenceAndTheMeasuredLegsCarryTheOffset) {
  Scenario s = paper();
  s.ts = 0.01;
  s.controller = ControllerKind::Pi;
  for (auto& g : s.pi) g = {8.0, 1.0, 1.0};
  Move circle;
  circle.target = s.platform.geometry.home;
  circle.circle = {0.005, 1.0, 1};
  s.moves = {circle};
  s.settle = 0.2;
  const SimResult r = run_closed_loop(s, controller_settings(s, nullptr), true);
  CHECK_TRUE(r.ok);
  // A quarter turn in: the set-point is the centre plus r along y (the circle starts at home, its centre r
  // back along x), held with no reference velocity; after the turn, home again.
  const SimSample& quarter = r.samples[25];
  DOUBLES_EQUAL(0.25, quarter.t, 1e-12);
  DOUBLES_EQUAL(s.platform.geometry.home(0) - 0.005, quarter.reference(0), 1e-6);
  DOUBLES_EQUAL(s.platform.geometry.home(1) + 0.005, quarter.reference(1), 1e-6);
  DOUBLES_EQUAL(0.0, quarter.reference_rate(1), 0);
  DOUBLES_EQUAL(s.platform.geometry.home(1), r.samples.back().reference(1), 1e-9);
  // The platform follows it within a few mm (PI at kp = 8 /s lags the 31 mm/s circle).
  CHECK_TRUE(r.axes[1].peak_error > 0.5 && r.axes[1].peak_error < 5);

  // Legs measured 0.5 mm long: the controller's FK pose is off, so the true pose settles off target by
  // about that much, and not by nothing.
  Scenario hold = paper();
  hold.ts = 0.01;
  hold.controller = ControllerKind::Pi;
  for (auto& g : hold.pi) g = {8.0, 1.0};
  hold.moves = {Move{"still", hold.platform.geometry.home, 0, ProfileShape::Trapezoidal, {}}};
  hold.settle = 2.0;
  hold.leg_offset = Vector6<double>::Constant(0.5e-3);
  const SimResult off = run_closed_loop(hold, controller_settings(hold, nullptr), false);
  CHECK_TRUE(off.ok);
  CHECK_TRUE(off.move_ends[0].error[2] > 0.3 && off.move_ends[0].error[2] < 1.0);  // z, mm: all legs longer
}

TEST(Comparison, WithoutLookAheadTheRowsAgreeOnAConstantWindowOnly) {
  const GainTable full = paper_table();
  const GainTable flat = without_look_ahead(full);
  for (int a = 0; a < kAxes; ++a) {
    const MpcGainRow<float>& f = full.axis[a].row;
    const MpcGainRow<float>& n = flat.axis[a].row;
    const int len = 2 * (f.horizon + 1);
    float constant[kMpcMaxReference], ramp[kMpcMaxReference];
    for (int k = 0; k < len; k += 2) {
      constant[k] = 0.01f;
      constant[k + 1] = 0.02f;
      ramp[k] = 0.01f + 0.02f * float(k / 2) * 0.1f;
      ramp[k + 1] = 0.02f;
    }
    for (int k = 2; k < len; ++k) DOUBLES_EQUAL(0.0, n.kr[k], 0);
    DOUBLES_EQUAL(mpc_acceleration(f, 0.005f, 0.01f, constant), mpc_acceleration(n, 0.005f, 0.01f, constant), 1e-4);
    if (f.horizon > 1 || f.kr[2] != 0.0f)  // the look-ahead sees the ramp go on; the flat rows do not
      CHECK_TRUE(std::fabs(mpc_acceleration(f, 0.005f, 0.01f, ramp) - mpc_acceleration(n, 0.005f, 0.01f, ramp)) > 1e-3);
  }
}

TEST(Comparison, ATunedParameterOnTheEdgeOfItsBoxIsReported) {
  TuneConfig c = load_tune_config(kRoot + "/tools/scenarios/paper_tuning.toml");
  TuneResult r;
  GroupResult g;
  g.name = "translation";
  // log10 P1 P2 Q1 Q2 R, N: R at its lower bound 1e-4, N at its upper 20, the rest inside.
  g.ade.best = {1.0, 1.0, 1.0, 1.0, -4.0, 20};
  r.groups = {g};
  const std::vector<std::string> w = bound_warnings(c, r);
  CHECK_EQUAL(2u, w.size());
  STRCMP_CONTAINS("translation: R at its lower bound 0.0001", w[0].c_str());
  STRCMP_CONTAINS("translation: N at its upper bound 20", w[1].c_str());
  r.groups[0].ade.best = {1.0, 1.0, 1.0, 1.0, -2.0, 5};
  CHECK_EQUAL(0u, bound_warnings(c, r).size());
}

// Every controller of the demo's comparison, tuned on the nominal plant with the margins the tuning file
// requires, keeps them and stays bounded on every mismatched plant of the held-out set (VariantScore::
// bounded). Tuned without them, one more period of delay sends every one of them unstable: the check can
// fail, and the margins are what it measures.
TEST(Comparison, TunedWithMarginsEveryControllerStaysBoundedOnEveryMismatchedPlant) {
  const TuneConfig c = load_tune_config(kRoot + "/tools/scenarios/paper_tuning.toml");
  const Scenario scoring = load_scenario(kRoot + "/tools/scenarios/paper_heldout.toml");
  CHECK_TRUE(c.margins.gain >= 2 && c.margins.delay_periods >= 2 && c.margins.lag >= 2);
  for (const CandidateScore& cs : compare_controllers(c, scoring)) {
    for (const GroupResult& g : cs.tuned.groups) {
      CHECK_TRUE(g.margins.stable);
      CHECK_TRUE(g.margins.gain >= c.margins.gain * 0.999);
      CHECK_TRUE(g.margins.delay_periods >= c.margins.delay_periods - 0.125);  // the requirement's grid
      CHECK_TRUE(g.margins.lag >= c.margins.lag - 0.125);
    }
    CHECK_EQUAL(6u, cs.variants.size());
    for (const VariantScore& v : cs.variants) {
      if (!v.bounded) FAIL((cs.name + " is not bounded on " + v.plant).c_str());
    }
  }
  TuneConfig loose = c;
  loose.margins = {};
  for (const CandidateScore& cs : compare_controllers(loose, scoring)) {
    CHECK_EQUAL("delay +1", cs.variants[4].plant);
    if (cs.variants[4].bounded) FAIL((cs.name + " without margins is bounded with one more period of delay").c_str());
    CHECK_TRUE(cs.tuned.groups[0].margins.delay_periods < 1);
  }
}

// At the firmware's 4 ms the linear margins are not the whole story (README, Part 2): the shipped table
// (tuned without margins for the 5 um goal) is not bounded with the drives' lag doubled or one more
// period of delay, and requiring the margins that bring the loop down to ~5 Hz makes a table that is
// bounded on every plant of the held-out set but ends further from its targets. Both halves can fail: the
// first when the shipped table is made robust (then the README's trade-off is out of date), the second
// when the margins stop buying robustness.
TEST(Comparison, AtTheFirmwareRateOnlyWideMarginsAreBoundedOnEveryPlant) {
  TuneConfig c = load_tune_config(kRoot + "/firmware/config/tuning.toml");
  const Scenario scoring = load_scenario(kRoot + "/tools/scenarios/firmware_heldout.toml");
  CHECK_FALSE(c.margins.any());
  const CandidateScore shipped = score_table(c, firmware_table(), scoring);
  CHECK_EQUAL("nominal", shipped.variants[0].plant);
  CHECK_TRUE(shipped.variants[0].bounded);
  CHECK_EQUAL("lag x2", shipped.variants[2].plant);
  CHECK_FALSE(shipped.variants[2].bounded);
  CHECK_EQUAL("delay +1", shipped.variants[4].plant);
  CHECK_FALSE(shipped.variants[4].bounded);
  c.margins = {2.5, 2, 2.5};
  const TuneResult robust = tune(c);
  const CandidateScore wide = score_table(c, robust.table, scoring);
  for (const VariantScore& v : wide.variants) {
    if (!v.bounded) FAIL(("tuned with wide margins, not bounded on " + v.plant).c_str());
  }
  for (const GroupResult& g : robust.groups) CHECK_TRUE(g.margins.crossover_hz < 8);
  // The price: on the nominal plant the held-out moves end further from their targets than the shipped
  // table's (largest final error, translation).
  CHECK_TRUE(wide.variants[0].final_max(0) > 2 * shipped.variants[0].final_max(0));
}
