// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// The CLI's subcommands. Each registers its flags on the app and returns the
// function that runs it. The exit codes, one table for every command (README,
// docs/errors.md):
#include <CLI/CLI.hpp>
#include <functional>

namespace pilqr::cli {

constexpr int kExitOk = 0;
// Solved but not converged (the result is still written), check found a
// non-potential game, verify a gap above its tolerance, mpc missed a goal.
constexpr int kExitNotConverged = 1;
constexpr int kExitBadInput = 2;     // bad input or bad usage: InputError, a flag's value
constexpr int kExitIoFailure = 3;    // a file could not be written
constexpr int kExitInternal = 4;     // a bug or out of memory: "internal error: ... (please report)"
constexpr int kExitInterrupted = 130;  // Ctrl-C (128 + SIGINT); no partial output is left

using Command = std::function<int()>;

Command addSolveCommand(CLI::App& app);
Command addCheckCommand(CLI::App& app);
Command addMpcCommand(CLI::App& app);
Command addBenchCommand(CLI::App& app);
Command addVerifyCommand(CLI::App& app);
Command addViewCommand(CLI::App& app);
Command addEvaluateCommand(CLI::App& app);
Command addFitCommand(CLI::App& app);
Command addImportCommand(CLI::App& app);
Command addExportCommand(CLI::App& app);

}  // namespace pilqr::cli
