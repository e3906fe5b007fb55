// SPDX-License-Identifier: BSD-3-Clause
// `pilqr import commonroad SCENARIO.xml -o OUT.yaml`: a CommonRoad scene as
// a pilqr scenario (docs/commonroad.md, "Importing a scene").
#include <iostream>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "flag_checks.hpp"
#include "output_paths.hpp"
#include "pilqr/io/commonroad.hpp"
#include "pilqr/io/commonroad_import.hpp"
#include "pilqr/io/result_json.hpp"

namespace pilqr::cli {

Command addImportCommand(CLI::App& app) {
  auto* import = app.add_subcommand("import", "Import a scene from another format as a pilqr scenario");
  import->require_subcommand(1);
  auto* sub = import->add_subcommand(
      "commonroad", "A CommonRoad scenario (XML, 2018b or 2020a) as a pilqr scenario: lanelets as the map, every "
                    "road user recorded at t0 as an agent <type>_<id>, the planning problem as the agent ego");
  struct Flags {
    std::string scenario, output;
    double horizon_s = 3.0;
    long long t0 = 0;
    double radius = -1.0;
    long long planning_problem = -1;
    std::string others = "interactive";
    std::string undecided = "heading";
    bool quiet = false;
  };
  auto flags = std::make_shared<Flags>();
  sub->add_option("scenario", flags->scenario, "CommonRoad scenario (XML)")->required();
  sub->add_option("-o,--output", flags->output, "The scenario YAML to write")->required();
  sub->add_option("--horizon-s", flags->horizon_s, "Planning horizon in s (default 3)")
      ->check(flag_checks::positiveNumber());
  sub->add_option("--t0", flags->t0, "Recording step of knot 0 (default 0)")->check(flag_checks::integerAtLeast(0));
  sub->add_option("--radius", flags->radius, "Only road users within this distance (m) of the ego (default: all)")
      ->check(flag_checks::positiveNumber());
  sub->add_option("--planning-problem", flags->planning_problem,
                  "The planning problem's id whose initial state is the ego (default: the first)");
  sub->add_option("--others", flags->others,
                  "interactive: the recorded road users are players of the game (default); recorded: they move "
                  "as recorded and the ego plans alone")
      ->check(CLI::IsMember({"interactive", "recorded"}));
  sub->add_option("--undecided", flags->undecided,
                  "A road user whose t0 state does not tell whether it keeps its lane (a heading towards its line, a "
                  "fork): heading, it goes on along its own heading (default); lane, it is held in its lane")
      ->check(CLI::IsMember({"heading", "lane"}));
  sub->add_flag("-q,--quiet", flags->quiet, "Print nothing but errors and warnings");
  return [flags]() {
    OutputPaths().input(flags->scenario).file("-o", flags->output, OutputPaths::Stdout::kAllowed, "the scenario").check();
    const CommonRoadScenario scenario = readCommonRoadFile(flags->scenario);
    for (const std::string& w : scenario.warnings) std::cerr << "warning: " << w << "\n";
    CommonRoadImportOptions options;
    options.horizon_s = flags->horizon_s;
    options.t0 = static_cast<int>(flags->t0);
    if (flags->radius > 0.0) options.radius = flags->radius;
    if (flags->planning_problem >= 0) options.planning_problem = static_cast<int>(flags->planning_problem);
    options.others_recorded = flags->others == "recorded";
    options.undecided_follow_heading = flags->undecided == "heading";
    const CommonRoadImport out = importCommonRoad(scenario, options);
    for (const std::string& w : out.warnings) std::cerr << "warning: " << w << "\n";
    if (flags->output == "-") {
      std::cout << out.yaml;
    } else {
      writeFileAtomically(flags->output, out.yaml);
      if (!flags->quiet)
        std::cout << flags->output << ": " << out.agents << " agents, " << out.couplings << " couplings"
                  << (out.recorded_obstacles ? ", " + std::to_string(out.recorded_obstacles) + " recorded obstacles"
                                             : std::string())
                  << "\n";
    }
    return kExitOk;
  };
}

}  // namespace pilqr::cli
