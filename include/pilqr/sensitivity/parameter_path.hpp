// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Game parameters named by the scenario's own field paths, the names that
// sensitivities and `pilqr fit` take (docs/inverse.md, "Parameter paths"):
//
//   agents[car2].goal          the tracking goal (every entry); agents[car2].goal[3] one entry,
//                              agents[car2].goal[0,1] several
//   agents[1].Q                Q, R, Qf (their diagonals; full matrices are refused), u_ref
//   agents[car1].costs[0].NAME a parameter of the agent's costs: term (AgentCostTerm::parameters)
//   couplings[0].weight        every weight of the scenario's coupling entry 0 (both agents of each pair)
//   couplings[0].weight.car2   car2's own weight in that entry (the game is then no longer a potential game)
//   couplings[0].NAME          a parameter of the entry's pair term, e.g. couplings[0].d_prox
//
// Agents are named or indexed (a name first). A coupling entry is one item
// of the scenario's `couplings:` list: its pairs share one term object
// (the loader builds one per entry), so entries are recovered from a Game as
// the distinct terms of game.couplings in order; a game built in code with
// one term per coupling has one entry per coupling.
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "pilqr/game/game.hpp"

namespace pilqr {

// A path that does not parse or does not name a parameter of the game. The
// message starts with the path; exit code 2 in the CLI.
class ParameterPathError : public std::invalid_argument {
 public:
  ParameterPathError(const std::string& path, const std::string& why)
      : std::invalid_argument(path + ": " + why), path_(path) {}
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// The text of a path, split into its parts (no game needed).
struct ParameterPath {
  enum class Root { kAgent, kCoupling };
  std::string text;
  Root root = Root::kAgent;
  std::string selector;        // the agent's name or index, or the coupling entry's index
  int term = -1;               // agents[..].costs[term]; -1: the agent's tracking cost
  std::string field;           // goal, u_ref, Q, R, Qf, weight, or a term parameter's name
  std::string weight_agent;    // couplings[e].weight.NAME; empty: every weight of the entry
  std::vector<int> entries;    // [i] or [i,j,...]; empty: every entry
};

// Throws ParameterPathError on a malformed path.
ParameterPath parseParameterPath(const std::string& text);

enum class ParameterTarget {
  kTracking,        // a field of Agent::tracking (goal, u_ref, Q, R, Qf)
  kAgentTerm,       // a parameter of Agent::costs[term]
  kCouplingWeight,  // coupling weights of one entry
  kCouplingTerm,    // a parameter of one entry's pair term
};

// A path resolved against one game.
struct ResolvedParameter {
  std::string path;            // as given
  ParameterTarget target = ParameterTarget::kTracking;
  int agent = -1;              // the agent (kTracking, kAgentTerm) or the weight's agent (-1: both sides)
  int term = -1;               // index into Agent::costs (kAgentTerm)
  int entry = -1;              // the coupling entry (kCouplingWeight, kCouplingTerm)
  std::vector<int> couplings;  // indices into game.couplings of the entry's pairs
  std::string name;            // the parameter's name (tracking field, term parameter, "weight")
  int full_size = 1;           // entries of the whole parameter
  std::vector<int> entries;    // the entries selected, ascending (all when the path names none)
  double lower = -std::numeric_limits<double>::infinity();  // a term's TermParameter::lower
  double scale = 1.0;                                        // a term's TermParameter::scale

  int size() const { return static_cast<int>(entries.size()); }
  // "agents[car2].goal[3]": the name of one selected entry (index into entries).
  std::string entryLabel(int e) const;
};

// The coupling entries of a game: per entry, its couplings (indices into game.couplings).
std::vector<std::vector<int>> couplingEntries(const Game& game);

// Throws ParameterPathError naming the path when it names nothing in the game.
ResolvedParameter resolveParameter(const Game& game, const ParameterPath& path);
inline ResolvedParameter resolveParameter(const Game& game, const std::string& text) {
  return resolveParameter(game, parseParameterPath(text));
}

// The parameter's whole value in the game (full_size entries) and the selected entries.
Vector fullParameterValue(const Game& game, const ResolvedParameter& p);
Vector parameterValue(const Game& game, const ResolvedParameter& p);
// Replaces the selected entries (value.size() == p.size()). Throws
// std::invalid_argument (the term's own check: a negative weight, a
// non-positive d_prox...) and leaves the game unchanged then.
void setParameterValue(Game& game, const ResolvedParameter& p, const Vector& value);

// Smallest valid value of an entry (weights >= 0, R > 0, ...; -inf when unbounded),
// for steps that must stay in range; a term's other checks are withParameter's.
double parameterLowerBound(const ResolvedParameter& p);

}  // namespace pilqr
