#include "tools/kin/kin_cli.hpp"

#include <sys/stat.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <new>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "platform/forward_kinematics.hpp"
#include "tools/common/byte_files.hpp"
#include "tools/common/mpr_fit.hpp"
#include "tools/common/output_file.hpp"
#include "tools/common/workspace.hpp"
#include "tools/kin/kin_bench.hpp"

namespace sixdof {
namespace {

constexpr int kOk = 0, kUnusable = 1, kBadInput = 2;

// The options' ranges (README "sixdof-kin"): SI units, so a pose in mm or degrees is refused, not computed.
constexpr double kMaxPosition = 100;  ///< m, |x|, |y|, |z| of --pose and --guess
constexpr double kMaxAngle = M_PI;    ///< rad, |roll|, |pitch|, |yaw|
constexpr double kMaxLength = 100;    ///< m, --lengths
/// An MPR table of degree 4 is about 30 kB of JSON; a larger --mpr file is not one.
constexpr size_t kMaxTableBytes = 16 << 20;

const char* const kAxisNames[6] = {"x", "y", "z", "roll", "pitch", "yaw"};

/// Bad command-line input; what() is the whole message.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::string trimmed(const std::string& s) {
  const size_t begin = s.find_first_not_of(" \t");
  if (begin == std::string::npos) return "";
  return s.substr(begin, s.find_last_not_of(" \t") - begin + 1);
}

/// Six comma-separated finite numbers.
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

/// A pose in SI units: x, y, z within ±kMaxPosition m, the angles within ±π rad.
Vector6<double> parse_pose(const std::string& text, const char* option) {
  const Vector6<double> p = parse_six(text, option);
  for (int i = 0; i < 6; ++i) {
    const double bound = i < 3 ? kMaxPosition : kMaxAngle;
    if (!(std::fabs(p(i)) <= bound))
      throw InputError(std::string(option) + ": " + kAxisNames[i] + " must be from " + readable(-bound) + " to " +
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

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

/// JSON text for stdout; a string that is not UTF-8 (a file name) is shown with U+FFFD, never a throw.
std::string dump(const nlohmann::json& j) { return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace); }

nlohmann::json to_json(const Vector6<double>& v) { return std::vector<double>(v.data(), v.data() + 6); }

std::string read_text_file(const std::string& path) { return read_input_file(path, kMaxTableBytes, "an MPR table"); }

/// Fails early, before a fit of seconds, for an output that cannot be made.
void check_output_path(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code e;
  if (fs::is_directory(path, e)) throw InputError("--out: " + path + " is a directory, not a file");
  const fs::path folder = fs::path(path).has_parent_path() ? fs::path(path).parent_path() : fs::path(".");
  if (!fs::is_directory(folder, e))
    throw InputError("--out: " + path + ": its folder " + folder.string() + " does not exist or is not a directory");
}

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
std::string describe(const nlohmann::json& violations, const char* only = nullptr) {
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
      list.push_back({{"axis", kAxisNames[i]}, {"value", pose(i)}, {"min", lo}, {"max", hi}});
  }
  return list;
}

/// The condition number for JSON: null when singular (JSON has no infinity; "status" says "singular").
nlohmann::json condition_json(const JacobianResult<double>& j) {
  return j.status == JacobianStatus::Singular ? nlohmann::json(nullptr) : nlohmann::json(j.condition);
}

int run(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  CLI::App app{
      "sixdof-kin: kinematics of a 6-UPS platform (SI units, JSON on stdout). Exit status: 0 done, 1 "
      "computed but not usable (the JSON says why), 2 bad input.",
      "sixdof-kin"};
  app.require_subcommand(1);
  std::string geometry_path = default_config_path();
  app.add_option("--geometry", geometry_path, "platform TOML file (default: firmware/config/default.toml)");

  std::string pose_text, lengths_text, guess_text, seed = "mpr", mpr_path, out_path;
  MprSettings fit_settings;
  bool degree_set = false;
  int repeats = 5;
  const std::string pose_help = "x,y,z,roll,pitch,yaw (m, rad; |x|,|y|,|z| <= 100 m, angles within +-pi)";

  CLI::App* ik = app.add_subcommand("ik", "leg lengths and reachability of a pose");
  ik->add_option("--pose", pose_text, pose_help)->required();
  CLI::App* fk = app.add_subcommand("fk",
                                    "pose from six leg lengths (Newton-Raphson); not usable (exit 1) unless it "
                                    "is in the workspace: reachable, above the base, in the [workspace] box");
  fk->add_option("--lengths", lengths_text, "l1,...,l6 (m, each in (0, 100])")->required();
  CLI::Option* guess_opt = fk->add_option("--guess", guess_text, "warm start pose: " + pose_help);
  fk->add_option("--seed", seed, "cold-start seed when no --guess: mpr (default) or home")
      ->check(CLI::IsMember({"mpr", "home"}))
      ->excludes(guess_opt);
  fk->add_option("--mpr", mpr_path, "MPR table (JSON from fit-mpr) for --seed mpr; default: fit it from the geometry");
  CLI::App* jac = app.add_subcommand("jacobian", "Jacobian (leg velocities per pose rate) and its condition");
  jac->add_option("--pose", pose_text, pose_help)->required();
  CLI::App* fit = app.add_subcommand("fit-mpr", "fit the MPR seed and write its table");
  fit->add_option("--out", out_path, "output: .hpp/.h (C++ header for the firmware) or .json")->required();
  fit->add_option("--degree", fit_settings.degree, "polynomial degree (default from [mpr])")
      ->check(CLI::Range(1, kMprMaxDegree))
      ->each([&degree_set](const std::string&) { degree_set = true; });
  CLI::App* bench = app.add_subcommand("bench", "benchmark FK, IK and the Jacobian (a table, not a test)");
  bench->add_option("--repeats", repeats, "timing repeats (best is reported), 1 to 100")->check(CLI::Range(1, 100));

  // The top level's options (--geometry) also after the subcommand, as README "sixdof-kin" says.
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) sub->fallthrough();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) {  // --help: the help on stdout
      app.exit(e, out, err);
      return kOk;
    }
    err << "sixdof-kin: " << e.what() << " (--help lists the options)\n";
    return kBadInput;
  }

  const PlatformConfig config = load_platform_config(geometry_path);
  const Geometry<double>& g = config.geometry;

  if (*ik) {
    const Vector6<double> pose = parse_pose(pose_text, "--pose");
    const IkResult<double> r = inverse_kinematics(g, pose);
    const uint8_t below = legs_below_base(g, pose);
    const nlohmann::json violations = violations_json(r, g, below);
    const bool reachable = r.reachable() && below == 0;
    out << dump({{"lengths", to_json(r.lengths)}, {"reachable", reachable}, {"violations", violations}}) << "\n";
    if (!reachable) {
      err << "sixdof-kin: pose is not reachable (see \"violations\"): " << describe(violations) << "\n";
      return kUnusable;
    }
    return kOk;
  }
  if (*fk) {
    const Vector6<double> lengths = parse_lengths(lengths_text);
    if (!mpr_path.empty() && (!guess_text.empty() || seed != "mpr"))
      throw InputError("--mpr: only the MPR seed uses a table; drop --mpr, or --guess and --seed home");
    Vector6<double> start = g.home;
    std::string start_name = "home";
    if (!guess_text.empty()) {
      start = parse_pose(guess_text, "--guess");
      start_name = "guess";
    } else if (seed == "mpr") {
      const MprFit table =
          mpr_path.empty() ? fit_mpr(config, config.mpr) : parse_mpr_json(read_text_file(mpr_path), mpr_path);
      MprSeed<double> s;
      s.load(table.table());
      start = s(lengths);
      start_name = "mpr";
    }
    const FkResult<double> r = forward_kinematics(g, lengths, start);
    // The answer is usable only inside the workspace: converged, reachable, above the base, well
    // conditioned and in the [workspace] box; "status" names the first problem, the lists give them all.
    std::string status = "ok", message;
    nlohmann::json violations, outside = nlohmann::json::array(), condition = nullptr;
    if (!r.converged) {
      status = "not_converged";
      violations = length_violations_json(lengths, g);
      message = std::string("forward kinematics did not converge: ") + to_string(r.reason);
      if (!violations.empty()) message += "; the lengths violate the limits: " + describe(violations);
    } else {
      const LegVectors<double> legs(g, r.pose);
      const uint8_t below = legs_below_base(g, r.pose);
      const IkResult<double> limits = check_limits(g, legs);
      const JacobianResult<double> j = checked_jacobian(g, legs);
      violations = violations_json(limits, g, below);
      outside = outside_json(config, r.pose);
      condition = condition_json(j);
      if (below != 0) {
        status = "below_base";
        message = "the pose found is at or below the base (" + describe(violations, "below_base") +
                  ": the legs point down): the mirror assembly of these lengths; start above the base (--seed mpr, "
                  "or another --guess)";
      } else if (!limits.reachable()) {
        status = "unreachable";
        message = "the lengths give a pose that violates the limits (see \"violations\"): " + describe(violations);
      } else if (!j.ok()) {
        status = to_string(j.status);
        message = "the pose found is near-singular (" + std::string(to_string(j.status)) + ", condition " +
                  (j.status == JacobianStatus::Singular ? std::string("infinite") : readable(j.condition)) +
                  ", limit " + readable(g.max_condition) + ")";
      } else if (!outside.empty()) {
        status = "outside_workspace";
        message = "the pose found is outside the [workspace] box about home (see \"outside\"):";
        for (const auto& o : outside)
          message += " " + o["axis"].get<std::string>() + " = " + readable(o["value"].get<double>()) + " not in [" +
                     readable(o["min"].get<double>()) + ", " + readable(o["max"].get<double>()) + "];";
        message.pop_back();
      }
    }
    out << dump({{"pose", to_json(r.pose)},
                 {"converged", r.converged},
                 {"iterations", r.iterations},
                 {"residual", r.residual},
                 {"reason", to_string(r.reason)},
                 {"start", start_name},
                 {"usable", status == "ok"},
                 {"status", status},
                 {"violations", violations},
                 {"outside", outside},
                 {"condition", condition}})
        << "\n";
    if (status != "ok") {
      err << "sixdof-kin: " << message << "\n";
      return kUnusable;
    }
    return kOk;
  }
  if (*jac) {
    const Vector6<double> pose = parse_pose(pose_text, "--pose");
    const LegVectors<double> legs(g, pose);
    const JacobianResult<double> r = checked_jacobian(g, legs);
    const IkResult<double> limits = check_limits(g, legs);
    const uint8_t below = legs_below_base(g, pose);
    const nlohmann::json violations = violations_json(limits, g, below);
    const bool reachable = limits.reachable() && below == 0;
    // The first problem: a singular Jacobian, an unreachable pose, then a near-singular one.
    const std::string status = r.status == JacobianStatus::Singular ? "singular"
                               : !reachable                         ? "unreachable"
                                                                    : to_string(r.status);
    nlohmann::json rows = nlohmann::json::array();
    for (int i = 0; i < 6; ++i) rows.push_back(to_json(r.matrix.row(i).transpose()));
    out << dump({{"jacobian", rows},
                 {"condition", condition_json(r)},
                 {"status", status},
                 {"reachable", reachable},
                 {"violations", violations}})
        << "\n";
    if (r.status == JacobianStatus::Singular) {
      err << "sixdof-kin: singular pose: the Jacobian has no inverse (condition infinite)"
          << (reachable ? "" : "; the pose is not reachable either: " + describe(violations)) << "\n";
      return kUnusable;
    }
    if (!reachable) {
      err << "sixdof-kin: pose is not reachable (see \"violations\"): " << describe(violations) << "\n";
      return kUnusable;
    }
    if (!r.ok()) {
      err << "sixdof-kin: near-singular pose (" << to_string(r.status) << ", condition " << readable(r.condition)
          << ", limit " << readable(g.max_condition) << ")\n";
      return kUnusable;
    }
    return kOk;
  }
  if (*fit) {
    const bool header = ends_with(out_path, ".hpp") || ends_with(out_path, ".h");
    const bool json = ends_with(out_path, ".json");
    if (!header && !json) throw InputError("--out: name a .hpp, .h or .json file, not '" + out_path + "'");
    check_output_path(out_path);
    MprSettings s = config.mpr;
    if (degree_set) {
      s.degree = fit_settings.degree;
      if (s.samples < mpr_min_samples(s.degree))
        throw InputError("--degree: degree " + std::to_string(s.degree) + " needs at least " +
                         std::to_string(mpr_min_samples(s.degree)) + " fitting poses, and " + config.source +
                         " has [mpr] samples = " + std::to_string(s.samples));
    }
    const MprFit result = fit_mpr(config, s);
    const std::string name = config.source.substr(config.source.find_last_of('/') + 1);
    // Complete or not at all: a temporary file beside the target, renamed over it once written.
    write_file(out_path, header ? mpr_header(result, name) : mpr_json(result));
    out << dump({{"out", out_path},
                 {"degree", s.degree},
                 {"terms", mpr_term_count(s.degree)},
                 {"samples", s.samples},
                 {"validation",
                  {{"samples", result.error.samples},
                   {"rms_position", result.error.rms_position},
                   {"max_position", result.error.max_position},
                   {"rms_angle", result.error.rms_angle},
                   {"max_angle", result.error.max_angle}}}})
        << "\n";
    return kOk;
  }
  if (*bench) {
    run_kin_bench(config, repeats, out);
    return kOk;
  }
  err << "sixdof-kin: no subcommand (--help lists them)\n";
  return kBadInput;
}

}  // namespace

int run_kin_cli(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  // Every failure is an exit status of the contract with a message, never a crash.
  int code = kBadInput;
  try {
    code = run(argc, argv, out, err);
  } catch (const std::bad_alloc&) {
    err << "sixdof-kin: out of memory (an input asks for more than this machine has)\n";
    return kBadInput;
  } catch (const std::exception& e) {
    err << "sixdof-kin: " << e.what() << "\n";
    return kBadInput;
  } catch (...) {
    err << "sixdof-kin: an unknown error\n";
    return kBadInput;
  }
  if (!out.flush()) {
    err << "sixdof-kin: cannot write the answer to the standard output\n";
    return kBadInput;
  }
  return code;
}

}  // namespace sixdof
