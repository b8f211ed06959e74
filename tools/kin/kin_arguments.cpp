#include "tools/kin/kin_arguments.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "tools/common/readable.hpp"

namespace sixdof {
namespace {

// The options' ranges (README "sixdof-kin"): SI units, so a pose in mm or degrees is refused, not computed.
constexpr double kMaxPosition = 100;  ///< m, |x|, |y|, |z| of --pose and --guess
constexpr double kMaxAngle = M_PI;    ///< rad, |roll|, |pitch|, |yaw|
constexpr double kMaxLength = 100;    ///< m, --lengths

std::string trimmed(const std::string& s) {
  const size_t begin = s.find_first_not_of(" \t");
  if (begin == std::string::npos) return "";
  return s.substr(begin, s.find_last_not_of(" \t") - begin + 1);
}

}  // namespace

Vector6<double> parse_six(const std::string& text, const char* option) {
  const std::string o(option);
  std::vector<std::string> items;
  for (size_t start = 0;;) {
    const size_t comma = text.find(',', start);
    items.push_back(trimmed(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (items.size() == 1 && items[0].empty()) throw InputError(o + ": expected 6 comma-separated numbers, got none");
  Vector6<double> v = Vector6<double>::Zero();
  for (size_t i = 0; i < items.size(); ++i) {
    const std::string& item = items[i];
    if (item.empty()) {
      const char* hint = i + 1 == items.size() ? "a trailing comma?"
                         : i == 0              ? "a leading comma?"
                                               : "two commas in a row?";
      throw InputError(o + ": number " + std::to_string(i + 1) + " is empty (" + hint +
                       "): expected 6 comma-separated numbers");
    }
    errno = 0;
    char* end = nullptr;
    const double value = std::strtod(item.c_str(), &end);
    if (end == item.c_str() || *end != '\0' || std::isnan(value))
      throw InputError(o + ": '" + item + "' is not a number");
    if (std::isinf(value)) {
      if (errno == ERANGE)
        throw InputError(o + ": '" + item + "' is out of range (beyond 1.8e+308; and see the ranges in --help)");
      throw InputError(o + ": '" + item + "' is not finite");
    }
    if (i < 6) v(int(i)) = value;
  }
  if (items.size() != 6)
    throw InputError(o + ": expected 6 comma-separated numbers, got " + std::to_string(items.size()));
  return v;
}

Vector6<double> parse_pose(const std::string& text, const char* option) {
  const Vector6<double> p = parse_six(text, option);
  for (int i = 0; i < 6; ++i) {
    const double bound = i < 3 ? kMaxPosition : kMaxAngle;
    if (!(std::fabs(p(i)) <= bound))
      throw InputError(std::string(option) + ": " + kPoseAxisNames[i] + " must be from " + readable(-bound) + " to " +
                       readable(bound) + (i < 3 ? " m" : " rad") + ", not " + readable(p(i)) +
                       " (SI units: m and rad)");
  }
  return p;
}

Vector6<double> parse_lengths(const std::string& text) {
  const Vector6<double> l = parse_six(text, "--lengths");
  for (int i = 0; i < 6; ++i) {
    if (!(l(i) > 0 && l(i) <= kMaxLength))
      throw InputError("--lengths: leg " + std::to_string(i + 1) + " must be positive and at most " +
                       readable(kMaxLength) + " m, not " + readable(l(i)));
  }
  return l;
}

}  // namespace sixdof
