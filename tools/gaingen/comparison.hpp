// The controller comparison the demo prints (README "Control"): every controller tuned by the same ADE
// with the same budget and loss on the same tuning scenario, then scored on the tuning move (the paper's
// Table 1), on a held-out set of moves it was not tuned on, and on that set with mismatched plants.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "tools/gaingen/tune.hpp"

namespace sixdof {

/// One controller of the comparison: how it is tuned (the tuning file with a few fields changed).
struct Candidate {
  std::string name;  ///< short column heading
  std::string what;  ///< one line for the legend
  TuneConfig config;
};

/// The comparison's controllers, each from `base` (a tuning file's config): the paper's PI; PI with the
/// reference velocity fed forward; the paper's MPC (eq. 15 with Vr(k−1) the last command, L-SHADE); the
/// same with eq. 15 read as the measured velocity; the same tuned by the paper's DE/best/1/bin; the same
/// without look-ahead; the offset-free MPC.
std::vector<Candidate> comparison_candidates(const TuneConfig& base);

/// A plant the gains were not tuned on.
struct PlantVariant {
  std::string name;
  std::function<void(Scenario&)> apply;
};
/// Nominal, servo lag x0.5 and x2, friction x3, one more period of transport delay, leg lengths
/// measured 0.5 mm off (alternating sign).
std::vector<PlantVariant> plant_variants();

/// One run: per axis in mm or deg.
struct CaseScore {
  std::string name;
  bool ok = true;
  std::string failure;
  double cumulative[kAxes] = {};  ///< Σ|e| over every period of the run (move and settle)
  double peak[kAxes] = {};
  double final_error[kAxes] = {};  ///< |pose − target| at the end of the run
  double settle_peak[2][kAxes] = {};  ///< SimResult::settle_peak
  double settle_rate_rms[kAxes] = {};  ///< SimResult::settle_rate_rms
};

/// Every case on one plant; `bounded`: every run completed, stayed within 50 mm / 5° of its reference,
/// and no oscillation went on at the end: over the settle's second half the error the loop measures came
/// down (peak ≤ 0.8 × the first half's + 0.2 mm / 0.02°, the scale of stick-slip at 0.1 s) or the
/// platform was all but still (RMS rate ≤ 1 mm/s, 0.1°/s). A loop that settles slowly, or off target (a
/// calibration error), or hunts a little in stiction, is bounded; its final error says how far it is.
struct VariantScore {
  std::string plant;
  std::vector<CaseScore> cases;
  bool bounded = true;
  double cumulative_sum(int first_axis) const;  ///< Σ over the cases and the three axes from first_axis
  double final_max(int first_axis) const;       ///< max over the cases and the three axes
};

struct CandidateScore {
  std::string name, what;
  TuneConfig config;
  TuneResult tuned;
  CaseScore tuning_move;               ///< the tuning scenario (the paper's Table 1)
  std::vector<VariantScore> variants;  ///< plant_variants() order; [0] = nominal: the held-out scores
};

/// Scores a tuned candidate: the tuning scenario, and each move of `scoring` as its own run from home
/// with the tuning scenario's platform, plant, period and settle, on every plant variant.
CandidateScore score_candidate(const Candidate& c, const TuneResult& tuned, const Scenario& scoring);

/// A table already made (a tuning file's `table`, e.g. the firmware's) scored like a candidate: the MPC
/// with the law of its rows, in `config`'s scenario, on `scoring`'s moves and plant_variants().
CandidateScore score_table(TuneConfig config, const GainTable& table, const Scenario& scoring);

/// Tunes every candidate (`budget` evaluations per gain group, 0: the file's) and scores it.
std::vector<CandidateScore> compare_controllers(const TuneConfig& base, const Scenario& scoring, long budget = 0);

}  // namespace sixdof
