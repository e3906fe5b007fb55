// pilqr: game-theoretic multi-agent trajectory planning from the command line.
#include <iostream>
#include <map>

#include "commands.hpp"
#include "pilqr/io/input_error.hpp"
#include "pilqr/version.hpp"

int main(int argc, char** argv) {
  using namespace pilqr::cli;
  CLI::App app{"pilqr: multi-agent trajectory planning by Potential iLQR"};
  app.set_version_flag("--version", std::string("pilqr ") + std::string(pilqr::version()));
  app.require_subcommand(1);
  std::map<CLI::App*, Command> commands;
  const Command solve = addSolveCommand(app);
  commands[app.get_subcommand("solve")] = solve;
  const Command check = addCheckCommand(app);
  commands[app.get_subcommand("check")] = check;
  const Command verify = addVerifyCommand(app);
  commands[app.get_subcommand("verify")] = verify;
  const Command mpc = addMpcCommand(app);
  commands[app.get_subcommand("mpc")] = mpc;
  const Command bench = addBenchCommand(app);
  commands[app.get_subcommand("bench")] = bench;

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {  // --version: exit 0, not a parse error
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }
  try {
    for (const auto& [sub, run] : commands)
      if (sub->parsed()) return run();
  } catch (const pilqr::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  }
  return kExitBadInput;
}
