// The closed loop on the host: the workspace controller (float, as in the
// firmware) around the plant model (double), over a scenario's moves. Used by
// sixdof-sim, the ADE tuner's loss, the demo and the benchmarks.
#pragma once

#include <string>
#include <vector>

#include "tools/common/output_file.hpp"
#include "tools/sim/scenario.hpp"

namespace sixdof {

struct SimSample {
  double t;
  Vector6<double> reference, reference_rate;  ///< planned pose and rates
  Vector6<double> actual, actual_rate;        ///< the plant's true pose and rates
  Vector6<double> estimate;                   ///< the controller's pose (FK of the measured legs)
  Vector6<double> acceleration;               ///< U per axis after limits
  Vector6<double> axis_velocity;              ///< Vr per axis
  Vector6<double> leg_command;                ///< m/s
  int fk_iterations;
  uint8_t saturated;
  uint8_t held;  ///< axes held on target (HoldWindow)
};

/// Per axis; errors in mm (x, y, z) or degrees (roll, pitch, yaw), as the paper reports them.
struct AxisMetrics {
  double cumulative_abs_error = 0;  ///< Σ_k |e(k)| over every period (the paper's Table 1)
  double rms_error = 0;
  double peak_error = 0;
  double control_energy = 0;  ///< Σ_k U(k)²·ts, SI (m²/s³ or rad²/s³)
};

/// Weights of the tuning loss (eq. 14), in report units (mm or deg, per s, per s²):
/// F = Σ_k [w_s·e_s² + w_v·e_v² + w_u·U²] per axis, + w_n·N² per gain group.
/// The paper's form is all weights 1; with mm the acceleration term would then
/// dominate everything, so the defaults scale each term to its typical size.
struct LossWeights {
  double position = 1.0;
  double velocity = 0.01;
  double input = 1e-6;
  double horizon = 1.0;
  /// Weight of the position term from `settle_s` after a move's planned end until the next move starts
  /// (its hold, the settling time): that the platform stops on target can count for as much as how it
  /// followed the move, though its errors are small.
  double at_rest = 1.0;
  double settle_s = 0.2;
};

/// How a move ended: from its planned end until the next move starts (or the run ends).
struct MoveEnd {
  double planned_end = 0;  ///< s
  /// s after the planned end from which every leg command is 0 and stays 0 up to the window's end
  /// (the platform is held on target, HoldWindow); < 0: never (still moving, or hunting).
  double settle_s = -1;
  int command_restarts = 0;  ///< times the leg commands left 0 again after having been 0 (hunting)
  double error[kAxes] = {};  ///< |pose − target| at the window's end, mm or deg
  double max_error_after_200ms[kAxes] = {};  ///< the largest |pose − target| from 0.2 s after the end on
};

struct SimResult {
  bool ok = true;
  std::string failure;             ///< why the run stopped early (FK failure, …)
  std::vector<SimSample> samples;  ///< only when recorded
  AxisMetrics axes[kAxes];
  double loss[kAxes] = {};  ///< Σ_k terms of eq. 14 per axis (without the N² term)
  int fk_iterations_max = 0;
  double fk_iterations_mean = 0;
  std::vector<MoveEnd> move_ends;  ///< one per move
  /// The loop's own error (the pose it measures − the reference) at its largest per axis (mm or deg) over
  /// the first [0] and the second [1] half of the run's final settle: an error that grows from one to the
  /// other is a loop going unstable. (A calibration error moves the platform off target, not this.)
  double settle_peak[2][kAxes] = {};
  /// The RMS of the platform's rate per axis (mm/s or deg/s) over the second half of the final settle.
  double settle_rate_rms[kAxes] = {};
};

/// The moves' timeline: each starts when the previous one has ended and held (a streamed circle takes its
/// duration and has no plan of its own); the run ends `settle` after the last. `failure` is empty when
/// every move could be planned.
struct MoveTimeline {
  std::vector<Trajectory<float>> plans;
  std::vector<double> starts, ends;  ///< s
  double end = 0;                    ///< s, with the settle
  std::string failure;
};
MoveTimeline plan_moves(const Scenario& scenario);

/// The longest run the simulator makes, in control periods (moves, holds and the settle): 1,000,000
/// periods is 4,000 s at the firmware's 4 ms and takes a few seconds; load_scenario refuses longer ones.
constexpr double kMaxRunPeriods = 1e6;

SimResult run_closed_loop(const Scenario& scenario, const ControllerSettings<float>& settings, bool record,
                          const LossWeights& weights = LossWeights());

/// A CSV time series: t, reference, actual, estimate, U, Vr, leg commands (SI), written and committed.
void write_samples_csv(const SimResult& r, OutputFile& file);

}  // namespace sixdof
