// sixdof-bench-ade: the ADE strategies (paper, lshade) against pagmo2's sade and de1220 on the standard
// test functions, at the same evaluation budget, over several seeds (DESIGN.md §8). Prints one table and
// the total run time. A benchmark: it prints numbers and always exits 0 on a completed run.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <exception>
#include <iostream>

#include "tools/ade/ade_compare.hpp"
#include "tools/bench/figures_json.hpp"
#include "tools/gaingen/tune.hpp"

int main(int argc, char** argv) {
  CLI::App app{"sixdof-bench-ade: ADE (paper, lshade) vs pagmo2 (sade, de1220) at the same budget", "sixdof-bench-ade"};
  long budget = 20000;
  int seeds = 11;
  int dim = 10;
  int threads = 0;
  int pagmo_pop = 0;
  int paper_pop = 0;
  int lshade_pop = 0;
  long mpc_budget = 0;
  std::string tuning = std::string(SIXDOF_SOURCE_DIR) + "/tools/scenarios/paper_tuning.toml";
  app.add_option("--budget", budget, "objective evaluations per run")->check(CLI::Range(100L, 100000000L));
  app.add_option("--seeds", seeds, "runs per algorithm and problem (seeds 1..N)")->check(CLI::Range(1, 1000));
  app.add_option("--dim", dim, "dimension of the test functions")->check(CLI::Range(2, 1000));
  app.add_option("--threads", threads, "concurrent runs (0: all cores)")->check(CLI::Range(0, 1024));
  app.add_option("--pagmo-pop", pagmo_pop, "population of sade and de1220 (0: 20)")->check(CLI::Range(0, 100000));
  app.add_option("--paper-pop", paper_pop, "population of the paper strategy (0: max(20, 4·D))")
      ->check(CLI::Range(0, 100000));
  app.add_option("--lshade-pop", lshade_pop, "initial population of L-SHADE (0: 18·D)")->check(CLI::Range(0, 100000));
  app.add_option("--mpc-budget", mpc_budget,
                 "budget on the MPC tuning loss (0: the tuning file's evaluations per group)")
      ->check(CLI::Range(0L, 100000000L));
  app.add_option("--tuning", tuning, "tuning TOML whose translation-group loss is the MPC problem")
      ->check(CLI::ExistingFile);
  std::string json_path;
  app.add_option("--json", json_path, "also write every run's best loss to this file (JSON, for bench_report.py)");
  CLI11_PARSE(app, argc, argv);

  try {
    const auto t0 = std::chrono::steady_clock::now();
    sixdof::ade::CompareOptions options;
    options.threads = threads;
    options.pagmo_population = pagmo_pop;
    options.paper_population = paper_pop;
    options.lshade_population = lshade_pop;
    std::vector<sixdof::ade::ProblemRuns> runs =
        sixdof::ade::run_comparison(sixdof::ade::standard_problems(dim), budget, seeds, std::cout, options);
    // The problem ADE is for: the MPC weights of the translation group (x, y, z) on the
    // closed-loop simulation of the tuning scenario, 6-D [log10 P1 P2 Q1 Q2 R, N].
    const sixdof::TuneConfig config = sixdof::load_tune_config(tuning);
    std::array<sixdof::MpcWeights, 6> base;
    base.fill(sixdof::initial_weights(config));
    const sixdof::ade::BenchProblem mpc{
        "mpc-loss-translation", sixdof::tuning_bounds(config), [&config, base](const std::vector<double>& x) {
          return sixdof::group_loss(config, base, {0, 1, 2}, sixdof::decode_parameters(x));
        }};
    const long budget_mpc = mpc_budget > 0 ? mpc_budget : config.ade.max_evaluations;
    std::printf("\nMPC tuning loss (%s), budget %ld evaluations\n", tuning.c_str(), budget_mpc);
    for (auto& r : sixdof::ade::run_comparison({mpc}, budget_mpc, seeds, std::cout, options)) runs.push_back(r);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("\ntotal time %.2f s\n", seconds);
    nlohmann::json figures = {{"seeds", seeds}, {"budget", budget}, {"mpc_budget", budget_mpc}, {"total_s", seconds}};
    for (const sixdof::ade::ProblemRuns& r : runs)
      for (const sixdof::ade::AlgorithmRuns& a : r.algorithms)
        figures["problems"][r.problem][a.algorithm] = a.best_loss;
    sixdof::bench::write_figures(json_path, figures);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sixdof-bench-ade: %s\n", e.what());
    return 2;
  }
  return 0;
}
