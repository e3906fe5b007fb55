// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Loading a scenario for a command: the loader's warnings (a start outside its
// bounds, inside an obstacle, behind a wall, closer than a min_distance) go to
// standard error as `warning: ...` lines, unless the command is quiet.
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "pilqr/core/data_directory.hpp"
#include "pilqr/io/input_error.hpp"
#include "pilqr/io/scenario_loader.hpp"

namespace pilqr::cli {

// A scenario argument or default: the file itself when it exists relative to the working directory; else one of
// the shipped scenarios in the data directory (share/pilqr next to the CLI: DATA/PATH, then DATA/scenarios/PATH),
// so that `pilqr solve intersection3.yaml` and the defaults work outside the repository. A bare name without an
// extension (`intersection3`) that is found nowhere as it is, is NAME.yaml looked up the same way. A file found
// nowhere is an InputError naming every place looked at (an absolute path with an extension: the loader's message).
inline std::string resolveScenarioArgument(const std::string& path) {
  DataFileLookup found = findDataFile(path, "scenarios");
  if (found.path.empty() && !path.empty() && std::filesystem::path(path).extension().empty()) {
    const DataFileLookup named = findDataFile(path + ".yaml", "scenarios");
    if (!named.path.empty()) return named.path;
    found.tried.insert(found.tried.end(), named.tried.begin(), named.tried.end());
  }
  // Looked only at the path itself (absolute): the loader's own message.
  if (found.path.empty() && found.tried.size() <= 1) return path;
  if (found.path.empty())
    throw InputError(path, 0, "", "no such scenario file (looked for " + joinTried(found.tried) + ")");
  return found.path;
}

inline Game loadScenarioReportingWarnings(const std::string& path, bool quiet = false) {
  std::vector<std::string> warnings;
  Game game = loadScenarioFile(path, &warnings);
  if (!quiet)
    for (const auto& w : warnings) std::cerr << "warning: " << w << "\n";
  return game;
}

}  // namespace pilqr::cli
