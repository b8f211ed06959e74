// sixdof-gaingen: MPC gain rows and tables on the host.
//   gains --ts T --horizon N --P p1,p2 --Q q1,q2 --R r   → {"Kx":[2],"Kr":[2(N+1)]} on stdout (the paper's law)
//         [--law offset_free --I i --tau t]               → {"Kx":[2],"Kc":k,"Ki":k,"Kr":[2(N+1)]}
//   tune --config FILE --out DIR                          → DIR/gain_table.{bin,hpp}, report.json, tune.jsonl
//   robustness --config FILE --gains TABLE --scoring FILE → TABLE's loop margins and the scoring moves on
//                                                           the mismatched plants (comparison.hpp)
// Exit 0 done (robustness: bounded on every plant), 1 computed but unusable (robustness: not bounded on
// some plant; tune: a table the firmware would refuse, not written), 2 bad input.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "tools/common/output_file.hpp"
#include "tools/common/tool_main.hpp"
#include "tools/gaingen/comparison.hpp"
#include "tools/gaingen/tune.hpp"

using namespace sixdof;

namespace {

/// `robustness`: prints the table's margins (the first axis of each group) and, per plant of
/// plant_variants(), the scoring moves' cumulative and largest final errors; 0 when bounded on every plant.
int robustness(const TuneConfig& config, const GainTable& table, const Scenario& scoring) {
  const PiGains<double> unused_pi{};
  std::printf("%-8s %6s %9s %6s %9s   (loop_margins.hpp: the nominal plant's linear model)\n", "axis", "gain",
              "delay/ts", "lag", "crossover");
  for (int a : {0, 3}) {  // under the offset-free law the worse of the loop with its integral and without
    const LoopMargins m = tuned_margins(config, table, unused_pi, a);
    std::printf("%-8s %6.2f %9.2f %6.2f %6.1f Hz%s\n", a == 0 ? "x,y,z" : "r,p,y", m.gain, m.delay_periods, m.lag,
                m.crossover_hz, m.stable ? "" : "  UNSTABLE");
  }
  const CandidateScore s = score_table(config, table, scoring);
  std::printf("\n%-14s %21s %21s  %s\n", "plant", "cumulative mm / deg", "final um / mdeg", "bounded");
  bool all = true;
  for (const VariantScore& v : s.variants) {
    std::printf("%-14s %10.1f / %8.2f %10.1f / %8.2f  %s\n", v.plant.c_str(), v.cumulative_sum(0), v.cumulative_sum(3),
                v.final_max(0) * 1e3, v.final_max(3) * 1e3, v.bounded ? "yes" : "NO");
    all = all && v.bounded;
  }
  std::printf("(%s: %zu moves per plant; bounded as comparison.hpp defines it)\n", scoring.source.c_str(),
              scoring.moves.size());
  return all ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sixdof-gaingen: MPC gain rows (eq. 7-12) and ADE-tuned gain tables", "sixdof-gaingen"};
  app.require_subcommand(1);
  double ts = 0, r = 0;
  int horizon = 0;
  std::vector<double> p, q;
  CLI::App* gains = app.add_subcommand("gains", "one axis's gain rows, in double");
  gains->add_option("--ts", ts, "control period, s")->required()->check(in_range(1e-4, 1, "s"));
  gains->add_option("--horizon", horizon, "N")->required()->check(CLI::Range(1, kMpcMaxHorizon));
  gains->add_option("--P", p, "terminal weights p1,p2")
      ->required()
      ->delimiter(',')
      ->expected(2)
      ->check(in_range(0, kMaxWeight));
  gains->add_option("--Q", q, "stage weights q1,q2")
      ->required()
      ->delimiter(',')
      ->expected(2)
      ->check(in_range(0, kMaxWeight));
  gains->add_option("--R", r, "input weight")->required()->check(in_range(kMinWeight, kMaxWeight));
  std::string law = "paper";
  double weight_i = 0, tau = 0;
  gains->add_option("--law", law, "paper (eq. 12) | offset_free (lagged model + integral of the error)")
      ->check(CLI::IsMember({"paper", "offset_free"}));
  gains->add_option("--I", weight_i, "offset_free: weight on the integral of the error")
      ->check(in_range(kMinWeight, kMaxWeight));
  gains->add_option("--tau", tau, "offset_free: the drives' velocity-loop lag, s")->check(in_range(0, 10, "s"));

  std::string config_path, out_dir;
  long evaluations = 0;
  bool quiet = false;
  CLI::App* tune_cmd = app.add_subcommand("tune", "ADE over [P1 P2 Q1 Q2 R N] on closed-loop simulation");
  tune_cmd->add_option("--config", config_path, "tuning TOML (firmware/config/tuning.toml)")
      ->required()
      ->check(CLI::ExistingFile);
  tune_cmd->add_option("--out", out_dir, "output folder (created)")->required();
  tune_cmd->add_option("--evaluations", evaluations, "override the budget per group")
      ->check(CLI::Range(10L, 10000000L));
  tune_cmd->add_flag("--quiet", quiet, "no progress bar");
  std::string gains_path, scoring_path;
  CLI::App* robust_cmd = app.add_subcommand(
      "robustness", "a gain table's loop margins and its scoring moves on the mismatched plants");
  robust_cmd->add_option("--config", config_path, "tuning TOML the table was tuned with (its scenario and loss)")
      ->required()
      ->check(CLI::ExistingFile);
  robust_cmd->add_option("--gains", gains_path, "binary gain table (sixdof-gaingen tune)")
      ->required()
      ->check(CLI::ExistingFile);
  robust_cmd->add_option("--scoring", scoring_path, "scenario TOML of the moves to score (a held-out set)")
      ->required()
      ->check(CLI::ExistingFile);
  return run_tool(app, argc, argv, [&] {
    if (*gains) {
      MpcWeights w;
      w.p[0] = p[0];
      w.p[1] = p[1];
      w.q[0] = q[0];
      w.q[1] = q[1];
      w.r = r;
      w.horizon = horizon;
      if (law == "offset_free") {
        if (weight_i <= 0) throw std::invalid_argument("--law offset_free needs --I");
        w.law = MpcLaw::OffsetFree;
        w.i = weight_i;
        w.tau = tau;
      } else if (weight_i != 0 || tau != 0) {
        throw std::invalid_argument("--I and --tau are the offset-free law's (--law offset_free)");
      }
      MpcGains g;
      try {
        g = compute_mpc_gains(ts, w);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(std::string("--P, --Q, --R: no gain rows for these weights: ") + e.what());
      }
      nlohmann::json out = {{"Kx", {g.kx[0], g.kx[1]}}, {"Kr", g.kr}};
      if (w.law == MpcLaw::OffsetFree) {
        out["Kc"] = g.kc;
        out["Ki"] = g.ki;
      }
      std::cout << out.dump() << "\n";
      return kExitDone;
    }
    TuneConfig config = load_tune_config(config_path);
    if (*robust_cmd) return robustness(config, load_checked_gain_table(gains_path), load_scenario(scoring_path));
    if (evaluations > 0) config.ade.max_evaluations = evaluations;
    // Every output is opened (as a temporary file beside it) before the tuning runs, and replaces the
    // previous one only when all of it is written: a failed or interrupted tune leaves them as they were.
    prepare_output_dir(out_dir);
    OutputFile log(out_dir + "/tune.jsonl"), bin(out_dir + "/gain_table.bin"), header(out_dir + "/gain_table.hpp"),
        report(out_dir + "/report.json");
    const bool bar = !quiet && isatty(STDERR_FILENO);
    const TuneResult result = tune(config, [&](const std::string& group, const ade::Generation& g) {
      log << nlohmann::json{{"group", group},
                            {"generation", g.index},
                            {"best_loss", g.best_loss},
                            {"mean_f", g.mean_f},
                            {"mean_cr", g.mean_cr},
                            {"evaluations", g.evaluations},
                            {"population", g.population}}
                     .dump() +
                 "\n";
      log.flush();  // a tune in progress: DIR/tune.jsonl.partial-* grows line by line
      if (bar) {
        const int width = 30;
        const int done = int(width * double(g.evaluations) / double(config.ade.max_evaluations));
        std::fprintf(stderr, "\r%-12s [%s%s] %7ld/%ld  best %.6g ", group.c_str(),
                     std::string(size_t(done), '#').c_str(),
                     std::string(size_t(width - std::min(done, width)), '.').c_str(), g.evaluations,
                     config.ade.max_evaluations, g.best_loss);
      }
    });
    if (bar) std::fprintf(stderr, "\n");
    for (const std::string& w : bound_warnings(config, result)) std::cerr << "sixdof-gaingen: warning: " << w << "\n";
    const std::vector<uint8_t> bytes = serialize(result.table);
    // The table as the firmware will read it: one it would refuse is not written.
    GainTable check;
    int axis = -1;
    const GainTableError e = parse_gain_table(bytes.data(), bytes.size(), &check, &axis);
    const std::string mismatch = e == GainTableError::None ? gain_rows_mismatch(check) : std::string();
    if (e != GainTableError::None || !mismatch.empty()) {
      std::cerr << "sixdof-gaingen: the tuned table would be refused: "
                << (e != GainTableError::None
                        ? (axis >= 0 ? std::string(gain_axis_name(axis)) + ": " : std::string()) + to_string(e)
                        : mismatch)
                << " (nothing written; narrow [tuning.bounds])\n";
      return kExitUnusable;
    }
    // The command as given, so the header says how to make it again.
    std::string command = "tune --config " + config_path + " --out " + out_dir;
    if (evaluations > 0) command += " --evaluations " + std::to_string(evaluations);
    bin << std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    header << gain_table_header(result.table, bytes, command, config.header_namespace);
    report << tune_report(config, result).dump(2) + "\n";
    for (OutputFile* f : {&log, &bin, &header, &report}) f->commit();
    std::cout << nlohmann::json{{"out", out_dir},
                                {"seconds", result.seconds},
                                {"groups", tune_report(config, result)["groups"].size()},
                                {"table_bytes", bytes.size()}}
                     .dump()
              << "\n";
    return kExitDone;
  });
}
