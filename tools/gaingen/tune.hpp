// `sixdof-gaingen tune`: ADE over p = [P1 P2 Q1 Q2 R N] per gain group, the loss
// (eq. 14) from closed-loop simulation of a scenario with the plant model.
// firmware/config/tuning.toml documents the configuration. The same search tunes the
// baselines the demo compares the MPC with (TuneConfig::controller = Pi: p = [kp ki]).
#pragma once

#include <array>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tools/ade/ade.hpp"
#include "tools/gaingen/gain_table_io.hpp"
#include "tools/gaingen/loop_margins.hpp"
#include "tools/sim/closed_loop.hpp"

namespace sixdof {

enum class GainGroups { TranslationRotation, PerAxis };

struct TuneConfig {
  std::string source;
  Scenario scenario;  ///< its controller is set to `controller`
  ControllerKind controller = ControllerKind::Mpc;
  bool feed_forward = false;  ///< PI: with the reference velocity fed forward (PiGains::kv = 1)
  /// MPC: false = rows that see only the reference's current sample (without_look_ahead), to measure
  /// what the look-ahead is worth.
  bool look_ahead = true;
  ade::Options ade;   ///< max_evaluations is per group
  GainGroups groups = GainGroups::TranslationRotation;
  std::array<double, 5> lower{}, upper{};  ///< P1 P2 Q1 Q2 R, searched on a log10 scale
  int horizon_min = 1, horizon_max = 20;
  MpcLaw law = MpcLaw::Paper;
  double i_lower = 0, i_upper = 0;  ///< offset-free law: the integral weight I, log10 scale
  double kp_lower = 0.1, kp_upper = 1e3;  ///< PI: 1/s, log10 scale ([tuning.bounds] kp)
  double ki_lower = 1e-3, ki_upper = 1e4;  ///< PI: 1/s², log10 scale ([tuning.bounds] ki)
  LossWeights loss;
  /// [tuning.margins]: what every group's loop must keep on the linear model of the nominal plant
  /// (loop_margins.hpp); a candidate short of it gets no simulation and a loss above every feasible one.
  RequiredMargins margins;
  std::string header_namespace = "sixdof::generated";  ///< of the array in the generated gain_table.hpp
};

/// [tuning.bounds] of every weight (P, Q, R, I and the PI's kp, ki) lie within these: the table stores
/// the weights as float, and the rows are solved in double.
constexpr double kMinWeight = 1e-12, kMaxWeight = 1e18;
/// [tuning.loss] weights are from 0 to this (a loss that overflows to infinity ranks nothing).
constexpr double kMaxLossWeight = 1e12;

/// Reads and checks a tuning file (ranges above; integers must be TOML integers). Throws ConfigError.
TuneConfig load_tune_config(const std::string& path);

struct GroupResult {
  std::string name;  ///< "translation", "rotation" or an axis name
  std::vector<int> axes;
  MpcWeights weights;   ///< MPC
  PiGains<double> pi{};  ///< PI
  double loss = 0;  ///< eq. 14 of the group at the optimum
  LoopMargins margins;  ///< of the tuned loop
  ade::Result ade;
};

struct TuneResult {
  GainTable table;  ///< MPC (PI: the MPC rows at the initial weights, unused)
  PiGains<double> pi[kAxes] = {};  ///< PI
  std::vector<GroupResult> groups;
  double seconds = 0;
};

/// Runs the tuning; `progress(group, generation)` after every generation.
TuneResult tune(const TuneConfig& config,
                const std::function<void(const std::string&, const ade::Generation&)>& progress = {});

/// Best parameters, loss breakdown and convergence, for report.json.
nlohmann::json tune_report(const TuneConfig& config, const TuneResult& result);
/// Tuned parameters that ended on the edge of their search box (within 1 % of its log10 width), which
/// suggests the optimum lies outside it: "translation: R at its lower bound 0.0001".
std::vector<std::string> bound_warnings(const TuneConfig& config, const TuneResult& result);

/// `s` run with the tuned controller: the config's controller and velocity law, the PI gains of `result`.
Scenario apply_tuning(Scenario s, const TuneConfig& config, const TuneResult& result);

/// The same rows seeing only the reference's current sample: each axis's reference gains summed into
/// those of the window's first position and velocity (the window is constant if the reference is).
GainTable without_look_ahead(GainTable table);

/// ADE coordinates [log10 P1, log10 P2, log10 Q1, log10 Q2, log10 R, N] (+ log10 I for the offset-free
/// law) → weights.
MpcWeights decode_parameters(const std::vector<double>& x);
/// The weights with what the law's model takes from the tuning scenario (the offset-free law: the
/// plant's velocity-loop lag τ).
MpcWeights with_model(const TuneConfig& config, MpcWeights w);
/// The search box in those coordinates.
ade::Bounds tuning_bounds(const TuneConfig& config);
/// Weights of a group not tuned yet: the geometric middle of the bounds.
MpcWeights initial_weights(const TuneConfig& config);

/// The nominal plant of the tuning scenario as the loop margins' linear model has it.
LinearAxis linear_axis(const Scenario& s);
/// The margins of axis `axis`'s loop under `table` (MPC) or `pi` (PI) with the config's velocity law.
LoopMargins tuned_margins(const TuneConfig& config, const GainTable& table, const PiGains<double>& pi, int axis);

/// The simulated loss of the group `axes` when their weights are `w` and the other axes keep `base`.
double group_loss(const TuneConfig& config, const std::array<MpcWeights, 6>& base, const std::vector<int>& axes,
                  const MpcWeights& w);

}  // namespace sixdof
