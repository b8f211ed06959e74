#include "tools/gaingen/comparison.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sixdof {
namespace {

/// Bounded (VariantScore::bounded): the platform never further than these from the reference (the nominal
/// runs' peaks are below 10 mm and 1 deg; a loop running away passes them), and no oscillation that goes
/// on: over the second half of the settle the loop's own error (the pose it measures) either came down
/// (its peak ≤ 0.8 × the first half's + the floors) or the platform is all but still (RMS rate ≤ 1 mm/s,
/// 0.1 deg/s: a slow loop creeping in). A limit cycle fails both: a linearly unstable loop held by the
/// limits keeps its amplitude and moves fast. The floors are stick-slip's size: a leg stuck in stiction
/// breaks away at 0.75 mm/s, 0.075 mm per 0.1 s period, and the laws without integral action (the
/// paper's eq. 15 integrates the command) hunt at rest by a few such slips (up to 0.3 mm seen).
constexpr double kBoundMm = 50.0, kBoundDeg = 5.0;
constexpr double kDecay = 0.8, kFloorMm = 0.2, kFloorDeg = 0.02;
constexpr double kStillMmPerS = 1.0, kStillDegPerS = 0.1;

CaseScore score_run(const std::string& name, const Scenario& s, const GainTable& table) {
  CaseScore c;
  c.name = name;
  const SimResult r = run_closed_loop(s, controller_settings(s, &table), false);
  c.ok = r.ok;
  c.failure = r.failure;
  for (int i = 0; i < kAxes; ++i) {
    c.cumulative[i] = r.axes[i].cumulative_abs_error;
    c.peak[i] = r.axes[i].peak_error;
    c.final_error[i] = r.move_ends.empty() ? 0 : r.move_ends.back().error[i];
    c.settle_peak[0][i] = r.settle_peak[0][i];
    c.settle_peak[1][i] = r.settle_peak[1][i];
    c.settle_rate_rms[i] = r.settle_rate_rms[i];
  }
  return c;
}

bool bounded(const CaseScore& c) {
  if (!c.ok) return false;
  for (int i = 0; i < kAxes; ++i) {
    const bool linear = i < 3;
    if (!(c.peak[i] <= (linear ? kBoundMm : kBoundDeg))) return false;
    const bool decayed = c.settle_peak[1][i] <= kDecay * c.settle_peak[0][i] + (linear ? kFloorMm : kFloorDeg);
    const bool still = c.settle_rate_rms[i] <= (linear ? kStillMmPerS : kStillDegPerS);
    if (!decayed && !still) return false;
  }
  return true;
}

}  // namespace

std::vector<Candidate> comparison_candidates(const TuneConfig& base) {
  std::vector<Candidate> out;
  auto add = [&](const char* name, const char* what, auto change) {
    Candidate c{name, what, base};
    c.config.scenario.law = VelocityLaw::Paper;
    change(c.config);
    out.push_back(c);
  };
  add("PI", "the paper's PI: Vr = kp e + ki int(e)", [](TuneConfig& c) { c.controller = ControllerKind::Pi; });
  add("PI+FF", "PI with the reference velocity fed forward: Vr = r' + kp e + ki int(e)", [](TuneConfig& c) {
    c.controller = ControllerKind::Pi;
    c.feed_forward = true;
  });
  add("MPC", "the paper's MPC (eq. 12; eq. 15 with Vr(k-1) = the last command), L-SHADE",
      [](TuneConfig& c) { c.law = MpcLaw::Paper; });
  add("MPC v(k)", "the paper's MPC, eq. 15 read as Vr(k-1) = the measured velocity (velocity_law exact)",
      [](TuneConfig& c) {
        c.law = MpcLaw::Paper;
        c.scenario.law = VelocityLaw::Exact;
      });
  add("MPC DE", "the paper's MPC tuned by the paper's DE/best/1/bin (strategy paper)", [](TuneConfig& c) {
    c.law = MpcLaw::Paper;
    c.ade.strategy = ade::Strategy::Paper;
  });
  add("MPC noLA", "the paper's MPC seeing only the reference's current sample (no look-ahead)", [](TuneConfig& c) {
    c.law = MpcLaw::Paper;
    c.look_ahead = false;
  });
  add("OF-MPC", "the offset-free MPC (the firmware's law: lagged drive model + integral of the error)",
      [](TuneConfig& c) {
        c.law = MpcLaw::OffsetFree;
        c.horizon_min = std::max(c.horizon_min, 2);
        c.horizon_max = std::max(c.horizon_max, c.horizon_min);
        if (!(c.i_lower > 0)) throw std::invalid_argument(c.source + ": [tuning.bounds] I is needed to tune OF-MPC");
      });
  return out;
}

std::vector<PlantVariant> plant_variants() {
  return {{"nominal", [](Scenario&) {}},
          {"lag x0.5", [](Scenario& s) { s.plant.leg.tau_s *= 0.5; }},
          {"lag x2", [](Scenario& s) { s.plant.leg.tau_s *= 2; }},
          {"friction x3",
           [](Scenario& s) {
             s.plant.leg.coulomb *= 3;
             s.plant.leg.viscous *= 3;
           }},
          {"delay +1", [](Scenario& s) { s.plant.leg.transport_delay_cycles += 1; }},
          {"legs +-0.5mm", [](Scenario& s) {
             for (int i = 0; i < kLegs; ++i) s.leg_offset(i) = i % 2 == 0 ? 0.5e-3 : -0.5e-3;
           }}};
}

double VariantScore::cumulative_sum(int first_axis) const {
  double sum = 0;
  for (const CaseScore& c : cases) {
    for (int i = first_axis; i < first_axis + 3; ++i) sum += c.cumulative[i];
  }
  return sum;
}

double VariantScore::final_max(int first_axis) const {
  double m = 0;
  for (const CaseScore& c : cases) {
    for (int i = first_axis; i < first_axis + 3; ++i) m = std::max(m, c.final_error[i]);
  }
  return m;
}

CandidateScore score_candidate(const Candidate& cand, const TuneResult& tuned, const Scenario& scoring) {
  CandidateScore out{cand.name, cand.what, cand.config, tuned, {}, {}};
  const TuneConfig& c = cand.config;
  out.tuning_move = score_run("tuning move", apply_tuning(c.scenario, c, tuned), tuned.table);
  for (const PlantVariant& v : plant_variants()) {
    VariantScore vs;
    vs.plant = v.name;
    for (const Move& m : scoring.moves) {
      Scenario s = c.scenario;
      s.moves = {m};
      s.settle = scoring.settle;
      s.moves[0].hold = 0;
      if (m.circle.radius > 0) s.moves[0].target = s.platform.geometry.home;  // each case starts from home
      v.apply(s);
      vs.cases.push_back(score_run(m.name, apply_tuning(s, c, tuned), tuned.table));
      vs.bounded = vs.bounded && bounded(vs.cases.back());
    }
    out.variants.push_back(vs);
  }
  return out;
}

CandidateScore score_table(TuneConfig config, const GainTable& table, const Scenario& scoring) {
  config.controller = ControllerKind::Mpc;
  config.law = table.axis[0].row.law;
  return score_candidate(Candidate{"table", "a gain table", config}, TuneResult{table, {}, {}, 0}, scoring);
}

std::vector<CandidateScore> compare_controllers(const TuneConfig& base, const Scenario& scoring, long budget) {
  if (std::fabs(scoring.ts - base.scenario.ts) > 1e-9 * base.scenario.ts)
    throw std::invalid_argument(scoring.source + " runs at another period than " + base.scenario.source);
  std::vector<CandidateScore> out;
  for (Candidate c : comparison_candidates(base)) {
    if (budget > 0) c.config.ade.max_evaluations = budget;
    out.push_back(score_candidate(c, tune(c.config), scoring));
  }
  return out;
}

}  // namespace sixdof
