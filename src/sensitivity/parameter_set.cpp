// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/sensitivity/parameter_set.hpp"

#include <algorithm>

namespace pilqr {
namespace {

// Two parameters that name the same value (the same tracking field of an
// agent, the same term parameter, the same coupling weights).
bool sameValue(const ResolvedParameter& a, const ResolvedParameter& b) {
  if (a.target != b.target || a.name != b.name) return false;
  switch (a.target) {
    case ParameterTarget::kTracking: return a.agent == b.agent;
    case ParameterTarget::kAgentTerm: return a.agent == b.agent && a.term == b.term;
    case ParameterTarget::kCouplingWeight: return a.entry == b.entry && (a.agent < 0 || b.agent < 0 || a.agent == b.agent);
    case ParameterTarget::kCouplingTerm: return a.entry == b.entry;
  }
  return false;
}

}  // namespace

ParameterSet::ParameterSet(const Game& game, const std::vector<std::string>& paths) {
  for (const auto& text : paths) {
    ResolvedParameter p = resolveParameter(game, text);
    for (const auto& q : parameters_) {
      if (!sameValue(p, q)) continue;
      std::vector<int> both;
      std::set_intersection(p.entries.begin(), p.entries.end(), q.entries.begin(), q.entries.end(),
                            std::back_inserter(both));
      if (!both.empty() || p.target == ParameterTarget::kCouplingWeight)
        throw ParameterPathError(text, "names a value that " + q.path + " names already");
    }
    offsets_.push_back(size_);
    for (int e = 0; e < p.size(); ++e) owner_.push_back(static_cast<int>(parameters_.size()));
    size_ += p.size();
    parameters_.push_back(std::move(p));
  }
}

std::string ParameterSet::label(int j) const {
  const int p = owner_[j];
  return parameters_[p].entryLabel(j - offsets_[p]);
}

Vector ParameterSet::values(const Game& game) const {
  Vector theta(size_);
  for (std::size_t p = 0; p < parameters_.size(); ++p)
    theta.segment(offsets_[p], parameters_[p].size()) = parameterValue(game, parameters_[p]);
  return theta;
}

void ParameterSet::apply(Game& game, const Vector& theta) const {
  if (theta.size() != size_)
    throw std::invalid_argument("theta has " + std::to_string(theta.size()) + " entries, the parameters " +
                                std::to_string(size_));
  Game copy = game;  // all or nothing
  for (std::size_t p = 0; p < parameters_.size(); ++p)
    setParameterValue(copy, parameters_[p], theta.segment(offsets_[p], parameters_[p].size()));
  game = std::move(copy);
}

Game ParameterSet::applied(const Game& game, const Vector& theta) const {
  Game copy = game;
  apply(copy, theta);
  return copy;
}

Vector ParameterSet::scales(const Vector& theta) const {
  Vector out(size_);
  for (int j = 0; j < size_; ++j) out(j) = std::max(parameters_[owner_[j]].scale, std::abs(theta(j)));
  return out;
}

Vector ParameterSet::lowerBounds() const {
  Vector lower(size_);
  for (int j = 0; j < size_; ++j) lower(j) = parameterLowerBound(parameters_[owner_[j]]);
  return lower;
}

}  // namespace pilqr
