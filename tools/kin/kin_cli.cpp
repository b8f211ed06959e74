#include "tools/kin/kin_cli.hpp"

#include <CLI/CLI.hpp>
#include <memory>
#include <new>
#include <nlohmann/json.hpp>

#include "platform/forward_kinematics.hpp"
#include "tools/common/byte_files.hpp"
#include "tools/common/mpr_fit.hpp"
#include "tools/common/output_file.hpp"
#include "tools/common/tool_main.hpp"
#include "tools/common/workspace.hpp"
#include "tools/kin/kin_arguments.hpp"
#include "tools/kin/kin_bench.hpp"
#include "tools/kin/kin_json.hpp"

namespace sixdof {
namespace {

/// An MPR table of degree 4 is about 30 kB of JSON; a larger --mpr file is not one.
constexpr size_t kMaxTableBytes = 16 << 20;

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string read_text_file(const std::string& path) { return read_input_file(path, kMaxTableBytes, "an MPR table"); }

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
      return kExitDone;
    }
    err << "sixdof-kin: " << printable(e.what()) << " (--help lists the options)\n";
    return kExitBadInput;
  }
  if (const std::string empty = empty_value_problem(app); !empty.empty()) {
    err << "sixdof-kin: " << empty << "\n";
    return kExitBadInput;
  }

  const PlatformConfig config = load_platform_config(geometry_path);
  const Geometry<double>& g = config.geometry;

  if (*ik) {
    const Vector6<double> pose = parse_pose(pose_text, "--pose");
    const IkResult<double> r = inverse_kinematics(g, pose);
    const uint8_t below = legs_below_base(g, pose);
    const nlohmann::json violations = violations_json(r, g, below);
    const bool reachable = r.reachable() && below == 0;
    out << json_text({{"lengths", json_array(r.lengths)}, {"reachable", reachable}, {"violations", violations}})
        << "\n";
    if (!reachable) {
      err << "sixdof-kin: pose is not reachable (see \"violations\"): " << describe(violations) << "\n";
      return kExitUnusable;
    }
    return kExitDone;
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
    out << json_text({{"pose", json_array(r.pose)},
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
      return kExitUnusable;
    }
    return kExitDone;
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
    for (int i = 0; i < 6; ++i) rows.push_back(json_array(r.matrix.row(i).transpose()));
    out << json_text({{"jacobian", rows},
                      {"condition", condition_json(r)},
                      {"status", status},
                      {"reachable", reachable},
                      {"violations", violations}})
        << "\n";
    if (r.status == JacobianStatus::Singular) {
      err << "sixdof-kin: singular pose: the Jacobian has no inverse (condition infinite)"
          << (reachable ? "" : "; the pose is not reachable either: " + describe(violations)) << "\n";
      return kExitUnusable;
    }
    if (!reachable) {
      err << "sixdof-kin: pose is not reachable (see \"violations\"): " << describe(violations) << "\n";
      return kExitUnusable;
    }
    if (!r.ok()) {
      err << "sixdof-kin: near-singular pose (" << to_string(r.status) << ", condition " << readable(r.condition)
          << ", limit " << readable(g.max_condition) << ")\n";
      return kExitUnusable;
    }
    return kExitDone;
  }
  if (*fit) {
    const bool header = ends_with(out_path, ".hpp") || ends_with(out_path, ".h");
    const bool json = ends_with(out_path, ".json");
    if (!header && !json) throw InputError("--out: name a .hpp, .h or .json file, not '" + out_path + "'");
    // Opened before a fit of seconds, so an output that cannot be made fails first; complete or not at
    // all (a temporary file beside the target, renamed over it once written: output_file.hpp).
    std::unique_ptr<OutputFile> output;
    try {
      output = std::make_unique<OutputFile>(out_path);
    } catch (const std::exception& e) {
      throw InputError(std::string("--out: ") + e.what());
    }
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
    *output << (header ? mpr_header(result, name) : mpr_json(result));
    output->commit();
    out << json_text({{"out", out_path},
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
    return kExitDone;
  }
  if (*bench) {
    run_kin_bench(config, repeats, out);
    return kExitDone;
  }
  err << "sixdof-kin: no subcommand (--help lists them)\n";
  return kExitBadInput;
}

}  // namespace

int run_kin_cli(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  // Every failure is an exit status of the contract with a message, never a crash.
  int code = kExitBadInput;
  try {
    code = run(argc, argv, out, err);
  } catch (const std::bad_alloc&) {
    err << "sixdof-kin: out of memory (an input asks for more than this machine has)\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    err << "sixdof-kin: " << printable(e.what()) << "\n";
    return kExitBadInput;
  } catch (...) {
    err << "sixdof-kin: an unknown error\n";
    return kExitBadInput;
  }
  if (!out.flush()) {
    err << "sixdof-kin: cannot write the answer to the standard output\n";
    return kExitBadInput;
  }
  return code;
}

}  // namespace sixdof
