#pragma once
// The CLI's subcommands. Each registers its flags on the app and returns the
// function that runs it; exit codes: 0 success, 1 solved but not converged
// (or check found a non-potential game, or verify a gap above its tolerance),
// 2 bad input.
#include <CLI/CLI.hpp>
#include <functional>

namespace pilqr::cli {

constexpr int kExitOk = 0;
constexpr int kExitNotConverged = 1;
constexpr int kExitBadInput = 2;

using Command = std::function<int()>;

Command addSolveCommand(CLI::App& app);
Command addCheckCommand(CLI::App& app);
Command addMpcCommand(CLI::App& app);
Command addBenchCommand(CLI::App& app);
Command addVerifyCommand(CLI::App& app);
Command addViewCommand(CLI::App& app);

}  // namespace pilqr::cli
