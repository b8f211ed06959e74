// The host programs' main(): the command-line parse and the exit-code contract (README "Exit codes":
// 0 done, 1 computed but not usable, 2 bad input), whatever a tool throws. Messages go to stderr as
// "TOOL: FILE: KEY: reason" (the readers' ConfigError) or "TOOL: --option: reason".
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <exception>
#include <functional>
#include <limits>
#include <new>
#include <string>

#include "tools/common/readable.hpp"

namespace sixdof {

constexpr int kExitDone = 0, kExitUnusable = 1, kExitBadInput = 2;

/// A CLI11 check that the value is a finite number from `lo` to `hi` ("must be from 1e-06 to 10, not 0").
inline CLI::Validator in_range(double lo, double hi, const char* unit = "") {
  const std::string range = "from " + readable(lo) + " to " + readable(hi) + (*unit ? std::string(" ") + unit : "");
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);  // a denormal is a number too (stod throws)
        if (text.empty() || end != text.c_str() + text.size() || std::isnan(v)) return "'" + text + "' is not a number";
        if (std::isinf(v)) return "'" + text + "' is out of range: must be " + range;
        if (!(v >= lo && v <= hi)) return "must be " + range + ", not " + text;
        return {};
      },
      "NUMBER " + range);
}
/// Parses argv into `cli`, accepting the top level's options before or after a subcommand. False when
/// the program is to exit now with *exit_code: 0 after --help (printed on stdout), 2 for bad usage
/// (printed on stderr as "TOOL: reason").
inline bool parse_command_line(CLI::App& cli, int argc, char** argv, int* exit_code) {
  for (CLI::App* sub : cli.get_subcommands([](CLI::App*) { return true; })) sub->fallthrough();
  try {
    cli.parse(argc, argv);
    return true;
  } catch (const CLI::Success& e) {  // --help (CallForHelp is a Success): the help on stdout
    *exit_code = cli.exit(e) == 0 ? kExitDone : kExitBadInput;
    return false;
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "%s: %s (--help lists the options)\n", cli.get_name().c_str(), e.what());
    *exit_code = kExitBadInput;
    return false;
  } catch (const std::exception& e) {  // a check that threw: still bad usage, not a crash
    std::fprintf(stderr, "%s: %s (--help lists the options)\n", cli.get_name().c_str(), e.what());
    *exit_code = kExitBadInput;
    return false;
  }
}

/// The whole main() of a host tool: parses argv into `cli`, then runs `body`, whose return value is the
/// exit code. Anything `body` throws is bad input (exit 2) with its message: the readers throw
/// ConfigError("FILE: KEY: reason"), and no other exception may end a tool with a crash.
inline int run_tool(CLI::App& cli, int argc, char** argv, const std::function<int()>& body) {
  int code = kExitDone;
  if (!parse_command_line(cli, argc, argv, &code)) return code;
  const char* tool = cli.get_name().c_str();
  try {
    return body();
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "%s: out of memory (an input asks for more than this machine has)\n", tool);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", tool, e.what());
  } catch (...) {
    std::fprintf(stderr, "%s: an unknown error\n", tool);
  }
  return kExitBadInput;
}

}  // namespace sixdof
