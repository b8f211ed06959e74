// Building, writing and emitting gain tables on the host: the six axes' weights
// → gain rows (double, eq. 7–12) → the serialised table (platform/gain_table.hpp)
// as a binary blob and as a C++ header the firmware compiles in.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "platform/gain_table.hpp"
#include "tools/common/byte_files.hpp"
#include "tools/gaingen/mpc_gains.hpp"
#include "tools/sim/scenario.hpp"

namespace sixdof {

/// This generator's version as stored in tables (major << 16 | minor << 8 | patch).
uint32_t generator_version();

/// Computes each axis's rows and fills a table; throws std::invalid_argument for a bad axis.
GainTable make_gain_table(double ts, const std::array<MpcWeights, 6>& weights, const std::array<double, 6>& costs);
/// The same table's rows for another period or horizon: its weights and costs, each axis's horizon
/// replaced by `horizon` (0: kept), recomputed at `ts`.
GainTable remake_gain_table(const GainTable& table, double ts, int horizon = 0);

/// gain_rows_mismatch's tolerance: a share of the largest gain of the same kind (below).
constexpr double kRowRecomputeTolerance = 1e-5;

/// Whether each axis's rows are the ones its stored weights give: recomputes them in double
/// (compute_mpc_gains with the axis's law, N, ts, P, Q, R, I and τ, as stored) and compares every gain
/// with what is stored. Returns "" when every axis matches; otherwise one line for the first axis that
/// does not, naming it and the gain ("roll: Kr[3] is 12.5, its weights give -12.5 (…)"), or why its
/// weights give no rows ("roll: its weights give no gain rows: …"). A gain matches when it is within
/// kRowRecomputeTolerance of the largest gain of its kind, stored or recomputed: Kx[0] and Kr[0], Kr[2],
/// … (on positions, 1/s²); Kx[1], Kc and Kr[1], Kr[3], … (on velocities, 1/s); Ki alone. (Rows and
/// weights are stored in float, the rows computed from the weights before they were rounded: measured
/// differences up to 4e-7 of that scale, over random weights P, Q 1e-3..1e5, R 1e-5..1e3, I 1e-2..1e13,
/// ts 1 ms..1 s, N 1..32, both laws.) Rows whose reference gains were folded by without_look_ahead
/// (tune.hpp) are not their weights' rows and are reported. What the firmware checks without
/// recomputing, and why that is enough on the target: platform/gain_table.hpp.
std::string gain_rows_mismatch(const GainTable& table);

/// load_gain_table (the firmware's checks) and gain_rows_mismatch: a table whose rows are not its
/// weights' is refused too. Throws ConfigError("PATH: …").
GainTable load_checked_gain_table(const std::string& path);

std::vector<uint8_t> serialize(const GainTable& table);
/// The C++ header: the blob as the array `kGainTableBlob` in namespace `ns`, plus a readable
/// comment of every axis; `origin` (the command that made it) goes into the first line.
std::string gain_table_header(const GainTable& table, const std::vector<uint8_t>& bytes, const std::string& origin,
                              const std::string& ns = "sixdof::generated");

}  // namespace sixdof
