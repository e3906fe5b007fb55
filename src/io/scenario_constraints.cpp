#include "scenario_constraints.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

namespace pilqr::scenario_constraints {
namespace {

using yaml_fields::Field;


std::string number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// One bound vector of `dim` entries; a lower bound may not be +inf, an upper not -inf.
Vector boundVector(const Field& f, int dim, const std::string& what, bool lower) {
  const Vector v = f.asBoundVector();
  if (v.size() != dim)
    f.fail("has " + std::to_string(v.size()) + " entries, but " + what + " has " + std::to_string(dim));
  for (int e = 0; e < dim; ++e)
    if (lower ? v(e) == kInf : v(e) == -kInf)
      f.element(e).fail(std::string("a ") + (lower ? "lower" : "upper") + " bound of " + (lower ? ".inf" : "-.inf") +
                        " admits no value (use " + (lower ? "-.inf" : ".inf") + " for none)");
  return v;
}

void boundPair(const Field& f, const char* lo_key, const char* hi_key, int dim, const std::string& what, Vector& lo,
               Vector& hi) {
  const bool has_lo = f.has(lo_key), has_hi = f.has(hi_key);
  if (!has_lo && !has_hi) return;
  lo = has_lo ? boundVector(f.child(lo_key), dim, what, true) : Vector::Constant(dim, -kInf);
  hi = has_hi ? boundVector(f.child(hi_key), dim, what, false) : Vector::Constant(dim, kInf);
  for (int e = 0; e < dim; ++e)
    if (lo(e) > hi(e)) {
      const Field where = has_lo ? f.child(lo_key).element(e) : f.child(hi_key).element(e);
      where.fail(std::string(lo_key) + "[" + std::to_string(e) + "] = " + number(lo(e)) + " is above " + hi_key + "[" +
                 std::to_string(e) + "] = " + number(hi(e)));
    }
}

// "all" or a list of distinct agent names -> ascending indices, at least `min_count`.
std::vector<int> members(const Field& f, const std::map<std::string, int>& index, std::size_t min_count,
                         const std::string& why) {
  std::vector<int> out = agentIndices(f, index);
  // "all" in a game with fewer agents is vacuous, not wrong (subGame drops such a constraint too).
  if (out.size() < min_count && !f.node.IsScalar()) f.fail(why);
  std::sort(out.begin(), out.end());
  return out;
}

Vector pointOrDirection(const Field& f) {
  const Vector v = f.asVector();
  if (v.size() != 2 && v.size() != 3)
    f.fail("has " + std::to_string(v.size()) + " entries, expected 2 (xy) or 3 (xyz)");
  return v;
}

double positive(const Field& f) {
  const double value = f.asNumber();
  if (!(value > 0.0)) f.fail("must be positive");
  return value;
}

}  // namespace

std::vector<int> agentIndices(const Field& f, const std::map<std::string, int>& index) {
  std::vector<int> out;
  if (f.node.IsScalar()) {
    if (f.node.Scalar() != "all") f.fail("expected 'all' or a list of agent names, got '" + f.node.Scalar() + "'");
    for (int i = 0; i < static_cast<int>(index.size()); ++i) out.push_back(i);
    return out;
  }
  f.requireSequence();
  std::set<std::string> known;
  for (const auto& [name, i] : index) known.insert(name);
  for (std::size_t e = 0; e < f.node.size(); ++e) {
    const Field item = f.element(e);
    const std::string name = item.asString();
    const auto it = index.find(name);
    if (it == index.end()) {
      const std::string hint = yaml_fields::closestName(name, known);
      item.fail("unknown agent '" + name + "'" + (hint.empty() ? "" : " (did you mean '" + hint + "'?)"));
    }
    if (std::find(out.begin(), out.end(), it->second) != out.end()) item.fail("agent '" + name + "' is listed twice");
    out.push_back(it->second);
  }
  return out;
}

void parseBounds(const Field& f, Agent& agent) {
  const int nx = agent.dynamics->stateDim(), nu = agent.dynamics->controlDim();
  boundPair(f, "u_min", "u_max", nu, "dynamics '" + agent.dynamics_name + "' control", agent.u_min, agent.u_max);
  boundPair(f, "x_min", "x_max", nx, "dynamics '" + agent.dynamics_name + "' state", agent.x_min, agent.x_max);
}

void parseConstraint(const Field& f, Game& game, const std::map<std::string, int>& index) {
  f.requireMap();
  const Field type = f.child("type");
  const std::string name = type.asString();
  ConstraintSpec c;
  if (name == "min_distance") {
    f.rejectUnknownKeys({"type", "agents", "distance"});
    c.type = ConstraintType::kMinDistance;
    c.agents = members(f.child("agents"), index, 2, "a min_distance needs at least two agents");
    c.distance = positive(f.child("distance"));
  } else if (name == "obstacle") {
    f.rejectUnknownKeys({"type", "agents", "center", "radius"});
    c.type = ConstraintType::kObstacle;
    c.agents = members(f.child("agents"), index, 1, "an obstacle needs at least one agent");
    c.center = pointOrDirection(f.child("center"));
    c.radius = positive(f.child("radius"));
  } else if (name == "halfplane") {
    f.rejectUnknownKeys({"type", "agents", "normal", "offset"});
    c.type = ConstraintType::kHalfplane;
    c.agents = members(f.child("agents"), index, 1, "a halfplane needs at least one agent");
    const Field normal = f.child("normal");
    c.normal = pointOrDirection(normal);
    const double length = c.normal.norm();
    if (!(length > 0.0) || !std::isfinite(length)) normal.fail("must not be the zero vector");
    // The offset is a distance (m) along the unit normal: the wall is n . p = offset with |n| = 1.
    c.normal /= length;
    c.offset = f.child("offset").asNumber();
  } else {
    type.fail("unknown constraint type '" + name + "'" +
              [&] {
                const std::string hint = yaml_fields::closestName(name, {"min_distance", "obstacle", "halfplane"});
                return hint.empty() ? std::string() : " (did you mean '" + hint + "'?)";
              }() +
              " (known: min_distance, obstacle, halfplane)");
  }
  game.constraints.push_back(std::move(c));
}

}  // namespace pilqr::scenario_constraints
