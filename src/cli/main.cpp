// `reldyn`: the command line front end. Every usage or input error prints one line
// "reldyn: error: ..." on stderr and exits with status 2. A run that ends on its own terms
// (`reldyn robot` after a safety stop or Ctrl-C) prints one line "reldyn: ..." and exits with
// its own status (CommandExit).
#include <iostream>

#include "cli_common.hpp"
#include "reldyn/core/error.hpp"

namespace {

constexpr int kUsageError = 2;

int fail(const std::string& message) {
  std::cerr << "reldyn: error: " << message << "\n";
  return kUsageError;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"reldyn: modular relative dynamics and control of dual-arm robots"};
  app.require_subcommand(1, 1);
  reldyn::cli::add_terms_command(app);
  reldyn::cli::add_bench_command(app);
  reldyn::cli::add_sim_command(app);
  reldyn::cli::add_sweep_command(app);
  reldyn::cli::add_robot_command(app);
  reldyn::cli::add_emulate_command(app);

  if (argc > 1 && argv[1][0] != '-') {
    bool known = false;
    for (const auto* sub : app.get_subcommands({})) known |= sub->check_name(argv[1]);
    if (!known) return fail(std::string("unknown subcommand '") + argv[1] + "' (try --help)");
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    std::string message = e.what();
    for (char& c : message) c = (c == '\n') ? ' ' : c;
    return fail(message);
  } catch (const reldyn::cli::CommandExit& e) {
    std::cerr << "reldyn: " << e.message << "\n";
    return e.status;
  } catch (const reldyn::Error& e) {
    return fail(e.what());
  } catch (const std::exception& e) {
    std::cerr << "reldyn: internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
