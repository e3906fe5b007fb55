#pragma once
// Loading a scenario for a command: the loader's warnings (a start outside its
// bounds, inside an obstacle, behind a wall, closer than a min_distance) go to
// standard error as `warning: ...` lines, unless the command is quiet.
#include <iostream>
#include <string>
#include <vector>

#include "pilqr/io/scenario_loader.hpp"

namespace pilqr::cli {

inline Game loadScenarioReportingWarnings(const std::string& path, bool quiet = false) {
  std::vector<std::string> warnings;
  Game game = loadScenarioFile(path, &warnings);
  if (!quiet)
    for (const auto& w : warnings) std::cerr << "warning: " << w << "\n";
  return game;
}

}  // namespace pilqr::cli
