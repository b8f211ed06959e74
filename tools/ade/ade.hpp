// Adaptive differential evolution (ADE) for the host-side tuning of the MPC weights (DESIGN.md §5).
//
// Two strategies share one driver:
//   Paper   the paper's ADE: DE/best/1 mutation, binomial crossover, greedy one-to-one selection, uniform
//           initialisation inside the bounds, F and CR adapted over the generations by a fixed schedule;
//   Lshade  L-SHADE (Tanabe & Fukunaga, CEC 2014): success-history adaptation of F and CR,
//           current-to-pbest/1 with an external archive, linear population-size reduction.
// The laws, their sources and every choice the papers leave open are documented in ade.cpp.
//
// Departures of Strategy::Paper from the paper's text (details and measurements in ade.cpp and README.md):
//   - crossover: the standard binomial one (mutant gene when rand_j < CR, or j = j_rand), not the paper's
//     literal wording (mutant when rand > CR), under which CR would be the probability of keeping the parent;
//   - F and CR: the paper gives no adaptation rule; the code uses a fixed schedule from the adaptive-DE
//     literature, F falling from 1.0 to ≈ 0.5 and CR rising linearly from 0.1 to 0.9 over the budget.
//
// Reproducibility: every random number is drawn in the calling thread, from the project's portable
// SplitMix64 (platform/random.hpp); only the objective evaluations of a generation run in parallel. The
// same seed therefore gives a bit-identical Result for any thread count.
//
// Budget: max_evaluations is the exact number of objective calls. The run always spends the whole budget
// (the last generation is cut short if fewer evaluations are left than there are individuals), and never
// more; Result::evaluations reports the count.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace sixdof::ade {

enum class Strategy { Paper, Lshade };

/// "paper" or "lshade".
const char* to_string(Strategy);
/// Accepts "paper" and "lshade" (also "l-shade"); returns false (and leaves *out alone) otherwise.
bool parse_strategy(const std::string& text, Strategy* out);

/// Box bounds. `integer` is empty (no integer dimension) or has one flag per dimension; an integer dimension
/// is rounded (std::round, then clamped into [ceil(lower), floor(upper)]) before every evaluation and is
/// stored rounded. Every evaluated point lies inside [lower, upper].
struct Bounds {
  std::vector<double> lower, upper;
  std::vector<bool> integer;
};

struct Options {
  Strategy strategy = Strategy::Lshade;
  /// Initial population size; 0 selects the strategy's default: Paper max(20, 4·D) (measured, see ade.cpp),
  /// L-SHADE 18·D (the paper's r^Ninit = 18). At least 4; clipped to max_evaluations.
  int population = 0;
  /// Exact number of objective evaluations (at least 4).
  long max_evaluations = 10000;
  uint64_t seed = 1;
  /// Evaluation threads; 0: std::thread::hardware_concurrency(). The result does not depend on it.
  int threads = 0;
};

/// One generation (the evaluation of the initial population is not a generation; indices start at 1).
struct Generation {
  int index;
  double best_loss;  ///< best loss evaluated so far
  double mean_f;     ///< mean scale factor F used for this generation's trial vectors
  double mean_cr;    ///< mean crossover rate CR used for this generation's trial vectors
  long evaluations;  ///< evaluations so far, including the initial population
  int population;    ///< population size during this generation (before any L-SHADE reduction after it)
};

struct Result {
  std::vector<double> best;  ///< best point evaluated (integer dimensions rounded)
  double best_loss;          ///< its loss (+inf if no feasible point was found)
  long evaluations;          ///< objective calls made (== Options::max_evaluations)
  std::vector<Generation> history;
};

/// The loss to minimise. Called concurrently from several threads: it must be thread-safe (ideally pure).
/// May return +inf for an infeasible point; NaN is treated as +inf. An exception thrown by it is rethrown
/// from minimize() after the running generation's evaluations have finished.
using Objective = std::function<double(const std::vector<double>&)>;

/// Minimises `objective` inside `bounds`. Throws std::invalid_argument on inconsistent bounds or options
/// (size mismatch, lower > upper, non-finite bound, an integer dimension without an integer inside its
/// bounds, population in 1..3, max_evaluations < 4, negative threads, empty objective).
/// `on_generation` is called in the calling thread after each generation.
Result minimize(const Objective& objective, const Bounds& bounds, const Options& options,
                const std::function<void(const Generation&)>& on_generation = {});

}  // namespace sixdof::ade
