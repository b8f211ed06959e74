#include "tools/common/platform_config.hpp"

#include <sys/stat.h>

#include <Eigen/SVD>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <vector>

#include "platform/inverse_kinematics.hpp"
#include "platform/jacobian.hpp"
#include "platform/mpr_seed.hpp"
#include "tools/common/byte_files.hpp"
#include "tools/common/toml_reader.hpp"

namespace sixdof {
namespace {

// The documented ranges of the platform file (README "The platform file"; firmware/config/default.toml).
// Every value the firmware stores as float stays far inside float's range with them.
constexpr double kMaxCoordinate = 100;                           ///< m: joints, home position, offsets, workspace box
constexpr double kMinLeg = 0.001, kMaxLeg = 100;                 ///< m
constexpr double kMinJointAngle = 0.001, kMaxJointAngle = 3.14;  ///< rad
constexpr double kMinCondition = 2, kMaxCondition = 1e7;
constexpr double kMaxAttitude = 1.2;  ///< rad: the FK's attitude bound (FkOptions::max_angle)
constexpr double kMinLimit = 1e-6;    ///< the smallest motion limit, PI gain, ...
constexpr double kMaxVelocity = 100, kMaxAcceleration = 1e4, kMaxJerk = 1e6;  ///< per axis, SI
constexpr double kMaxLegVelocity = 100;                                       ///< m/s
constexpr double kMinCountsPerMetre = 1, kMaxCountsPerMetre = 1e9;
constexpr double kMinTs = 1e-4, kMaxTs = 1;  ///< s
constexpr double kMinBusLoadLimit = 0.01, kMaxBusLoadLimit = 1;
constexpr double kMaxPiKp = 1e4, kMaxPiKi = 1e6;
constexpr double kMinHomingSpeed = 0.001;
constexpr double kMaxPivot = 0.5;  ///< m: each pivot component (FirmwareConfig kMaxPivotOffset)
/// Joints of one frame closer than this share of the layout's size coincide; a layout thinner than it is a line.
constexpr double kJointSeparation = 1e-3;
/// A file larger than this is no configuration file (a log, an image, /dev/zero) and is not read.
constexpr size_t kMaxTomlBytes = 4 << 20;
constexpr size_t kMaxKeyParts = 64;

const char* const kAxisNames[6] = {"x", "y", "z", "roll", "pitch", "yaw"};

Vector6<double> to_vector(const std::array<double, 6>& a) { return Eigen::Map<const Vector6<double>>(a.data()); }

std::string describe(const IkResult<double>& ik) {
  std::ostringstream s;
  for (int l = 0; l < int(LegLimit::Count); ++l) {
    for (int i = 0; i < kLegs; ++i) {
      if (ik.violates(LegLimit(l), i)) s << " leg " << i + 1 << " violates " << to_string(LegLimit(l)) << ";";
    }
  }
  return s.str();
}

std::string range_text(double lo, double hi, const char* unit) {
  return "from " + readable(lo) + " to " + readable(hi) + (*unit ? std::string(" ") + unit : std::string());
}

/// `N` numbers, each from `lo` to `hi`; the message names the element ("[motion] max_jerk[2]").
template <size_t N>
std::array<double, N> numbers_in(const TomlReader& r, const toml::node* n, const std::string& where, double lo,
                                 double hi, const char* unit = "") {
  const std::array<double, N> a = r.numbers<N>(n, where);
  for (size_t i = 0; i < N; ++i) {
    if (!(a[i] >= lo && a[i] <= hi))
      r.fail(where + "[" + std::to_string(i) + "]", "must be " + range_text(lo, hi, unit) + ", not " + readable(a[i]));
  }
  return a;
}

/// An optional integer key (TomlReader::integer: a float, even 3.0, is refused), `fallback` when absent.
long integer_key(const TomlReader& r, const toml::table& t, const char* table, const char* key, long lo, long hi,
                 long fallback) {
  const toml::node* n = t.get(key);
  if (n == nullptr) return fallback;
  if (!n->is_integer() && !n->is_floating_point())
    r.fail(TomlReader::key_name(table, key),
           "must be an integer from " + std::to_string(lo) + " to " + std::to_string(hi));
  return r.integer(t, table, key, lo, hi);
}

/// `N` TOML integers from `lo` to `hi` (an array's elements: "[drives] node_ids[3]").
template <size_t N>
std::array<long, N> integers(const TomlReader& r, const toml::node* n, const std::string& where, long lo, long hi) {
  if (n == nullptr) r.fail(where, "missing");
  const toml::array* a = n->as_array();
  if (a == nullptr) r.fail(where, "must be an array of " + std::to_string(N) + " integers");
  if (a->size() != N) r.fail(where, "must have " + std::to_string(N) + " integers, has " + std::to_string(a->size()));
  std::array<long, N> out{};
  for (size_t i = 0; i < N; ++i) {
    const toml::node* e = a->get(i);
    const std::string at = where + "[" + std::to_string(i) + "]";
    if (e->is_floating_point())
      r.fail(at, "must be an integer (write 3, not 3.0), not " + readable(*e->value<double>()));
    const auto v = e->value<int64_t>();
    if (!e->is_integer() || !v)
      r.fail(at, "must be an integer from " + std::to_string(lo) + " to " + std::to_string(hi));
    if (*v < lo || *v > hi)
      r.fail(at, "must be from " + std::to_string(lo) + " to " + std::to_string(hi) + ", not " + std::to_string(*v));
    out[i] = long(*v);
  }
  return out;
}

/// The axes that the directions of pose space J (nearly) loses mostly move along: "yaw", "x, y and yaw".
/// `all_null`: every direction with a vanishing singular value, else the weakest one only.
std::string weak_axes(const Matrix6<double>& j, bool all_null) {
  const Eigen::JacobiSVD<Matrix6<double>> svd(j, Eigen::ComputeFullV);
  const Vector6<double> sv = svd.singularValues();
  bool axis[6] = {};
  for (int c = 5; c >= 0; --c) {
    if (c < 5 && !(all_null && sv(c) <= 1e-6 * sv(0))) break;
    const Vector6<double> v = svd.matrixV().col(c);
    for (int k = 0; k < 6; ++k) axis[k] = axis[k] || std::fabs(v(k)) >= 0.3 * v.cwiseAbs().maxCoeff();
  }
  std::vector<std::string> names;
  for (int k = 0; k < 6; ++k) {
    if (axis[k]) names.push_back(kAxisNames[k]);
  }
  std::string s;
  for (size_t i = 0; i < names.size(); ++i) s += (i == 0 ? "" : i + 1 == names.size() ? " and " : ", ") + names[i];
  return s;
}

/// Refuses a frame's six joints that cannot carry a platform: two at one point, or all on one line (the
/// platform could turn about it). `where` is the key that placed them.
void check_joint_layout(const TomlReader& r, const std::array<Vector3<double>, kLegs>& p, const std::string& where,
                        const std::string& advice) {
  Vector3<double> centre = Vector3<double>::Zero();
  for (const auto& q : p) centre += q / double(kLegs);
  double size = 0;
  for (const auto& q : p) size = std::max(size, (q - centre).norm());
  if (size < kJointSeparation)
    r.fail(where, "the six joints are all within " + readable(kJointSeparation) + " m of one point: " + advice);
  for (int i = 0; i < kLegs; ++i) {
    for (int j = i + 1; j < kLegs; ++j) {
      const double d = (p[size_t(i)] - p[size_t(j)]).norm();
      if (d < kJointSeparation * size)
        r.fail(where, "joints " + std::to_string(i + 1) + " and " + std::to_string(j + 1) + " coincide (" +
                          readable(d) + " m apart): each leg needs its own joint centre, at least " +
                          readable(kJointSeparation * size) + " m from the others; " + advice);
    }
  }
  Eigen::Matrix<double, kLegs, 3> m;
  for (int i = 0; i < kLegs; ++i) m.row(i) = (p[size_t(i)] - centre).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix<double, kLegs, 3>> svd(m);
  const Vector3<double> s = svd.singularValues();
  if (s(1) < kJointSeparation * s(0))
    r.fail(where, "the six joints lie on one line: the platform could turn about it (a singular layout); " + advice);
}

/// Home must be a pose the controller can hold: reachable, above the base, and well conditioned.
void check_home(const TomlReader& r, const Geometry<double>& g) {
  const LegVectors<double> legs(g, g.home);
  const IkResult<double> ik = check_limits(g, legs);
  if (!ik.reachable()) r.fail("[home] pose", "is not reachable:" + describe(ik));
  for (int i = 0; i < kLegs; ++i) {
    if (!(legs.unit[size_t(i)](2) > 0))
      r.fail("[home] pose", "leg " + std::to_string(i + 1) +
                                " does not point up from its base joint: the platform must be above the base (+z "
                                "of the base frame, as the joint-angle limits assume); raise home z");
  }
  const JacobianResult<double> j = checked_jacobian(g, legs);
  if (j.ok()) return;
  const std::string axes = weak_axes(j.matrix, j.status == JacobianStatus::Singular);
  if (j.status == JacobianStatus::Singular)
    r.fail("[home] pose", "the Jacobian is singular there: the legs cannot resist a motion in " + axes +
                              " (legs parallel, or all meeting one line); move home or change the joint layout, "
                              "for example the platform joints nearer together than the base joints");
  r.fail("[home] pose", "near-singular: the Jacobian's condition number is " + readable(j.condition) +
                            ", above [limits] max_condition = " + readable(g.max_condition) +
                            "; the legs barely resist a motion in " + axes +
                            ": move home, spread the joints, or raise max_condition");
}

/// "[table] key: " for the `key = value` on line `line` (1-based) of a TOML text, "" when there is none.
std::string key_on_line(const std::string& text, size_t line) {
  std::istringstream in(text);
  std::string l, table;
  for (size_t n = 1; std::getline(in, l); ++n) {
    const size_t begin = l.find_first_not_of(" \t");
    if (begin != std::string::npos && l[begin] == '[') table = l.substr(begin, l.find(']', begin) + 1 - begin);
    if (n < line) continue;
    const size_t eq = l.find('=');
    if (eq == std::string::npos || begin == std::string::npos || begin >= eq || l[begin] == '[') return "";
    const std::string key = l.substr(begin, l.find_last_not_of(" \t", eq - 1) + 1 - begin);
    return (table.empty() ? "" : table + " ") + key + ": ";
  }
  return "";
}

}  // namespace

PlatformConfig load_platform_config(const std::string& path) {
  const toml::table root = parse_toml_file(path);
  TomlReader r(path, root);
  r.only_keys(root, "top level", {"geometry", "limits", "home", "workspace", "motion", "mpr", "drives", "control"});

  PlatformConfig c;
  c.source = path;
  Geometry<double>& g = c.geometry;

  const toml::table& limits = r.table("limits");
  r.only_keys(limits, "[limits]",
              {"leg_min", "leg_max", "base_joint_max_angle", "platform_joint_max_angle", "max_condition"});
  g.leg_min = r.number_in(limits, "limits", "leg_min", kMinLeg, kMaxLeg, "m");
  g.leg_max = r.number_in(limits, "limits", "leg_max", kMinLeg, kMaxLeg, "m");
  if (!(g.leg_max > g.leg_min)) r.fail("[limits]", "leg_max must be greater than leg_min");
  for (auto [key, field] : {std::pair{"base_joint_max_angle", &g.base_joint_min_cos},
                            std::pair{"platform_joint_max_angle", &g.platform_joint_min_cos}}) {
    if (limits.get(key) == nullptr) continue;
    *field = std::cos(r.number_in(limits, "limits", key, kMinJointAngle, kMaxJointAngle, "rad"));
  }
  if (limits.get("max_condition") != nullptr)
    g.max_condition = r.number_in(limits, "limits", "max_condition", kMinCondition, kMaxCondition);

  const toml::table& geometry = r.table("geometry");
  if (const toml::node* sym = geometry.get("symmetric")) {
    r.only_keys(geometry, "[geometry]", {"symmetric", "pivot"});
    if (!sym->is_table()) r.fail("[geometry] symmetric", "must be a table");
    const toml::table& t = *sym->as_table();
    r.only_keys(t, "[geometry.symmetric]",
                {"base_radius", "base_half_angle", "platform_radius", "platform_half_angle", "platform_joint_z"});
    const char* n = "geometry.symmetric";
    const double third = M_PI / 3;  // a half angle of 60° puts two pairs' joints on one point
    Geometry<double> s = symmetric_geometry(r.number_in(t, n, "base_radius", kMinLeg, kMaxCoordinate, "m"),
                                            r.number_in(t, n, "base_half_angle", 0, third, "rad"),
                                            r.number_in(t, n, "platform_radius", kMinLeg, kMaxCoordinate, "m"),
                                            r.number_in(t, n, "platform_half_angle", 0, third, "rad"), g.leg_min,
                                            g.leg_max, Vector6<double>::Zero());
    const double z =
        t.get("platform_joint_z") ? r.number_in(t, n, "platform_joint_z", -kMaxCoordinate, kMaxCoordinate, "m") : 0.0;
    for (auto& p : s.platform_joints) p.z() = z;
    g.base_joints = s.base_joints;
    g.platform_joints = s.platform_joints;
    const std::string advice = "choose a half angle strictly between 0 and " + readable(third) + " rad";
    check_joint_layout(r, g.base_joints, "[geometry.symmetric] base_radius, base_half_angle", advice);
    check_joint_layout(r, g.platform_joints, "[geometry.symmetric] platform_radius, platform_half_angle", advice);
  } else {
    r.only_keys(geometry, "[geometry]", {"base_joints", "platform_joints", "pivot"});
    g.base_joints = r.joints(geometry, "base_joints");
    g.platform_joints = r.joints(geometry, "platform_joints");
    for (auto [key, joints] :
         {std::pair{"base_joints", &g.base_joints}, std::pair{"platform_joints", &g.platform_joints}}) {
      for (int i = 0; i < kLegs; ++i) {
        for (int k = 0; k < 3; ++k) {
          const double v = (*joints)[size_t(i)](k);
          if (std::fabs(v) > kMaxCoordinate)
            r.fail(TomlReader::key_name("geometry", key) + "[" + std::to_string(i) + "][" + std::to_string(k) + "]",
                   "must be " + range_text(-kMaxCoordinate, kMaxCoordinate, "m") + ", not " + readable(v));
        }
      }
      check_joint_layout(r, *joints, TomlReader::key_name("geometry", key),
                         "place the six joints around the frame's origin, for example in three pairs on a circle");
    }
  }

  if (const toml::node* pivot = geometry.get("pivot")) {
    const auto p = r.numbers<3>(pivot, "[geometry] pivot");
    for (size_t i = 0; i < 3; ++i) {
      if (!(std::fabs(p[i]) <= kMaxPivot))
        r.fail("[geometry] pivot[" + std::to_string(i) + "]", "each component must be within ±" + readable(kMaxPivot) +
                                                                  " m of the platform origin, not " + readable(p[i]));
      c.pivot(int(i)) = p[i];
    }
  }

  const toml::table& home = r.table("home");
  r.only_keys(home, "[home]", {"pose"});
  const auto home_pose = r.numbers<6>(home.get("pose"), "[home] pose");
  for (size_t i = 0; i < 6; ++i) {
    const double bound = i < 3 ? kMaxCoordinate : kMaxAttitude;
    if (!(std::fabs(home_pose[i]) <= bound))
      r.fail("[home] pose[" + std::to_string(i) + "]", std::string(kAxisNames[i]) + " must be " +
                                                           range_text(-bound, bound, i < 3 ? "m" : "rad") + ", not " +
                                                           readable(home_pose[i]));
  }
  g.home = to_vector(home_pose);
  check_home(r, g);

  const toml::table& ws = r.table("workspace");
  r.only_keys(ws, "[workspace]", {"translation", "rotation"});
  const auto tr = numbers_in<3>(r, ws.get("translation"), "[workspace] translation", 0, kMaxCoordinate, "m");
  const auto rot = numbers_in<3>(r, ws.get("rotation"), "[workspace] rotation", 0, kMaxAttitude, "rad");
  for (size_t i = 0; i < 3; ++i) {
    if (!(std::fabs(g.home(int(i) + 3)) + rot[i] < kMaxAttitude))
      r.fail("[workspace] rotation[" + std::to_string(i) + "]",
             std::string(kAxisNames[i + 3]) + ": home ± rotation must stay below " + readable(kMaxAttitude) +
                 " rad (the FK's attitude bound), not reach " + readable(std::fabs(g.home(int(i) + 3)) + rot[i]));
    c.workspace.half_range(int(i)) = tr[i];
    c.workspace.half_range(int(i) + 3) = rot[i];
  }

  const toml::table& motion = r.table("motion");
  r.only_keys(motion, "[motion]", {"max_velocity", "max_acceleration", "max_jerk", "max_leg_velocity"});
  c.motion.velocity =
      numbers_in<6>(r, motion.get("max_velocity"), "[motion] max_velocity", kMinLimit, kMaxVelocity, "(m/s, rad/s)");
  c.motion.acceleration = numbers_in<6>(r, motion.get("max_acceleration"), "[motion] max_acceleration", kMinLimit,
                                        kMaxAcceleration, "(m/s^2, rad/s^2)");
  c.motion.jerk =
      numbers_in<6>(r, motion.get("max_jerk"), "[motion] max_jerk", kMinLimit, kMaxJerk, "(m/s^3, rad/s^3)");
  c.motion.leg_velocity = r.number_in(motion, "motion", "max_leg_velocity", kMinLimit, kMaxLegVelocity, "m/s");

  const toml::table& mpr = r.table("mpr", false);
  r.only_keys(mpr, "[mpr]", {"degree", "samples", "seed"});
  c.mpr.degree = int(integer_key(r, mpr, "mpr", "degree", 1, kMprMaxDegree, c.mpr.degree));
  c.mpr.samples = int(integer_key(r, mpr, "mpr", "samples", kMprMinSamples, kMprMaxSamples, c.mpr.samples));
  if (c.mpr.samples < mpr_min_samples(c.mpr.degree))
    r.fail("[mpr] samples", "degree " + std::to_string(c.mpr.degree) + " needs at least " +
                                std::to_string(mpr_min_samples(c.mpr.degree)) + " (" +
                                std::to_string(kMprSamplesPerTerm) + " per polynomial term), not " +
                                std::to_string(c.mpr.samples));
  c.mpr.seed = uint64_t(integer_key(r, mpr, "mpr", "seed", 0, std::numeric_limits<long>::max(), long(c.mpr.seed)));

  const toml::table& drives = r.table("drives", false);
  r.only_keys(drives, "[drives]", {"node_ids", "counts_per_metre", "offset", "heartbeat_ms", "tpdo_missing_cycles"});
  if (drives.get("node_ids")) {
    const auto ids = integers<6>(r, drives.get("node_ids"), "[drives] node_ids", 1, 127);
    for (size_t i = 0; i < 6; ++i) {
      for (size_t j = 0; j < i; ++j) {
        if (ids[j] == ids[i]) r.fail("[drives] node_ids", "must be distinct");
      }
      c.drives.node_id[i] = int(ids[i]);
    }
  }
  if (drives.get("counts_per_metre"))
    c.drives.counts_per_metre = numbers_in<6>(r, drives.get("counts_per_metre"), "[drives] counts_per_metre",
                                              kMinCountsPerMetre, kMaxCountsPerMetre, "counts/m");
  if (drives.get("offset"))
    c.drives.offset_m = numbers_in<6>(r, drives.get("offset"), "[drives] offset", -kMaxCoordinate, kMaxCoordinate, "m");
  // The drives report positions as 32-bit counts (CiA 402 position actual): the whole stroke must fit.
  for (size_t i = 0; i < 6; ++i) {
    const double reach =
        std::max(std::fabs(g.leg_min - c.drives.offset_m[i]), std::fabs(g.leg_max - c.drives.offset_m[i]));
    const double counts = reach * c.drives.counts_per_metre[i];
    if (counts > double(std::numeric_limits<int32_t>::max()))
      r.fail("[drives] counts_per_metre[" + std::to_string(i) + "]",
             "leg " + std::to_string(i + 1) + " between leg_min and leg_max is up to " + readable(counts) +
                 " counts from its offset, beyond the drives' 32-bit position (2147483647): lower counts_per_metre "
                 "or correct offset");
  }
  c.drives.heartbeat_ms = int(integer_key(r, drives, "drives", "heartbeat_ms", 1, 5000, c.drives.heartbeat_ms));
  c.drives.tpdo_missing_cycles =
      int(integer_key(r, drives, "drives", "tpdo_missing_cycles", 1, 100, c.drives.tpdo_missing_cycles));

  const toml::table& control = r.table("control", false);
  r.only_keys(control, "[control]",
              {"ts", "bitrate", "bus_load_limit", "supervisor_heartbeat_timeout_ms", "telemetry_divider", "pi_kp",
               "pi_ki", "homing_speed"});
  if (control.get("ts")) c.control.ts = r.number_in(control, "control", "ts", kMinTs, kMaxTs, "s");
  c.control.bitrate = int(integer_key(r, control, "control", "bitrate", 10000, 1000000, c.control.bitrate));
  if (control.get("bus_load_limit"))
    c.control.bus_load_limit =
        r.number_in(control, "control", "bus_load_limit", kMinBusLoadLimit, kMaxBusLoadLimit, "(1 = the whole bus)");
  c.control.supervisor_heartbeat_timeout_ms = int(integer_key(r, control, "control", "supervisor_heartbeat_timeout_ms",
                                                              0, 60000, c.control.supervisor_heartbeat_timeout_ms));
  c.control.telemetry_divider =
      int(integer_key(r, control, "control", "telemetry_divider", 1, 255, c.control.telemetry_divider));
  if (control.get("pi_kp"))
    c.control.pi_kp = numbers_in<6>(r, control.get("pi_kp"), "[control] pi_kp", kMinLimit, kMaxPiKp, "1/s");
  if (control.get("pi_ki"))
    c.control.pi_ki = numbers_in<6>(r, control.get("pi_ki"), "[control] pi_ki", 0, kMaxPiKi, "1/s^2");
  if (control.get("homing_speed"))
    c.control.homing_speed =
        r.number_in(control, "control", "homing_speed", kMinHomingSpeed, 1, "(a fraction of the [motion] limits)");
  return c;
}

toml::table parse_toml_file(const std::string& path) {
  const std::string text = read_input_file(path, kMaxTomlBytes, "a TOML file");
  // toml++ follows a dotted key part by part on the stack: tens of thousands of parts overflow it. No
  // configuration key has more than a few; a line whose key has more than kMaxKeyParts is refused.
  {
    size_t line = 1, dots = 0;
    bool in_key = true;
    for (const char c : text) {
      if (c == '\n') {
        ++line;
        dots = 0;
        in_key = true;
      } else if (c == '=' || c == '"' || c == '\'' || c == '#') {
        in_key = false;  // the value (or a quoted key) starts: only bare keys are counted
      } else if (c == '.' && in_key && ++dots >= kMaxKeyParts) {
        throw ConfigError(path + ":" + std::to_string(line) + ": a key of more than " + std::to_string(kMaxKeyParts) +
                          " dotted parts: not a configuration key");
      }
    }
  }
  try {
    return toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << path;
    if (e.source().begin.line != 0) s << ":" << e.source().begin.line << ":" << e.source().begin.column;
    std::string what(e.description());
    // toml++ has checked the number's syntax before converting it, so a conversion that fails is a number
    // beyond double's range (1e400) or too near 0 (1e-400).
    const std::string tail = " could not be interpreted as a value";
    const size_t quote = what.find('\'');
    if (what.find("floating-point") != std::string::npos && quote != std::string::npos &&
        what.size() >= quote + tail.size() && what.compare(what.size() - tail.size(), tail.size(), tail) == 0) {
      const std::string number = what.substr(quote, what.size() - tail.size() - quote);  // with its quotes
      what = key_on_line(text, e.source().begin.line) + "the number " + number +
             " is out of range (a magnitude above 1.8e+308, or below 2.2e-308 and not 0)";
    }
    s << ": " << what;
    throw ConfigError(s.str());
  }
}

std::string default_config_path() { return SIXDOF_DEFAULT_CONFIG; }

}  // namespace sixdof
