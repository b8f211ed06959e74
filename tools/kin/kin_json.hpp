// sixdof-kin's JSON answers: the violations, the workspace box, the condition number (README "sixdof-kin").
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "platform/inverse_kinematics.hpp"
#include "platform/jacobian.hpp"
#include "tools/common/platform_config.hpp"

namespace sixdof {

/// JSON text for stdout; a string that is not UTF-8 (a file name) is shown with U+FFFD, never a throw.
std::string json_text(const nlohmann::json& j);
nlohmann::json json_array(const Vector6<double>& v);
/// One entry per (limit, leg): {"leg", "limit", and for the stroke limits "length" and "bound"}; legs in
/// `below` (legs_below_base) add {"leg", "limit": "below_base"}.
nlohmann::json violations_json(const IkResult<double>& ik, const Geometry<double>& g, uint8_t below);
/// The stroke limits checked on measured lengths alone (FK did not find a pose to check the rest at).
nlohmann::json length_violations_json(const Vector6<double>& lengths, const Geometry<double>& g);
/// The violations by limit for a message: "leg_max on legs 1, 2 (up to 0.8 m, limit 0.75 m); below_base on leg 3".
std::string describe(const nlohmann::json& violations, const char* only = nullptr);
/// The axes where `pose` leaves the [workspace] box about home: {"axis", "value", "min", "max"}.
nlohmann::json outside_json(const PlatformConfig& c, const Vector6<double>& pose);
/// The condition number for JSON: null when singular (JSON has no infinity; "status" says "singular").
nlohmann::json condition_json(const JacobianResult<double>& j);

}  // namespace sixdof
