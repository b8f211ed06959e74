// The demos of sixdof-demo: the paper's experiment followed by the closed loop
// through the firmware App (the default), and the kinematics walk-through.
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "tools/common/platform_config.hpp"

namespace sixdof {

namespace sim {
struct TelemetryRow;
}

struct KinematicsDemoOptions {
  std::string config_path = default_config_path();
  std::string shape_name = "scurve";
  double period = 0.004;
  std::vector<double> offset{
      0.080, -0.050, 0.040, 6 / 57.29577951308232, -5 / 57.29577951308232, 10 / 57.29577951308232};
};
void add_kinematics_demo(CLI::App& app, KinematicsDemoOptions& options);
int run_kinematics_demo(const KinematicsDemoOptions& options);

struct PaperDemoOptions {
  std::string scenario = std::string(SIXDOF_SOURCE_DIR) + "/tools/scenarios/paper.toml";
  std::string tuning = std::string(SIXDOF_SOURCE_DIR) + "/tools/scenarios/paper_tuning.toml";
  std::string scoring = std::string(SIXDOF_SOURCE_DIR) + "/tools/scenarios/paper_heldout.toml";
  std::string out = "build/demo";
  long evaluations = 0;  ///< the tuning budget per gain group and controller; 0: the tuning file's
};
void add_paper_demo_options(CLI::App& app, PaperDemoOptions& options);
int run_paper_demo(const PaperDemoOptions& options);

/// The rig's telemetry rows from `from` to `to` (s), time from `from`, as plot_tracking.py reads them:
/// t, ref_x … ref_yaw, act_x … act_yaw.
void write_telemetry_csv(const std::string& path, const std::vector<sim::TelemetryRow>& rows, double from,
                         double to);

/// The closed loop through the firmware App on simulated drives, and the fault table; writes into out.
int run_firmware_demo(const std::string& out);

/// A rotation about a pivot and a move re-targeted in motion, on the firmware App; writes into out.
int run_operator_demo(const std::string& out);

}  // namespace sixdof
