// The paper's experiment on the simulated platform, as a comparison a control engineer would accept:
// every controller (the paper's PI, PI with velocity feed-forward, the paper's MPC and its variants, the
// offset-free MPC) tuned by the same ADE with the same budget and loss on the paper's move, then scored
// on that move (Table 1, beside the paper's figures), on a held-out set of moves none was tuned on, and
// on that set with plants the gains were not tuned for. Writes the CSV time series of the paper's PI and
// MPC, build/demo/table1.json, comparison.json and a summary; tools/sixdof demo then plots.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "tools/common/output_file.hpp"
#include "tools/demo/demos.hpp"
#include "tools/gaingen/comparison.hpp"
#include "tools/sim/summary.hpp"

namespace sixdof {
namespace {

// The paper's Table 1 (PI, MPC): x, y, z in mm; roll, pitch, yaw (α, β, γ) in degrees.
constexpr double kPaperPi[kAxes] = {66.99, 95.54, 81.95, 9.36, 19.20, 24.74};
constexpr double kPaperMpc[kAxes] = {21.95, 31.23, 31.54, 6.64, 11.03, 9.06};

nlohmann::json per_axis(const double (&v)[kAxes]) {
  nlohmann::json j;
  for (int i = 0; i < kAxes; ++i) j[axis_name(i)] = v[i];
  return j;
}

nlohmann::json case_json(const CaseScore& c) {
  return {{"name", c.name}, {"ok", c.ok}, {"cumulative", per_axis(c.cumulative)}, {"peak", per_axis(c.peak)},
          {"final_error", per_axis(c.final_error)}, {"settle_peak", {per_axis(c.settle_peak[0]), per_axis(c.settle_peak[1])}},
          {"settle_rate_rms", per_axis(c.settle_rate_rms)}};
}

void print_heading(const std::vector<CandidateScore>& all, const char* first) {
  std::printf("%-20s", first);
  for (const CandidateScore& c : all) std::printf(" %13s", c.name.c_str());
  std::printf("\n");
}

/// "trans / rot": Σ of the three translations (mm) and of the three rotations (deg).
void print_pair(double translation, double rotation, bool mark = false) {
  char cell[32];
  std::snprintf(cell, sizeof cell, "%.1f/%.2f%s", translation, rotation, mark ? "!" : "");
  std::printf(" %13s", cell);
}

}  // namespace

void add_paper_demo_options(CLI::App& app, PaperDemoOptions& o) {
  app.add_option("--scenario", o.scenario, "scenario TOML")->check(CLI::ExistingFile);
  app.add_option("--tuning", o.tuning, "tuning TOML")->check(CLI::ExistingFile);
  app.add_option("--scoring", o.scoring, "held-out scoring scenario TOML")->check(CLI::ExistingFile);
  app.add_option("--out", o.out, "output folder");
  app.add_option("--evaluations", o.evaluations, "ADE budget per gain group and controller (0: the tuning file's)")
      ->check(CLI::Validator(
          [](std::string& v) -> std::string {
            const bool ok = !v.empty() && v.find_first_not_of("0123456789") == std::string::npos && v.size() <= 7 &&
                            (std::stol(v) == 0 || (std::stol(v) >= 10 && std::stol(v) <= 1000000));
            return ok ? std::string() : "must be 0 or from 10 to 1000000, not " + v;
          },
          "0 | 10..1000000"));
}

int run_paper_demo(const PaperDemoOptions& o) {
  prepare_output_dir(o.out);
  TuneConfig tuning = load_tune_config(o.tuning);
  const Scenario base = load_scenario(o.scenario);
  const Scenario scoring = load_scenario(o.scoring);
  // The rows depend on ts: a tuning for another period (firmware/config/tuning.toml tunes
  // the firmware's 4 ms) would give gains this scenario refuses.
  if (std::fabs(tuning.scenario.ts - base.ts) > 1e-9 * base.ts)
    throw ConfigError(o.tuning + " tunes at ts = " + std::to_string(tuning.scenario.ts) + " s, " + o.scenario +
                      " runs at " + std::to_string(base.ts) + " s");
  tuning.scenario = base;
  if (o.evaluations > 0) tuning.ade.max_evaluations = o.evaluations;
  const std::vector<CandidateScore> all = compare_controllers(tuning, scoring);

  std::printf("sixdof demo: the paper's experiment on the simulated platform (%s)\n", o.scenario.c_str());
  std::printf("ts = %.3f s; plant: tau %.0f ms, %d-cycle delay, Coulomb friction, 1 um encoder + noise\n", base.ts,
              base.plant.leg.tau_s * 1e3, base.plant.leg.transport_delay_cycles);
  std::printf(
      "Every controller tuned on the paper's move by the same ADE (seed %llu, %ld closed-loop evaluations per gain\n"
      "group, the same loss); L-SHADE unless noted:\n",
      static_cast<unsigned long long>(tuning.ade.seed), tuning.ade.max_evaluations);
  for (const CandidateScore& c : all) {
    std::printf("  %-9s %s\n", c.name.c_str(), c.what.c_str());
    for (const GroupResult& g : c.tuned.groups) {
      if (c.config.controller == ControllerKind::Pi)
        std::printf("            %-11s kp = %.3g  ki = %.3g  loss %.4g\n", g.name.c_str(), g.pi.kp, g.pi.ki, g.loss);
      else
        std::printf("            %-11s P = [%.3g %.3g]  Q = [%.3g %.3g]  R = %.3g  N = %d%s  loss %.4g\n",
                    g.name.c_str(), g.weights.p[0], g.weights.p[1], g.weights.q[0], g.weights.q[1], g.weights.r,
                    g.weights.horizon,
                    g.weights.law == MpcLaw::OffsetFree ? ("  I = " + std::to_string(g.weights.i)).c_str() : "",
                    g.loss);
    }
    for (const std::string& w : bound_warnings(c.config, c.tuned)) std::printf("            warning: %s\n", w.c_str());
  }

  std::printf("\nTable 1: cumulative absolute tracking error over the paper's move (sum over every period, mm / deg;\n"
              "the move every controller was tuned on, as in the paper)\n");
  std::printf("%-6s %-4s|", "axis", "unit");
  for (const CandidateScore& c : all) std::printf(" %8s", c.name.c_str());
  std::printf(" | %8s %9s\n", "paper PI", "paper MPC");
  for (int i = 0; i < kAxes; ++i) {
    std::printf("%-6s %-4s|", axis_name(i), i < 3 ? "mm" : "deg");
    for (const CandidateScore& c : all) std::printf(" %8.2f", c.tuning_move.cumulative[i]);
    std::printf(" | %8.2f %9.2f\n", kPaperPi[i], kPaperMpc[i]);
  }
  std::printf("final error at the end of the run (1 s after the move; um / mdeg, the largest of the three axes):\n");
  std::printf("%-11s|", "");
  for (const CandidateScore& c : all) {
    double t = 0, r = 0;
    for (int i = 0; i < 3; ++i) t = std::max(t, c.tuning_move.final_error[i] * 1e3);
    for (int i = 3; i < 6; ++i) r = std::max(r, c.tuning_move.final_error[i] * 1e3);
    char cell[24];
    std::snprintf(cell, sizeof cell, "%.0f/%.0f", t, r);
    std::printf(" %8s", cell);
  }
  std::printf("\n");

  const CandidateScore& pi = all[0];
  const CandidateScore& mpc = all[2];
  std::printf("MPC/PI per axis:");
  for (int i = 0; i < kAxes; ++i)
    std::printf(" %s %.2f (paper %.2f)%s", axis_name(i), mpc.tuning_move.cumulative[i] / pi.tuning_move.cumulative[i],
                kPaperMpc[i] / kPaperPi[i], i < 5 ? "," : "\n");

  std::printf("\nHeld-out moves (%s; none was tuned on): cumulative error, translation mm / rotation deg\n"
              "(sums of the three axes)\n",
              o.scoring.c_str());
  print_heading(all, "move");
  for (size_t m = 0; m < scoring.moves.size(); ++m) {
    std::printf("%-20s", scoring.moves[m].name.c_str());
    for (const CandidateScore& cand : all) {
      const CaseScore& c = cand.variants[0].cases[m];
      print_pair(c.cumulative[0] + c.cumulative[1] + c.cumulative[2], c.cumulative[3] + c.cumulative[4] + c.cumulative[5],
                 !c.ok);
    }
    std::printf("\n");
  }
  std::printf("%-20s", "sum");
  for (const CandidateScore& c : all) print_pair(c.variants[0].cumulative_sum(0), c.variants[0].cumulative_sum(3));
  std::printf("\n%-20s", "final, um/mdeg (max)");
  for (const CandidateScore& c : all) {
    char cell[32];
    std::snprintf(cell, sizeof cell, "%.1f/%.2f", c.variants[0].final_max(0) * 1e3, c.variants[0].final_max(3) * 1e3);
    std::printf(" %13s", cell);
  }
  std::printf("\n");

  std::printf("\nStability margins of the tuned loops on the linear model of the nominal plant (tools/gaingen/"
              "loop_margins.hpp;\nrequired of every tuning: gain x%.2g, delay +%.2g periods, lag x%.2g), translation / rotation:\n",
              tuning.margins.gain, tuning.margins.delay_periods, tuning.margins.lag);
  print_heading(all, "margin");
  auto print_margins = [&](const char* label, auto field) {
    std::printf("%-20s", label);
    for (const CandidateScore& c : all) {
      char cell[40];  // translation / rotation ("inf": beyond what is searched)
      std::snprintf(cell, sizeof cell, "%.2f/%.2f", field(c.tuned.groups[0].margins), field(c.tuned.groups[1].margins));
      std::printf(" %13s", cell);
    }
    std::printf("\n");
  };
  print_margins("gain (factor)", [](const LoopMargins& m) { return m.gain; });
  print_margins("delay (periods)", [](const LoopMargins& m) { return m.delay_periods; });
  print_margins("lag (factor)", [](const LoopMargins& m) { return m.lag; });
  print_margins("crossover (Hz)", [](const LoopMargins& m) { return m.crossover_hz; });

  std::printf("\nRobustness: the held-out moves on plants the gains were not tuned on; cumulative error summed over\n"
              "the moves (mm / deg), then the largest final error (um / mdeg); '!' = not bounded (a run failed,\n"
              "left its reference by 50 mm / 5 deg, or still oscillated at the end of its settle)\n");
  print_heading(all, "plant");
  bool all_bounded = true;
  for (size_t v = 0; v < all[0].variants.size(); ++v) {
    std::printf("%-20s", all[0].variants[v].plant.c_str());
    for (const CandidateScore& c : all) {
      print_pair(c.variants[v].cumulative_sum(0), c.variants[v].cumulative_sum(3), !c.variants[v].bounded);
      all_bounded = all_bounded && c.variants[v].bounded;
    }
    std::printf("\n%-20s", "");
    for (const CandidateScore& c : all) {
      char cell[32];
      std::snprintf(cell, sizeof cell, "%.0f/%.1f", c.variants[v].final_max(0) * 1e3, c.variants[v].final_max(3) * 1e3);
      std::printf(" %13s", cell);
    }
    std::printf("\n");
  }
  std::printf("every controller bounded on every plant: %s\n", all_bounded ? "yes" : "NO");

  // The paper's PI and MPC as time series (the plots), and the tables as JSON.
  for (const CandidateScore* c : {&pi, &mpc}) {
    const Scenario s = apply_tuning(base, c->config, c->tuned);
    const SimResult r = run_closed_loop(s, controller_settings(s, &c->tuned.table), true);
    OutputFile csv(o.out + "/" + (c == &pi ? "pi" : "mpc") + ".csv");
    write_samples_csv(r, csv);
  }
  write_binary(o.out + "/gain_table.bin", serialize(mpc.tuned.table));
  write_file(o.out + "/report.json", tune_report(mpc.config, mpc.tuned).dump(2) + "\n");
  nlohmann::json table1, comparison = nlohmann::json::array();
  for (const CandidateScore& c : all) {
    table1[c.name] = per_axis(c.tuning_move.cumulative);
    nlohmann::json variants = nlohmann::json::array();
    for (const VariantScore& v : c.variants) {
      nlohmann::json cases = nlohmann::json::array();
      for (const CaseScore& cs : v.cases) cases.push_back(case_json(cs));
      variants.push_back({{"plant", v.plant}, {"bounded", v.bounded}, {"cases", cases}});
    }
    comparison.push_back({{"name", c.name},
                          {"what", c.what},
                          {"tuning", tune_report(c.config, c.tuned)},
                          {"tuning_move", case_json(c.tuning_move)},
                          {"plants", variants}});
  }
  table1["paper PI"] = per_axis(kPaperPi);
  table1["paper MPC"] = per_axis(kPaperMpc);
  write_file(o.out + "/table1.json", table1.dump(2) + "\n");
  write_file(o.out + "/comparison.json", comparison.dump(1) + "\n");
  std::printf("\nwrote %s/{table1.json,comparison.json,pi.csv,mpc.csv,gain_table.bin,report.json}\n", o.out.c_str());
  bool beats = true;
  for (int i = 0; i < kAxes; ++i) beats = beats && mpc.tuning_move.cumulative[i] < pi.tuning_move.cumulative[i];
  std::printf("MPC beats PI on every axis of the paper's move: %s\n", beats ? "yes" : "NO");
  return beats && all_bounded ? 0 : 1;
}

}  // namespace sixdof
