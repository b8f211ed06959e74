// sixdof-gaingen: MPC gain rows and tables on the host.
//   gains --ts T --horizon N --P p1,p2 --Q q1,q2 --R r   → {"Kx":[2],"Kr":[2(N+1)]} on stdout (the paper's law)
//         [--law offset_free --I i --tau t]               → {"Kx":[2],"Kc":k,"Ki":k,"Kr":[2(N+1)]}
//   tune --config FILE --out DIR                          → DIR/gain_table.{bin,hpp}, report.json, tune.jsonl
// Exit 0 done, 2 bad input.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "tools/gaingen/tune.hpp"

using namespace sixdof;

int main(int argc, char** argv) {
  CLI::App app{"sixdof-gaingen: MPC gain rows (eq. 7-12) and ADE-tuned gain tables", "sixdof-gaingen"};
  app.require_subcommand(1);
  double ts = 0, r = 0;
  int horizon = 0;
  std::vector<double> p, q;
  CLI::App* gains = app.add_subcommand("gains", "one axis's gain rows, in double");
  gains->add_option("--ts", ts, "control period, s")->required()->check(CLI::PositiveNumber);
  gains->add_option("--horizon", horizon, "N")->required()->check(CLI::Range(1, kMpcMaxHorizon));
  gains->add_option("--P", p, "terminal weights p1,p2")->required()->delimiter(',')->expected(2);
  gains->add_option("--Q", q, "stage weights q1,q2")->required()->delimiter(',')->expected(2);
  gains->add_option("--R", r, "input weight")->required()->check(CLI::PositiveNumber);
  std::string law = "paper";
  double weight_i = 0, tau = 0;
  gains->add_option("--law", law, "paper (eq. 12) | offset_free (lagged model + integral of the error)")
      ->check(CLI::IsMember({"paper", "offset_free"}));
  gains->add_option("--I", weight_i, "offset_free: weight on the integral of the error")->check(CLI::PositiveNumber);
  gains->add_option("--tau", tau, "offset_free: the drives' velocity-loop lag, s")->check(CLI::NonNegativeNumber);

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
  CLI11_PARSE(app, argc, argv);

  try {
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
      const MpcGains g = compute_mpc_gains(ts, w);
      nlohmann::json out = {{"Kx", {g.kx[0], g.kx[1]}}, {"Kr", g.kr}};
      if (w.law == MpcLaw::OffsetFree) {
        out["Kc"] = g.kc;
        out["Ki"] = g.ki;
      }
      std::cout << out.dump() << "\n";
      return 0;
    }
    TuneConfig config = load_tune_config(config_path);
    if (evaluations > 0) config.ade.max_evaluations = evaluations;
    std::filesystem::create_directories(out_dir);
    std::ofstream log(out_dir + "/tune.jsonl");
    const bool bar = !quiet && isatty(STDERR_FILENO);
    const TuneResult result = tune(config, [&](const std::string& group, const ade::Generation& g) {
      log << nlohmann::json{{"group", group},
                            {"generation", g.index},
                            {"best_loss", g.best_loss},
                            {"mean_f", g.mean_f},
                            {"mean_cr", g.mean_cr},
                            {"evaluations", g.evaluations},
                            {"population", g.population}}
                 .dump()
          << "\n";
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
    write_binary(out_dir + "/gain_table.bin", bytes);
    // The command as given, so the header says how to make it again.
    std::string command = "tune --config " + config_path + " --out " + out_dir;
    if (evaluations > 0) command += " --evaluations " + std::to_string(evaluations);
    std::ofstream(out_dir + "/gain_table.hpp")
        << gain_table_header(result.table, bytes, command, config.header_namespace);
    std::ofstream(out_dir + "/report.json") << tune_report(config, result).dump(2) << "\n";
    std::cout << nlohmann::json{{"out", out_dir},
                                {"seconds", result.seconds},
                                {"groups", tune_report(config, result)["groups"].size()},
                                {"table_bytes", bytes.size()}}
                     .dump()
              << "\n";
  } catch (const ConfigError& e) {
    std::cerr << "sixdof-gaingen: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "sixdof-gaingen: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
