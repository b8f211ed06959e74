// The JSON summary of a closed-loop run (sixdof-sim, the demo, the tuner's report).
#pragma once

#include <nlohmann/json.hpp>

#include "tools/sim/closed_loop.hpp"

namespace sixdof {

inline const char* axis_name(int i) {
  static const char* names[kAxes] = {"x", "y", "z", "roll", "pitch", "yaw"};
  return names[i];
}

inline nlohmann::json summary_json(const Scenario& s, const SimResult& r) {
  nlohmann::json axes;
  for (int i = 0; i < kAxes; ++i) {
    const AxisMetrics& m = r.axes[i];
    axes[axis_name(i)] = {{"unit", i < 3 ? "mm" : "deg"},       {"cumulative_abs_error", m.cumulative_abs_error},
                          {"rms_error", m.rms_error},           {"peak_error", m.peak_error},
                          {"control_energy", m.control_energy}, {"loss", r.loss[i]}};
  }
  nlohmann::json ends = nlohmann::json::array();
  for (const MoveEnd& m : r.move_ends) {
    nlohmann::json e, e200;
    for (int i = 0; i < kAxes; ++i) {
      e[axis_name(i)] = m.error[i];
      e200[axis_name(i)] = m.max_error_after_200ms[i];
    }
    ends.push_back({{"planned_end_s", m.planned_end},
                    {"settle_s", m.settle_s},
                    {"command_restarts", m.command_restarts},
                    {"final_error", e},
                    {"max_error_after_200ms", e200}});
  }
  return {{"scenario", s.source},
          {"controller", to_string(s.controller)},
          {"velocity_law", s.law == VelocityLaw::Paper ? "paper" : "exact"},
          {"ts", s.ts},
          {"ok", r.ok},
          {"failure", r.failure},
          {"axes", axes},
          {"moves", ends},
          {"fk", {{"mean_iterations", r.fk_iterations_mean}, {"max_iterations", r.fk_iterations_max}}}};
}

}  // namespace sixdof
