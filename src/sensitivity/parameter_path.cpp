// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/sensitivity/parameter_path.hpp"

#include <algorithm>
#include <cctype>
#include <set>

#include "pilqr/core/closest_name.hpp"

namespace pilqr {
namespace {

const std::vector<std::string> kTrackingFields = {"goal", "u_ref", "Q", "R", "Qf"};

bool isIdentifierChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'; }

// A cursor over the path's text with the error messages of the grammar.
class PathReader {
 public:
  explicit PathReader(const std::string& text) : text_(text) {}

  bool done() const { return at_ >= text_.size(); }
  bool peek(char c) const { return !done() && text_[at_] == c; }
  bool accept(char c) {
    if (!peek(c)) return false;
    ++at_;
    return true;
  }
  void expect(char c, const std::string& what) {
    if (!accept(c)) fail("expected '" + std::string(1, c) + "' " + what);
  }
  bool acceptWord(const std::string& word) {
    if (text_.compare(at_, word.size(), word) != 0) return false;
    const std::size_t end = at_ + word.size();
    if (end < text_.size() && isIdentifierChar(text_[end])) return false;
    at_ = end;
    return true;
  }
  std::string identifier(const std::string& what) {
    const std::size_t start = at_;
    while (!done() && isIdentifierChar(text_[at_])) ++at_;
    if (at_ == start) fail("expected " + what);
    return text_.substr(start, at_ - start);
  }
  // Inside [...]: everything up to the closing bracket.
  std::string bracketed(const std::string& what) {
    expect('[', "before " + what);
    const std::size_t close = text_.find(']', at_);
    if (close == std::string::npos) fail("a '[' without its ']'");
    std::string inside = text_.substr(at_, close - at_);
    at_ = close + 1;
    if (inside.empty()) fail("empty [] (expected " + what + ")");
    return inside;
  }
  [[noreturn]] void fail(const std::string& why) const {
    throw ParameterPathError(text_, why + " at character " + std::to_string(at_ + 1) +
                                        " (paths look like agents[car2].goal, couplings[0].weight; docs/inverse.md)");
  }

 private:
  const std::string& text_;
  std::size_t at_ = 0;
};

bool parseIndex(const std::string& s, int& out) {
  if (s.empty() || s.size() > 9) return false;
  for (char c : s)
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  out = std::stoi(s);
  return true;
}

std::vector<int> parseEntries(PathReader& reader) {
  std::vector<int> entries;
  if (!reader.peek('[')) return entries;
  const std::string inside = reader.bracketed("entry indices");
  std::size_t start = 0;
  while (start <= inside.size()) {
    const std::size_t comma = std::min(inside.find(',', start), inside.size());
    std::string item = inside.substr(start, comma - start);
    item.erase(0, item.find_first_not_of(' '));
    item.erase(item.find_last_not_of(' ') + 1);
    int index = 0;
    if (!parseIndex(item, index)) reader.fail("entry '" + item + "' is not a non-negative integer");
    entries.push_back(index);
    start = comma + 1;
  }
  return entries;
}

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

int findAgent(const Game& game, const std::string& path, const std::string& selector) {
  for (int i = 0; i < game.agentCount(); ++i)
    if (game.agents[i].name == selector) return i;
  int index = 0;
  if (parseIndex(selector, index)) {
    if (index < game.agentCount()) return index;
    throw ParameterPathError(path, "agent index " + selector + " is out of range (the game has " +
                                       std::to_string(game.agentCount()) + " agents)");
  }
  std::set<std::string> names;
  std::vector<std::string> listed;
  for (const auto& a : game.agents) {
    names.insert(a.name);
    listed.push_back(a.name);
  }
  const std::string hint = closestName(selector, names);
  throw ParameterPathError(path, "no agent named '" + selector + "'" +
                                     (hint.empty() ? "" : " (did you mean " + hint + "?)") + "; agents: " +
                                     joined(listed));
}

template <class Term>
TermParameter termParameter(const Term& term, const std::string& path, const std::string& name,
                            const std::string& what) {
  std::vector<std::string> known;
  for (const auto& p : term.parameters()) {
    if (p.name == name) return p;
    known.push_back(p.name);
  }
  std::set<std::string> names(known.begin(), known.end());
  names.insert("weight");
  const std::string hint = closestName(name, names);
  throw ParameterPathError(path, what + " has no parameter '" + name + "'" +
                                     (hint.empty() ? "" : " (did you mean " + hint + "?)") +
                                     (known.empty() ? "; it has none" : "; its parameters: " + joined(known)));
}

bool isDiagonalMatrix(const Matrix& M) {
  for (Eigen::Index c = 0; c < M.cols(); ++c)
    for (Eigen::Index r = 0; r < M.rows(); ++r)
      if (r != c && M(r, c) != 0.0) return false;
  return true;
}

const Matrix* trackingMatrix(const TrackingCost& t, const std::string& name) {
  if (name == "Q") return &t.Q;
  if (name == "R") return &t.R;
  if (name == "Qf") return &t.Qf;
  return nullptr;
}

}  // namespace

ParameterPath parseParameterPath(const std::string& text) {
  ParameterPath p;
  p.text = text;
  PathReader reader(text);
  if (reader.acceptWord("agents")) {
    p.root = ParameterPath::Root::kAgent;
    p.selector = reader.bracketed("the agent's name or index");
    reader.expect('.', "after agents[...]");
    if (reader.acceptWord("costs")) {
      const std::string index = reader.bracketed("the cost term's index");
      if (!parseIndex(index, p.term)) reader.fail("costs[" + index + "]: the index is not a non-negative integer");
      reader.expect('.', "after costs[...]");
      p.field = reader.identifier("the term parameter's name");
    } else {
      p.field = reader.identifier("a field (goal, u_ref, Q, R, Qf or costs[i].NAME)");
      if (std::find(kTrackingFields.begin(), kTrackingFields.end(), p.field) == kTrackingFields.end()) {
        std::set<std::string> names(kTrackingFields.begin(), kTrackingFields.end());
        names.insert("costs");
        const std::string hint = closestName(p.field, names);
        reader.fail("'" + p.field + "' is not a fitted field of an agent" +
                    (hint.empty() ? "" : " (did you mean " + hint + "?)") +
                    "; fields: goal, u_ref, Q, R, Qf, costs[i].NAME");
      }
    }
    p.entries = parseEntries(reader);
  } else if (reader.acceptWord("couplings")) {
    p.root = ParameterPath::Root::kCoupling;
    p.selector = reader.bracketed("the coupling entry's index");
    int index = 0;
    if (!parseIndex(p.selector, index)) reader.fail("couplings[" + p.selector + "]: the index is not a non-negative integer");
    reader.expect('.', "after couplings[...]");
    p.field = reader.identifier("weight or a parameter of the coupling's term");
    if (p.field == "weight" && reader.accept('.')) p.weight_agent = reader.identifier("an agent's name");
    if (p.field != "weight") p.entries = parseEntries(reader);
  } else {
    reader.fail("a path starts with agents[...] or couplings[...]");
  }
  if (!reader.done()) reader.fail("unexpected text");
  return p;
}

std::vector<std::vector<int>> couplingEntries(const Game& game) {
  std::vector<std::vector<int>> entries;
  std::vector<const PairCostTerm*> terms;
  for (std::size_t c = 0; c < game.couplings.size(); ++c) {
    const PairCostTerm* term = game.couplings[c].term.get();
    const auto it = std::find(terms.begin(), terms.end(), term);
    if (it == terms.end()) {
      terms.push_back(term);
      entries.push_back({static_cast<int>(c)});
    } else {
      entries[it - terms.begin()].push_back(static_cast<int>(c));
    }
  }
  return entries;
}

std::string ResolvedParameter::entryLabel(int e) const {
  std::string base = path;
  // Drop an entry list the path gave: the label names the one entry.
  if (!base.empty() && base.back() == ']') {
    const std::size_t open = base.rfind('[');
    const std::size_t dot = base.rfind('.');
    if (open != std::string::npos && dot != std::string::npos && open > dot) base.erase(open);
  }
  return full_size == 1 ? base : base + "[" + std::to_string(entries[e]) + "]";
}

ResolvedParameter resolveParameter(const Game& game, const ParameterPath& path) {
  ResolvedParameter r;
  r.path = path.text;
  r.name = path.field;
  if (path.root == ParameterPath::Root::kAgent) {
    r.agent = findAgent(game, path.text, path.selector);
    const Agent& agent = game.agents[r.agent];
    if (path.term < 0) {
      r.target = ParameterTarget::kTracking;
      if (const Matrix* M = trackingMatrix(agent.tracking, path.field); M && !isDiagonalMatrix(*M))
        throw ParameterPathError(path.text, "agent '" + agent.name + "' has a full " + path.field +
                                                " matrix; only diagonal weights are fitted");
    } else {
      r.target = ParameterTarget::kAgentTerm;
      r.term = path.term;
      if (path.term >= static_cast<int>(agent.costs.size()))
        throw ParameterPathError(path.text, "agent '" + agent.name + "' has " + std::to_string(agent.costs.size()) +
                                                " cost terms (costs[0.." +
                                                std::to_string(static_cast<int>(agent.costs.size()) - 1) + "])");
      const TermParameter parameter = termParameter(*agent.costs[path.term], path.text, path.field,
                                                    "the " + std::string(agent.costs[path.term]->type()) + " term");
      r.lower = parameter.lower;
      r.scale = parameter.scale;
    }
  } else {
    const auto entries = couplingEntries(game);
    int index = 0;
    parseIndex(path.selector, index);
    if (index >= static_cast<int>(entries.size()))
      throw ParameterPathError(path.text, "the game has " + std::to_string(entries.size()) + " coupling entries" +
                                              (entries.empty() ? "" : " (couplings[0.." +
                                                                          std::to_string(entries.size() - 1) + "])"));
    r.entry = index;
    r.couplings = entries[index];
    if (path.field == "weight") {
      r.target = ParameterTarget::kCouplingWeight;
      if (!path.weight_agent.empty()) {
        r.agent = findAgent(game, path.text, path.weight_agent);
        bool member = false;
        for (int c : r.couplings)
          member = member || game.couplings[c].first == r.agent || game.couplings[c].second == r.agent;
        if (!member)
          throw ParameterPathError(path.text, "agent '" + path.weight_agent + "' is not in coupling entry " +
                                                  path.selector);
      } else {
        for (int c : r.couplings) {
          const Coupling& pair = game.couplings[c];
          const Coupling& first = game.couplings[r.couplings.front()];
          if (pair.weight_first != first.weight_first || pair.weight_second != first.weight_first ||
              pair.weight_first != pair.weight_second)
            throw ParameterPathError(path.text, "the entry's agents weigh it differently: name one agent's weight, "
                                                "couplings[" + path.selector + "].weight.NAME");
        }
      }
    } else {
      r.target = ParameterTarget::kCouplingTerm;
      const PairCostTerm& term = *game.couplings[r.couplings.front()].term;
      const TermParameter parameter =
          termParameter(term, path.text, path.field, "the " + std::string(term.type()) + " coupling");
      r.lower = parameter.lower;
      r.scale = parameter.scale;
    }
  }
  r.full_size = static_cast<int>(fullParameterValue(game, r).size());
  if (path.entries.empty()) {
    for (int e = 0; e < r.full_size; ++e) r.entries.push_back(e);
  } else {
    std::set<int> seen;
    for (int e : path.entries) {
      if (e >= r.full_size)
        throw ParameterPathError(path.text, "entry " + std::to_string(e) + " is out of range (" + r.name + " has " +
                                                std::to_string(r.full_size) + " entries)");
      if (!seen.insert(e).second) throw ParameterPathError(path.text, "entry " + std::to_string(e) + " is given twice");
    }
    r.entries.assign(seen.begin(), seen.end());
  }
  return r;
}

Vector fullParameterValue(const Game& game, const ResolvedParameter& p) {
  switch (p.target) {
    case ParameterTarget::kTracking: {
      for (const auto& tp : game.agents[p.agent].tracking.parameters())
        if (tp.name == p.name) return tp.value;
      break;
    }
    case ParameterTarget::kAgentTerm: {
      for (const auto& tp : game.agents[p.agent].costs[p.term]->parameters())
        if (tp.name == p.name) return tp.value;
      break;
    }
    case ParameterTarget::kCouplingWeight: {
      const Coupling& c = game.couplings[p.couplings.front()];
      if (p.agent < 0) return Vector::Constant(1, c.weight_first);
      for (int index : p.couplings) {
        const Coupling& pair = game.couplings[index];
        if (pair.first == p.agent) return Vector::Constant(1, pair.weight_first);
        if (pair.second == p.agent) return Vector::Constant(1, pair.weight_second);
      }
      break;
    }
    case ParameterTarget::kCouplingTerm: {
      for (const auto& tp : game.couplings[p.couplings.front()].term->parameters())
        if (tp.name == p.name) return tp.value;
      break;
    }
  }
  throw ParameterPathError(p.path, "the parameter no longer exists in this game");
}

Vector parameterValue(const Game& game, const ResolvedParameter& p) {
  const Vector full = fullParameterValue(game, p);
  Vector out(p.size());
  for (int e = 0; e < p.size(); ++e) out(e) = full(p.entries[e]);
  return out;
}

void setParameterValue(Game& game, const ResolvedParameter& p, const Vector& value) {
  if (value.size() != p.size())
    throw std::invalid_argument(p.path + ": needs " + std::to_string(p.size()) + " values, got " +
                                std::to_string(value.size()));
  if (!value.allFinite()) throw std::invalid_argument(p.path + ": values must be finite");
  Vector full = fullParameterValue(game, p);
  for (int e = 0; e < p.size(); ++e) full(p.entries[e]) = value(e);
  try {
    switch (p.target) {
      case ParameterTarget::kTracking: {
        TrackingCost& t = game.agents[p.agent].tracking;
        if (trackingMatrix(t, p.name) && (full.array() < 0.0).any())
          throw std::invalid_argument("weights must be non-negative");
        if (p.name == "R" && !(full.array() > 0.0).all()) throw std::invalid_argument("R must be positive");
        const auto replaced = t.withParameter(p.name, full);
        t = static_cast<const TrackingCost&>(*replaced);
        return;
      }
      case ParameterTarget::kAgentTerm: {
        auto& term = game.agents[p.agent].costs[p.term];
        term = term->withParameter(p.name, full);
        return;
      }
      case ParameterTarget::kCouplingWeight: {
        if (!(full(0) >= 0.0)) throw std::invalid_argument("a weight must be non-negative");
        for (int index : p.couplings) {
          Coupling& pair = game.couplings[index];
          if (p.agent < 0 || pair.first == p.agent) pair.weight_first = full(0);
          if (p.agent < 0 || pair.second == p.agent) pair.weight_second = full(0);
        }
        return;
      }
      case ParameterTarget::kCouplingTerm: {
        // One new term shared by the entry's pairs, so that the entry stays one entry.
        const PairCostTermPtr term = game.couplings[p.couplings.front()].term->withParameter(p.name, full);
        for (int index : p.couplings) game.couplings[index].term = term;
        return;
      }
    }
  } catch (const ParameterPathError&) {
    throw;
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(p.path + ": " + e.what());
  }
}

double parameterLowerBound(const ResolvedParameter& p) {
  if (p.target == ParameterTarget::kCouplingWeight) return 0.0;
  if (p.target == ParameterTarget::kTracking) {
    if (p.name == "Q" || p.name == "Qf") return 0.0;
    if (p.name == "R") return 1e-9;
  }
  if (p.target == ParameterTarget::kAgentTerm || p.target == ParameterTarget::kCouplingTerm) return p.lower;
  return -kInf;
}

}  // namespace pilqr
