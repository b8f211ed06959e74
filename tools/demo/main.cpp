// sixdof-demo: the main job of `tools/sixdof demo`.
//   sixdof-demo [--out DIR ...]        the paper's experiment (Table 1, MPC vs PI), then the
//                                      closed loop through the firmware App and the fault table,
//                                      then a rotation about a pivot and a move re-targeted in motion
//   sixdof-demo kinematics [...]       the kinematics and trajectory walk-through
#include <cstdio>

#include "tools/common/platform_config.hpp"
#include "tools/common/tool_main.hpp"
#include "tools/demo/demos.hpp"

int main(int argc, char** argv) {
  CLI::App app{"sixdof-demo: the paper's experiment on the simulated platform", "sixdof-demo"};
  sixdof::PaperDemoOptions paper;
  sixdof::KinematicsDemoOptions kinematics;
  sixdof::add_paper_demo_options(app, paper);
  sixdof::add_kinematics_demo(app, kinematics);
  return sixdof::run_tool(app, argc, argv, [&] {
    if (app.got_subcommand("kinematics")) return sixdof::run_kinematics_demo(kinematics);
    const int paper_result = sixdof::run_paper_demo(paper);
    const int firmware_result = sixdof::run_firmware_demo(paper.out);
    const int operator_result = sixdof::run_operator_demo(paper.out);
    if (paper_result != 0) return paper_result;
    return firmware_result != 0 ? firmware_result : operator_result;
  });
}
