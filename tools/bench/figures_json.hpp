// --json FILE of the benchmark programs: their figures, read by tools/bench/bench_report.py.
#pragma once

#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace sixdof::bench {

/// Writes `figures` to `path` (nothing when `path` is empty); throws when the file cannot be written.
inline void write_figures(const std::string& path, const nlohmann::json& figures) {
  if (path.empty()) return;
  std::ofstream f(path);
  f << figures.dump(1) << "\n";
  if (!f.flush()) throw std::runtime_error(path + ": cannot write the figures");
}

}  // namespace sixdof::bench
