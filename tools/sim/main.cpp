// sixdof-sim: the closed loop of controller and simulated platform over a
// scenario. JSON summary on stdout (per axis: cumulative absolute error as in
// the paper's Table 1, RMS and peak error in mm or degrees, control energy),
// optional CSV time series. Exit 0 ok, 1 the run failed, 2 bad input.
#include <CLI/CLI.hpp>
#include <cmath>
#include <iostream>
#include <memory>

#include "tools/common/tool_main.hpp"
#include "tools/gaingen/gain_table_io.hpp"
#include "tools/sim/summary.hpp"

using namespace sixdof;

int main(int argc, char** argv) {
  CLI::App app{"sixdof-sim: closed-loop simulation of a scenario", "sixdof-sim"};
  std::string scenario_path, controller, gains, csv, json_out;
  app.add_option("--scenario", scenario_path, "scenario TOML (e.g. tools/scenarios/paper.toml)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--controller", controller, "override the scenario's controller")->check(CLI::IsMember({"mpc", "pi"}));
  app.add_option("--gains", gains, "override the scenario's gain table (binary)")->check(CLI::ExistingFile);
  app.add_option("--csv", csv, "write the time series here");
  app.add_option("--json", json_out, "also write the summary here");
  return run_tool(app, argc, argv, [&] {
    Scenario s = load_scenario(scenario_path);
    if (!controller.empty()) s.controller = controller == "mpc" ? ControllerKind::Mpc : ControllerKind::Pi;
    if (!gains.empty()) s.gains_path = gains;
    GainTable table;
    if (s.controller == ControllerKind::Mpc) {
      if (s.gains_path.empty()) throw ConfigError(scenario_path + ": the MPC needs [scenario] gains or --gains");
      table = load_checked_gain_table(s.gains_path);
      for (const AxisGains& a : table.axis) {
        if (std::fabs(a.ts - s.ts) > 1e-6 * s.ts)
          throw ConfigError(s.gains_path + ": gains are for ts = " + readable(a.ts) + " s, the scenario runs " +
                            readable(s.ts) + " s");
      }
    }
    check_distinct_files({{"--scenario", scenario_path}, {"the gain table", s.gains_path}, {"--csv", csv},
                          {"--json", json_out}});
    // The outputs are opened before the run, so a bad path is refused before anything is simulated.
    std::unique_ptr<OutputFile> csv_file, json_file;
    if (!csv.empty()) csv_file = std::make_unique<OutputFile>(csv);
    if (!json_out.empty()) json_file = std::make_unique<OutputFile>(json_out);
    const SimResult r = run_closed_loop(s, controller_settings(s, &table), csv_file != nullptr);
    if (csv_file) write_samples_csv(r, *csv_file);
    const nlohmann::json j = summary_json(s, r);
    if (json_file) {
      *json_file << j.dump(2) + "\n";
      json_file->commit();
    }
    std::cout << j.dump(2) << "\n";
    if (!r.ok) {
      std::cerr << "sixdof-sim: " << r.failure << "\n";
      return kExitUnusable;
    }
    return kExitDone;
  });
}
