// sixdof-kin's command-line values: six numbers, a pose in SI units, leg lengths (README "sixdof-kin").
#pragma once

#include <stdexcept>
#include <string>

#include "platform/types.hpp"

namespace sixdof {

/// Bad command-line input; what() is the whole message ("--pose: x must be from -100 to 100 m, not 250").
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

inline constexpr const char* kPoseAxisNames[6] = {"x", "y", "z", "roll", "pitch", "yaw"};

/// Six comma-separated finite numbers; `option` names them in the message.
Vector6<double> parse_six(const std::string& text, const char* option);
/// A pose in SI units: x, y, z within ±100 m, the angles within ±π rad (a pose in mm or degrees is refused).
Vector6<double> parse_pose(const std::string& text, const char* option);
/// Six leg lengths, each in (0, 100] m.
Vector6<double> parse_lengths(const std::string& text);

}  // namespace sixdof
