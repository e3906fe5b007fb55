// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Harmless-but-suspicious facts about a valid scenario, one line each, naming
// the agent and the constraint: a start outside its state bounds, two agents
// starting closer than a min_distance, a start inside an obstacle or behind a
// wall, an agent that can move further between two knots than a coupling's
// d_prox or an obstacle's diameter (tunnelling), an agent with hard constraints that needs longer to brake to
// rest than its plans last (mpc.horizon_steps, else horizon). The solver still runs (constraints hold at k = 1..K; x0 is given).
#include <string>
#include <vector>

#include "pilqr/game/game.hpp"

namespace pilqr {

std::vector<std::string> scenarioWarnings(const Game& game);

}  // namespace pilqr
