// The host programs' main(): the command-line parse and the exit-code contract (README "Exit codes":
// 0 done, 1 computed but not usable, 2 bad input), whatever a tool throws. Messages go to stderr as
// "TOOL: FILE: KEY: reason" (the readers' ConfigError) or "TOOL: --option: reason".
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <functional>
#include <limits>
#include <new>
#include <string>

#include "tools/common/readable.hpp"

namespace sixdof {

constexpr int kExitDone = 0, kExitUnusable = 1, kExitBadInput = 2;
/// The longest --duration of the Linux programs (sixdof-host, -drivesim, -ctl): about a year, in seconds.
constexpr double kMaxDurationS = 3.2e7;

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
/// `text` with its control characters escaped ("\\n", "\\x1b"), so a file name with a newline in it
/// cannot split a message into lines that look like two (the second without the "TOOL:" prefix).
inline std::string printable(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '\n') {
      out += "\\n";
    } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", static_cast<unsigned char>(c));
      out += hex;
    } else {
      out += c;
    }
  }
  return out;
}

/// The first option given an empty value ("--csv ''": a file with no name), with why; empty when none.
/// An empty value is never meant: every option names a file or a number, or picks a choice.
inline std::string empty_value_problem(const CLI::App& cli) {
  for (const CLI::Option* o : cli.get_options()) {
    if (o->count() == 0 || o->get_type_size_max() == 0) continue;  // not given, or a flag
    for (const std::string& v : o->results()) {
      if (v.empty()) return o->get_name() + ": an empty value (name a file or give a value)";
    }
  }
  for (const CLI::App* sub : cli.get_subcommands()) {
    const std::string problem = empty_value_problem(*sub);
    if (!problem.empty()) return problem;
  }
  return {};
}

/// Parses argv into `cli`, accepting the top level's options before or after a subcommand. False when
/// the program is to exit now with *exit_code: 0 after --help (printed on stdout), 2 for bad usage
/// (printed on stderr as "TOOL: reason").
inline bool parse_command_line(CLI::App& cli, int argc, char** argv, int* exit_code) {
  for (CLI::App* sub : cli.get_subcommands([](CLI::App*) { return true; })) sub->fallthrough();
  try {
    cli.parse(argc, argv);
    const std::string empty = empty_value_problem(cli);
    if (empty.empty()) return true;
    std::fprintf(stderr, "%s: %s\n", cli.get_name().c_str(), empty.c_str());
    *exit_code = kExitBadInput;
    return false;
  } catch (const CLI::Success& e) {  // --help (CallForHelp is a Success): the help on stdout
    *exit_code = cli.exit(e) == 0 ? kExitDone : kExitBadInput;
    return false;
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "%s: %s (--help lists the options)\n", cli.get_name().c_str(), printable(e.what()).c_str());
    *exit_code = kExitBadInput;
    return false;
  } catch (const std::exception& e) {  // a check that threw: still bad usage, not a crash
    std::fprintf(stderr, "%s: %s (--help lists the options)\n", cli.get_name().c_str(), printable(e.what()).c_str());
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
    std::fprintf(stderr, "%s: %s\n", tool, printable(e.what()).c_str());
  } catch (...) {
    std::fprintf(stderr, "%s: an unknown error\n", tool);
  }
  return kExitBadInput;
}

}  // namespace sixdof
