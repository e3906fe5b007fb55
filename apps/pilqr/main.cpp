// SPDX-License-Identifier: BSD-3-Clause
// pilqr: game-theoretic multi-agent trajectory planning from the command line.
#include <exception>
#include <iostream>
#include <map>
#include <new>
#include <set>
#include <sstream>
#include <unistd.h>

#include "commands.hpp"
#include "interrupts.hpp"
#include "pilqr/core/closest_name.hpp"
#include "pilqr/io/input_error.hpp"
#include "pilqr/io/io_error.hpp"
#include "pilqr/core/version.hpp"

namespace {

using namespace pilqr::cli;

int internalError(const std::string& what) {
  std::cerr << "internal error: " << what << " (please report)\n";
  return kExitInternal;
}

// `pilqr sovle`: name the command the user probably meant.
bool rejectUnknownCommand(const CLI::App& app, int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') return false;
  std::set<std::string> names;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
    names.insert(sub->get_name());
  const std::string word = argv[1];
  if (names.count(word)) return false;
  const std::string hint = pilqr::closestName(word, names);
  std::string known;
  for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
  std::cerr << "error: unknown command '" << word << "'"
            << (hint.empty() ? "" : " (did you mean " + hint + "?)") << "; commands: " << known << "\n";
  return true;
}

// "--tolerence": the closest flag of the command being parsed.
std::string flagHint(const CLI::App* app, const std::string& message) {
  const std::string marker = "not expected: ";
  const auto at = message.find(marker);
  if (at == std::string::npos) return "";
  // CLI11 lists the unexpected arguments (values too, in any order): take the flag.
  std::istringstream listed(message.substr(at + marker.size()));
  std::string word, token;
  while (listed >> token)
    if (token.rfind("--", 0) == 0) word = token.substr(0, token.find('='));
  if (word.empty()) return "";
  std::set<std::string> flags;
  auto collect = [&](const CLI::App* a) {
    for (const CLI::Option* o : a->get_options())
      for (const auto& name : o->get_lnames()) flags.insert("--" + name);
  };
  collect(app);
  for (const CLI::App* sub : app->get_subcommands([](const CLI::App*) { return true; }))
    if (sub->parsed()) collect(sub);
  const std::string hint = pilqr::closestName(word, flags);
  return hint.empty() ? "" : " (did you mean " + hint + "?)";
}

// One line per usage error (CLI11's default adds a second).
std::string usageFailure(const CLI::App* app, const CLI::Error& e) {
  std::string hint = flagHint(app, e.what());
  if (dynamic_cast<const CLI::RequiredError*>(&e) && app->get_subcommands().empty()) hint = " (pilqr --help lists them)";
  return std::string("error: ") + e.what() + hint + "\n";
}

}  // namespace

int main(int argc, char** argv) {
  installSignalHandlers();
  // An exception escaping a worker thread ends here: report it, never abort.
  std::set_terminate([] {
    std::string what = "unhandled failure";
    if (const std::exception_ptr p = std::current_exception()) {
      try {
        std::rethrow_exception(p);
      } catch (const std::exception& e) {
        what = e.what();
      } catch (...) {
      }
    }
    internalError(what);
    std::_Exit(kExitInternal);
  });
  try {
    CLI::App app{"pilqr: multi-agent trajectory planning by Potential iLQR"};
    app.set_version_flag("--version", std::string("pilqr ") + std::string(pilqr::version()));
    app.require_subcommand(1);
    app.failure_message(usageFailure);
    app.footer("Exit codes: 0 success, 1 not converged / not verified, 2 bad input or usage, "
               "3 cannot write a file, 4 internal error, 130 interrupted.");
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
    const Command view = addViewCommand(app);
    commands[app.get_subcommand("view")] = view;
    const Command evaluate = addEvaluateCommand(app);
    commands[app.get_subcommand("evaluate")] = evaluate;
    const Command fit = addFitCommand(app);
    commands[app.get_subcommand("fit")] = fit;
    const Command import = addImportCommand(app);
    commands[app.get_subcommand("import")] = import;
    const Command exporter = addExportCommand(app);
    commands[app.get_subcommand("export")] = exporter;

    if (rejectUnknownCommand(app, argc, argv)) return kExitBadInput;
    try {
      app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
      return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
      return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
      return app.exit(e);
    } catch (const CLI::ParseError& e) {
      app.exit(e);
      return kExitBadInput;
    }
    for (const auto& [sub, run] : commands)
      if (sub->parsed()) return run();
    return kExitBadInput;
  } catch (const OutputClosed&) {
    return kExitOk;  // the reader of standard output stopped reading: end quietly
  } catch (const pilqr::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    // The library's rejection of a caller's choice (a solver the game does not admit).
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const pilqr::IoError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitIoFailure;
  } catch (const std::bad_alloc&) {
    return internalError("out of memory");
  } catch (const std::exception& e) {
    return internalError(e.what());
  } catch (...) {
    return internalError("unknown exception");
  }
}
