// `reldyn-robot`: `reldyn robot` alone, for the real-time PC beside the KUKA controllers. It
// links the controller, the experiment layer and robot I/O, and none of the simulator, MuJoCo,
// OpenCV or GL (tests/robot/test_robot_links.py checks it).
#include "cli_common.hpp"

int main(int argc, char** argv) {
  CLI::App app{"reldyn-robot: a scenario configuration's controller on two LWR 4+ (FRI) and an F/T sensor (RDT)"};
  reldyn::cli::add_robot_options(app);
  return reldyn::cli::run_app("reldyn-robot", app, argc, argv);
}
