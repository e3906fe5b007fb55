// SPDX-License-Identifier: BSD-3-Clause
// `pilqr export commonroad RESULT.json --agent ego -o solution.xml`: one
// agent of a result as a CommonRoad solution (docs/commonroad.md, "Solutions").
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "flag_checks.hpp"
#include "output_paths.hpp"
#include "pilqr/io/commonroad_evaluation.hpp"
#include "pilqr/io/commonroad_solution.hpp"
#include "pilqr/io/result_json.hpp"

namespace pilqr::cli {

Command addExportCommand(CLI::App& app) {
  auto* exporter = app.add_subcommand("export", "Write a result in another format: commonroad");
  exporter->require_subcommand(1);
  auto* sub = exporter->add_subcommand(
      "commonroad", "One agent's trajectory as a CommonRoad solution (a kinematic single-track or point-mass "
                    "trajectory for a planning problem)");
  struct Flags {
    std::string result, output, agent = "ego", vehicle_model, cost_function;
    long long planning_problem = -1;
    long long vehicle_type = 2;
    bool quiet = false;
  };
  auto flags = std::make_shared<Flags>();
  sub->add_option("result", flags->result, "Result JSON of pilqr solve (docs/result-format.md)")->required();
  sub->add_option("-o,--output", flags->output, "The solution XML to write ('-': standard output)")->required();
  sub->add_option("--agent", flags->agent, "The agent whose trajectory is the solution (default: ego)");
  sub->add_option("--planning-problem", flags->planning_problem,
                  "The planning problem's id (default: the result's commonroad.planning_problem)")
      ->check(flag_checks::integerAtLeast(0));
  sub->add_option("--vehicle-model", flags->vehicle_model,
                  "KS (kinematic single-track: x, y, steering angle, velocity, orientation) or PM (point mass: x, y, "
                  "velocities); default KS for agents with a heading, PM otherwise")
      ->check(CLI::IsMember({"KS", "PM"}));
  sub->add_option("--cost-function", flags->cost_function,
                  "CommonRoad's cost function id: JB1, SA1, WX1, SM1, SM2, SM3, MW1, TR1 (default SM1 for KS, JB1 "
                  "for PM)");
  sub->add_option("--vehicle-type", flags->vehicle_type,
                  "CommonRoad's vehicle type: 1 Ford Escort, 2 BMW 320i (default), 3 VW Vanagon")
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            const auto v = flag_checks::wholeNumber(text);
            return v && *v >= 1 && *v <= 3 ? "" : "expected 1, 2 or 3, " + flag_checks::got(text);
          },
          "1|2|3"));
  sub->add_flag("-q,--quiet", flags->quiet, "Print nothing but errors and warnings");
  return [flags]() {
    OutputPaths().input(flags->result).file("-o", flags->output, OutputPaths::Stdout::kAllowed, "the solution").check();
    const PlannedScene result = readPlannedScene(flags->result);
    CommonRoadSolutionOptions options;
    options.agent = flags->agent;
    if (flags->planning_problem >= 0) options.planning_problem = static_cast<int>(flags->planning_problem);
    options.vehicle_model = flags->vehicle_model;
    options.cost_function = flags->cost_function;
    options.vehicle_type = static_cast<int>(flags->vehicle_type);
    const CommonRoadSolution solution = commonRoadSolution(result, options);
    for (const std::string& w : solution.warnings) std::cerr << "warning: " << w << "\n";
    const std::string xml = commonRoadSolutionXml(solution);
    if (toStdout(flags->output)) {
      std::cout << xml;
      return kExitOk;
    }
    writeFileAtomically(flags->output, xml);
    if (!flags->quiet)
      std::cout << flags->output << ": " << solution.benchmark_id << ", planning problem " << solution.planning_problem
                << ", " << solution.states.size() << " states of " << flags->agent << " (time steps "
                << solution.states.front().time << " to " << solution.states.back().time << ")\n";
    return kExitOk;
  };
}

}  // namespace pilqr::cli
