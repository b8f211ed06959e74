#include "tools/kin/kin_json.hpp"

#include <vector>

#include "tools/common/readable.hpp"
#include "tools/kin/kin_arguments.hpp"

namespace sixdof {

/// JSON text for stdout; a string that is not UTF-8 (a file name) is shown with U+FFFD, never a throw.
std::string json_text(const nlohmann::json& j) {
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

nlohmann::json json_array(const Vector6<double>& v) { return std::vector<double>(v.data(), v.data() + 6); }

/// One entry per (limit, leg): {"leg", "limit", and for the stroke limits "length" and "bound"}; legs in
/// `below` (legs_below_base) add {"leg", "limit": "below_base"}.
nlohmann::json violations_json(const IkResult<double>& ik, const Geometry<double>& g, uint8_t below) {
  nlohmann::json list = nlohmann::json::array();
  for (int l = 0; l < int(LegLimit::Count); ++l) {
    for (int i = 0; i < kLegs; ++i) {
      if (!ik.violates(LegLimit(l), i)) continue;
      nlohmann::json v = {{"leg", i + 1}, {"limit", to_string(LegLimit(l))}};
      if (LegLimit(l) == LegLimit::LegMin) v["bound"] = g.leg_min;
      if (LegLimit(l) == LegLimit::LegMax) v["bound"] = g.leg_max;
      if (LegLimit(l) <= LegLimit::LegMax) v["length"] = ik.lengths(i);
      list.push_back(v);
    }
  }
  for (int i = 0; i < kLegs; ++i) {
    if ((below >> i) & 1u) list.push_back({{"leg", i + 1}, {"limit", "below_base"}});
  }
  return list;
}

/// The stroke limits checked on measured lengths alone (FK did not find a pose to check the rest at).
nlohmann::json length_violations_json(const Vector6<double>& lengths, const Geometry<double>& g) {
  IkResult<double> ik;
  ik.lengths = lengths;
  for (int i = 0; i < kLegs; ++i) {
    if (lengths(i) < g.leg_min) ik.violations[int(LegLimit::LegMin)] |= uint8_t(1u << i);
    if (lengths(i) > g.leg_max) ik.violations[int(LegLimit::LegMax)] |= uint8_t(1u << i);
  }
  return violations_json(ik, g, 0);
}

/// The violations by limit for a message: "leg_max on legs 1, 2 (up to 0.8 m, limit 0.75 m); below_base on leg 3".
std::string describe(const nlohmann::json& violations, const char* only) {
  std::string s;
  for (const char* limit : {"leg_min", "leg_max", "base_joint_angle", "platform_joint_angle", "below_base"}) {
    if (only != nullptr && std::string(only) != limit) continue;
    std::string legs;
    int count = 0;
    double extreme = std::string(limit) == "leg_min" ? 1e300 : -1e300, bound = 0;
    for (const auto& v : violations) {
      if (v["limit"] != limit) continue;
      legs += (legs.empty() ? "" : ", ") + std::to_string(v["leg"].get<int>());
      ++count;
      if (v.contains("length")) {
        const double l = v["length"].get<double>();
        extreme = std::string(limit) == "leg_min" ? std::min(extreme, l) : std::max(extreme, l);
        bound = v["bound"].get<double>();
      }
    }
    if (count == 0) continue;
    s += (s.empty() ? "" : "; ") + std::string(limit) + (count == 1 ? " on leg " : " on legs ") + legs;
    if (std::string(limit) == "leg_min" || std::string(limit) == "leg_max")
      s += std::string(" (") + (std::string(limit) == "leg_min" ? "down to " : "up to ") + readable(extreme) +
           " m, limit " + readable(bound) + " m)";
  }
  return s;
}

/// The axes where `pose` leaves the [workspace] box about home: {"axis", "value", "min", "max"}.
nlohmann::json outside_json(const PlatformConfig& c, const Vector6<double>& pose) {
  nlohmann::json list = nlohmann::json::array();
  for (int i = 0; i < 6; ++i) {
    const double lo = c.geometry.home(i) - c.workspace.half_range(i),
                 hi = c.geometry.home(i) + c.workspace.half_range(i);
    if (pose(i) < lo || pose(i) > hi)
      list.push_back({{"axis", kPoseAxisNames[i]}, {"value", pose(i)}, {"min", lo}, {"max", hi}});
  }
  return list;
}

/// The condition number for JSON: null when singular (JSON has no infinity; "status" says "singular").
nlohmann::json condition_json(const JacobianResult<double>& j) {
  return j.status == JacobianStatus::Singular ? nlohmann::json(nullptr) : nlohmann::json(j.condition);
}

}  // namespace sixdof
