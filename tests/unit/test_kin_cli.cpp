// sixdof-kin, run in-process: its JSON answers and every error path.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "platform/forward_kinematics.hpp"
#include "tests/support/tool_fixtures.hpp"
#include "tools/kin/kin_cli.hpp"

#include <CppUTest/TestHarness.h>

using namespace sixdof;

namespace {

struct Run {
  int code;
  std::string out, err;
};

Run kin(std::vector<std::string> args) {
  args.insert(args.begin(), "sixdof-kin");
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  std::ostringstream out, err;
  const int code = run_kin_cli(int(argv.size()), argv.data(), out, err);
  return {code, out.str(), err.str()};
}

}  // namespace

TEST_GROUP(KinCli){};

TEST(KinCli, IkAnswersWithLengthsAndVerdict) {
  const Run r = kin({"ik", "--pose", "0.02,-0.01,0.55,0.05,-0.02,0.1"});
  CHECK_EQUAL(0, r.code);
  const auto j = nlohmann::json::parse(r.out);
  CHECK_TRUE(j["reachable"].get<bool>());
  CHECK_EQUAL(0u, j["violations"].size());
  Vector6<double> pose;
  pose << 0.02, -0.01, 0.55, 0.05, -0.02, 0.1;
  const IkResult<double> expected = inverse_kinematics(test::default_config().geometry, pose);
  for (int i = 0; i < 6; ++i) DOUBLES_EQUAL(expected.lengths(i), j["lengths"][size_t(i)].get<double>(), 1e-15);
}

TEST(KinCli, UnreachablePoseNamesTheLimitAndFails) {
  const Run r = kin({"ik", "--pose", "0,0,0.9,0,0,0"});
  CHECK_EQUAL(1, r.code);
  const auto j = nlohmann::json::parse(r.out);
  CHECK_FALSE(j["reachable"].get<bool>());
  CHECK_EQUAL(6u, j["violations"].size());
  STRCMP_EQUAL("leg_max", j["violations"][0]["limit"].get<std::string>().c_str());
  DOUBLES_EQUAL(0.75, j["violations"][0]["bound"].get<double>(), 0);
  STRCMP_CONTAINS("not reachable", r.err.c_str());
}

TEST(KinCli, FkFromEverySeed) {
  Vector6<double> pose;  // in the workspace (0.05, 0.03, 0.5, 0.1, -0.1, 0.2 is not: leg 6's platform joint)
  pose << 0.02, -0.01, 0.55, 0.05, -0.02, 0.1;
  const Vector6<double> l = inverse_kinematics(test::default_config().geometry, pose).lengths;
  std::ostringstream s;
  s.precision(17);
  for (int i = 0; i < 6; ++i) s << (i ? "," : "") << l(i);
  for (const std::vector<std::string>& extra :
       {std::vector<std::string>{}, {"--seed", "home"}, {"--guess", "0.02,-0.01,0.55,0.05,-0.02,0.1"}}) {
    std::vector<std::string> args{"fk", "--lengths", s.str()};
    args.insert(args.end(), extra.begin(), extra.end());
    const Run r = kin(args);
    CHECK_EQUAL(0, r.code);
    const auto j = nlohmann::json::parse(r.out);
    CHECK_TRUE(j["converged"].get<bool>());
    CHECK_TRUE(j["usable"].get<bool>());
    STRCMP_EQUAL("ok", j["status"].get<std::string>().c_str());
    CHECK_EQUAL(0u, j["violations"].size());
    CHECK_TRUE(j["residual"].get<double>() <= 1e-6);
    for (int i = 0; i < 6; ++i) DOUBLES_EQUAL(pose(i), j["pose"][size_t(i)].get<double>(), 1e-4);
  }
  // The exact pose as guess needs no iteration; from home it needs more than from the MPR seed.
  CHECK_EQUAL(0, nlohmann::json::parse(
                     kin({"fk", "--lengths", s.str(), "--guess", "0.02,-0.01,0.55,0.05,-0.02,0.1"}).out)["iterations"]
                     .get<int>());
  const int mpr = nlohmann::json::parse(kin({"fk", "--lengths", s.str()}).out)["iterations"].get<int>();
  const int home =
      nlohmann::json::parse(kin({"fk", "--lengths", s.str(), "--seed", "home"}).out)["iterations"].get<int>();
  CHECK_TRUE(mpr < home);
}

TEST(KinCli, JacobianWithCondition) {
  const Run r = kin({"jacobian", "--pose", "0,0,0.54,0,0,0"});
  CHECK_EQUAL(0, r.code);
  const auto j = nlohmann::json::parse(r.out);
  CHECK_EQUAL(6u, j["jacobian"].size());
  CHECK_EQUAL(6u, j["jacobian"][5].size());
  CHECK_TRUE(j["condition"].get<double>() > 1);
  STRCMP_EQUAL("ok", j["status"].get<std::string>().c_str());
}

TEST(KinCli, FitMprWritesATable) {
  const test::ScratchFile json("", ".json");
  Run r = kin({"fit-mpr", "--out", json.path(), "--degree", "1"});
  CHECK_EQUAL(0, r.code);
  const auto j = nlohmann::json::parse(r.out);
  CHECK_EQUAL(7, j["terms"].get<int>());
  CHECK_TRUE(j["validation"]["rms_position"].get<double>() > 0);
  // The table it wrote seeds the FK.
  r = kin({"fk", "--lengths", "0.6,0.6,0.6,0.6,0.6,0.6", "--mpr", json.path()});
  CHECK_EQUAL(0, r.code);
  r = kin({"fit-mpr", "--out", "/tmp/table.txt"});
  CHECK_EQUAL(2, r.code);
  STRCMP_CONTAINS("--out: name a .hpp, .h or .json file", r.err.c_str());
}

TEST(KinCli, BadInputIsRefusedClearly) {
  Run r = kin({"ik", "--pose", "0,0,0.5,0,zero,0"});
  CHECK_EQUAL(2, r.code);
  STRCMP_CONTAINS("--pose: 'zero' is not a number", r.err.c_str());
  CHECK_EQUAL(std::string(""), r.out);

  r = kin({"ik", "--pose", "0,0,0.5,0,0"});
  CHECK_EQUAL(2, r.code);
  STRCMP_CONTAINS("--pose: expected 6 comma-separated numbers, got 5", r.err.c_str());

  r = kin({"ik", "--pose", "0,0,0.5,0,0,0,1"});
  STRCMP_CONTAINS("got 7", r.err.c_str());

  r = kin({"ik", "--pose", "0,0,0.5,0,0,nan"});
  STRCMP_CONTAINS("'nan' is not a number", r.err.c_str());

  r = kin({"fk", "--lengths", "0.6,0.6,-0.6,0.6,0.6,0.6"});
  CHECK_EQUAL(2, r.code);
  STRCMP_CONTAINS("--lengths: leg 3 must be positive", r.err.c_str());

  r = kin({"ik", "--geometry", "/nonexistent.toml", "--pose", "0,0,0.5,0,0,0"});
  CHECK_EQUAL(2, r.code);
  STRCMP_CONTAINS("/nonexistent.toml", r.err.c_str());

  const test::ScratchFile broken("[limits]\nleg_min = 0.45\nleg_max = \n");
  r = kin({"ik", "--geometry", broken.path(), "--pose", "0,0,0.5,0,0,0"});
  CHECK_EQUAL(2, r.code);
  STRCMP_CONTAINS(broken.path().c_str(), r.err.c_str());

  r = kin({"fk", "--lengths", "0.6,0.6,0.6,0.6,0.6,0.6", "--seed", "best"});
  CHECK_EQUAL(2, r.code);

  r = kin({"fk", "--lengths", "0.6,0.6,0.6,0.6,0.6,0.6", "--seed", "home", "--guess", "0,0,0.5,0,0,0"});
  CHECK_EQUAL(2, r.code);  // a guess and a seed exclude each other

  r = kin({"fk", "--lengths", "0.1,1.5,1.5,1.5,1.5,1.5"});
  CHECK_EQUAL(1, r.code);
  STRCMP_CONTAINS("did not converge", r.err.c_str());
  STRCMP_CONTAINS("leg_min on leg 1", r.err.c_str());  // and why: the lengths are outside the stroke
  STRCMP_EQUAL("not_converged", nlohmann::json::parse(r.out)["status"].get<std::string>().c_str());

  r = kin({});
  CHECK_EQUAL(2, r.code);
  STRCMP_CONTAINS("sixdof-kin: A subcommand is required", r.err.c_str());
}

namespace {
/// The lengths of `pose` on the default platform, as --lengths text.
std::string lengths_of(const char* pose_text) {
  const Run ik = kin({"ik", "--pose", pose_text});
  std::ostringstream s;
  s.precision(17);
  const auto j = nlohmann::json::parse(ik.out);
  for (size_t i = 0; i < 6; ++i) s << (i ? "," : "") << j["lengths"][i].get<double>();
  return s.str();
}

/// A scratch folder, the current directory while this lives (for outputs named without a folder).
class InScratchFolder {
 public:
  InScratchFolder() {
    char name[] = "/tmp/sixdof-kin-test-XXXXXX";
    folder_ = mkdtemp(name) ? name : "/tmp";
    char here[4096];
    previous_ = getcwd(here, sizeof here) ? here : "/tmp";
    if (chdir(folder_.c_str()) != 0) folder_ = previous_;
  }
  ~InScratchFolder() {
    if (chdir(previous_.c_str()) != 0) return;
    std::filesystem::remove_all(folder_);
  }
  InScratchFolder(const InScratchFolder&) = delete;
  InScratchFolder& operator=(const InScratchFolder&) = delete;
  std::vector<std::string> files() const {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(folder_)) names.push_back(e.path().filename().string());
    return names;
  }

 private:
  std::string folder_, previous_;
};

std::string text_of(const std::string& path) {
  std::ifstream f(path);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}
}  // namespace

TEST(KinCli, GeometryWorksBeforeAndAfterTheSubcommand) {
  const std::string file = default_config_path();
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"--geometry", file, "ik", "--pose", "0,0,0.54,0,0,0"},
        {"ik", "--pose", "0,0,0.54,0,0,0", "--geometry", file},
        {"jacobian", "--geometry", file, "--pose", "0,0,0.54,0,0,0"},
        {"fk", "--lengths", "0.6,0.6,0.6,0.6,0.6,0.6", "--seed", "home", "--geometry", file}}) {
    const Run r = kin(args);
    CHECK_EQUAL(0, r.code);
    CHECK_EQUAL(std::string(""), r.err);
  }
}

TEST(KinCli, HelpExitsZeroAndParseErrorsExitTwoWithTheToolsName) {
  Run r = kin({"--help"});
  CHECK_EQUAL(0, r.code);
  STRCMP_CONTAINS("fit-mpr", r.out.c_str());
  r = kin({"fk", "--help"});
  CHECK_EQUAL(0, r.code);
  STRCMP_CONTAINS("--lengths", r.out.c_str());
  for (const std::vector<std::string>& args : {std::vector<std::string>{"ik", "--pose", "0,0,0.54,0,0,0", "--bogus"},
                                               {"ik", "--pose"},
                                               {"teleport"},
                                               {"bench", "--repeats", "0"},
                                               {"fit-mpr", "--out", "t.json", "--degree", "2.5"},
                                               {"fit-mpr", "--out", "t.json", "--degree", "9"}}) {
    r = kin(args);
    CHECK_EQUAL(2, r.code);
    CHECK_EQUAL(0u, r.err.rfind("sixdof-kin: ", 0));
    STRCMP_CONTAINS("(--help lists the options)", r.err.c_str());
  }
}

TEST(KinCli, NumbersAreReadStrictlyWithMessagesThatSayWhy) {
  Run r = kin({"ik", "--pose", "0,0,0.54,0,0,0,"});
  CHECK_EQUAL(2, r.code);
  STRCMP_CONTAINS("--pose: number 7 is empty (a trailing comma?)", r.err.c_str());
  r = kin({"ik", "--pose", "0,0,,0.54,0,0"});
  STRCMP_CONTAINS("--pose: number 3 is empty (two commas in a row?)", r.err.c_str());
  r = kin({"ik", "--pose", ""});
  STRCMP_CONTAINS("--pose: an empty value", r.err.c_str());
  r = kin({"ik", "--pose", "  "});
  STRCMP_CONTAINS("--pose: expected 6 comma-separated numbers, got none", r.err.c_str());
  r = kin({"ik", "--pose", "0,0,1e400,0,0,0"});
  CHECK_EQUAL(2, r.code);
  STRCMP_CONTAINS("--pose: '1e400' is out of range", r.err.c_str());
  r = kin({"ik", "--pose", "0,0,inf,0,0,0"});
  STRCMP_CONTAINS("--pose: 'inf' is not finite", r.err.c_str());
  r = kin({"ik", "--pose", "0,0,540,0,0,0"});  // mm, not m
  CHECK_EQUAL(2, r.code);
  STRCMP_CONTAINS("--pose: z must be from -100 to 100 m, not 540", r.err.c_str());
  r = kin({"jacobian", "--pose", "0,0,0.54,0,0,90"});  // degrees, not rad
  CHECK_EQUAL(2, r.code);
  STRCMP_CONTAINS("--pose: yaw must be from -3.14159 to 3.14159 rad, not 90", r.err.c_str());
  r = kin({"fk", "--lengths", "0.6,0.6,0.6,0.6,0.6,600"});
  STRCMP_CONTAINS("--lengths: leg 6 must be positive and at most 100 m, not 600", r.err.c_str());
  r = kin({"fk", "--lengths", "0.6,0.6,0.6,0.6,0.6,0.6", "--guess", "0,0,0.54,0,0"});
  STRCMP_CONTAINS("--guess: expected 6 comma-separated numbers, got 5", r.err.c_str());
}

TEST(KinCli, FkAnswersOutsideTheWorkspaceAreNotUsable) {
  // Lengths beyond leg_max: the solver converges, the answer violates the stroke.
  Run r = kin({"fk", "--lengths", "0.8,0.8,0.8,0.8,0.8,0.8"});
  CHECK_EQUAL(1, r.code);
  auto j = nlohmann::json::parse(r.out);
  CHECK_TRUE(j["converged"].get<bool>());
  CHECK_FALSE(j["usable"].get<bool>());
  STRCMP_EQUAL("unreachable", j["status"].get<std::string>().c_str());
  STRCMP_EQUAL("leg_max", j["violations"][0]["limit"].get<std::string>().c_str());
  DOUBLES_EQUAL(0.8, j["violations"][0]["length"].get<double>(), 1e-6);
  STRCMP_CONTAINS("leg_max on legs 1, 2, 3, 4, 5, 6 (up to 0.8 m, limit 0.75 m)", r.err.c_str());

  // A guess below the base finds the mirror pose of home's lengths.
  const std::string home = lengths_of("0,0,0.54,0,0,0");
  r = kin({"fk", "--lengths", home, "--guess", "0,0,-0.54,0,0,0"});
  CHECK_EQUAL(1, r.code);
  j = nlohmann::json::parse(r.out);
  CHECK_TRUE(j["converged"].get<bool>());
  CHECK_TRUE(j["pose"][2].get<double>() < 0);
  STRCMP_EQUAL("below_base", j["status"].get<std::string>().c_str());
  STRCMP_CONTAINS("below the base", r.err.c_str());
  // From the MPR seed the same lengths give home.
  r = kin({"fk", "--lengths", home});
  CHECK_EQUAL(0, r.code);
  DOUBLES_EQUAL(0.54, nlohmann::json::parse(r.out)["pose"][2].get<double>(), 1e-6);

  // Reachable, but below the [workspace] box (z from 0.46 to 0.62).
  r = kin({"fk", "--lengths", lengths_of("0,0,0.44,0,0,0"), "--guess", "0,0,0.44,0,0,0"});
  CHECK_EQUAL(1, r.code);
  j = nlohmann::json::parse(r.out);
  STRCMP_EQUAL("outside_workspace", j["status"].get<std::string>().c_str());
  CHECK_EQUAL(1u, j["outside"].size());
  STRCMP_EQUAL("z", j["outside"][0]["axis"].get<std::string>().c_str());
  DOUBLES_EQUAL(0.46, j["outside"][0]["min"].get<double>(), 1e-12);
  STRCMP_CONTAINS("outside the [workspace] box", r.err.c_str());
}

TEST(KinCli, JacobianSaysWhenAPoseIsUnreachableOrSingular) {
  Run r = kin({"jacobian", "--pose", "0,0,0.9,0,0,0"});
  CHECK_EQUAL(1, r.code);
  auto j = nlohmann::json::parse(r.out);
  STRCMP_EQUAL("unreachable", j["status"].get<std::string>().c_str());
  CHECK_FALSE(j["reachable"].get<bool>());
  CHECK_EQUAL(6u, j["violations"].size());
  CHECK_TRUE(j["condition"].get<double>() > 1);  // the matrix is still there
  STRCMP_CONTAINS("not reachable", r.err.c_str());

  // Yaw ±90° about the centre: the torsion singularity of this layout (Fichter).
  r = kin({"jacobian", "--pose", "0,0,0.54,0,0,1.5707963267948966"});
  CHECK_EQUAL(1, r.code);
  j = nlohmann::json::parse(r.out);
  STRCMP_EQUAL("singular", j["status"].get<std::string>().c_str());
  CHECK_TRUE(j["condition"].is_null());  // not 0: JSON has no infinity
  STRCMP_CONTAINS("singular pose", r.err.c_str());
  STRCMP_CONTAINS("condition infinite", r.err.c_str());
}

TEST(KinCli, FitMprWritesShortNamesAndLeavesThePreviousFileOnFailure) {
  const InScratchFolder here;
  Run r = kin({"fit-mpr", "--out", "a.h", "--degree", "1"});  // three characters: once a crash
  CHECK_EQUAL(0, r.code);
  STRCMP_CONTAINS("kMprCoefficients", text_of("a.h").c_str());
  r = kin({"fit-mpr", "--out", "b.json", "--degree", "1"});
  CHECK_EQUAL(0, r.code);
  const std::string previous = text_of("b.json");

  // A fit that fails (almost nothing of the box reachable): the old table stays, nothing half-written.
  std::string huge = test::default_config_text();
  huge = test::replaced(huge, "translation = [0.10, 0.10, 0.08]", "translation = [50, 50, 50]");
  const test::ScratchFile platform(huge);
  r = kin({"fit-mpr", "--out", "b.json", "--geometry", platform.path()});
  CHECK_EQUAL(2, r.code);
  STRCMP_CONTAINS((platform.path() + ": [workspace]: only").c_str(), r.err.c_str());
  CHECK_EQUAL(previous, text_of("b.json"));
  CHECK_EQUAL(2u, here.files().size());  // a.h and b.json, no temporary file

  r = kin({"fit-mpr", "--out", "x.txt"});
  CHECK_EQUAL(2, r.code);
  STRCMP_CONTAINS("--out: name a .hpp, .h or .json file", r.err.c_str());
  r = kin({"fit-mpr", "--out", "/nonexistent-sixdof/t.json"});
  CHECK_EQUAL(2, r.code);
  STRCMP_CONTAINS("--out: /nonexistent-sixdof/t.json: its folder", r.err.c_str());
  std::filesystem::create_directory("d.json");
  r = kin({"fit-mpr", "--out", "d.json"});
  CHECK_EQUAL(2, r.code);
  STRCMP_CONTAINS("is a directory", r.err.c_str());
  // A write error (here: the disk is full) is an error, and says which file.
  std::filesystem::create_symlink("/dev/full", "full.json");
  r = kin({"fit-mpr", "--out", "full.json", "--degree", "1"});
  CHECK_EQUAL(2, r.code);
  STRCMP_CONTAINS("full.json: cannot write", r.err.c_str());
  CHECK_EQUAL(std::string(""), r.out);
  // A degree the file's sample count cannot fit.
  const test::ScratchFile few(test::replaced(test::default_config_text(), "samples = 4000", "samples = 400"));
  r = kin({"fit-mpr", "--out", "c.json", "--degree", "4", "--geometry", few.path()});
  CHECK_EQUAL(2, r.code);
  STRCMP_CONTAINS("--degree: degree 4 needs at least 1050 fitting poses", r.err.c_str());
}

TEST(KinCli, BrokenMprTablesAndFilesAreBadInput) {
  const std::string lengths = "--lengths";
  for (const auto& [content, key] : std::vector<std::pair<std::string, std::string>>{
           {"{\"format\": 7, \"version\": 1}", ": format: "},
           {"{\"format\": \"sixdof-mpr\", \"version\": \"1\"}", ": version: "},
           {"{\"format\": \"sixdof-mpr\", \"version\": 1, \"degree\": 2}", ": centre: missing"},
           {"[1, 2, 3]", ": not a JSON object"},
           {"", ": not JSON"}}) {
    const test::ScratchFile table(content, ".json");
    const Run r = kin({"fk", lengths, "0.6,0.6,0.6,0.6,0.6,0.6", "--mpr", table.path()});
    CHECK_EQUAL(2, r.code);
    STRCMP_CONTAINS((table.path() + key).c_str(), r.err.c_str());
  }
  Run r = kin({"fk", lengths, "0.6,0.6,0.6,0.6,0.6,0.6", "--mpr", "/tmp"});
  CHECK_EQUAL(2, r.code);
  STRCMP_CONTAINS("/tmp: is a directory", r.err.c_str());
  r = kin({"fk", lengths, "0.6,0.6,0.6,0.6,0.6,0.6", "--seed", "home", "--mpr", "/tmp/t.json"});
  CHECK_EQUAL(2, r.code);
  STRCMP_CONTAINS("--mpr: only the MPR seed uses a table", r.err.c_str());
  r = kin({"ik", "--geometry", "/tmp", "--pose", "0,0,0.54,0,0,0"});
  CHECK_EQUAL(2, r.code);
  STRCMP_CONTAINS("/tmp: is a directory, not a TOML file", r.err.c_str());
}

TEST(KinCli, AnUnwritableStandardOutputIsAnError) {
  std::vector<const char*> argv{"sixdof-kin", "ik", "--pose", "0,0,0.54,0,0,0"};
  std::ostringstream out, err;
  out.setstate(std::ios::badbit);
  CHECK_EQUAL(2, run_kin_cli(int(argv.size()), argv.data(), out, err));
  STRCMP_CONTAINS("cannot write the answer", err.str().c_str());
}
