// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Several parameters stacked into one vector theta (in the order given), the
// unknowns of a sensitivity or a fit.
#include <string>
#include <vector>

#include "pilqr/sensitivity/parameter_path.hpp"

namespace pilqr {

class ParameterSet {
 public:
  ParameterSet() = default;
  // Resolves every path against the game (ParameterPathError naming the
  // first bad one); a path that selects entries another already selected is refused.
  ParameterSet(const Game& game, const std::vector<std::string>& paths);

  int size() const { return size_; }  // scalar entries of theta
  const std::vector<ResolvedParameter>& parameters() const { return parameters_; }
  int offset(int p) const { return offsets_[p]; }  // of parameter p in theta
  // Per entry of theta: its parameter and its label ("agents[car2].goal[3]").
  int parameterOf(int j) const { return owner_[j]; }
  std::string label(int j) const;

  Vector values(const Game& game) const;
  // A copy of the game with theta's values; apply changes the game in place,
  // all or nothing (std::invalid_argument on a value out of range).
  Game applied(const Game& game, const Vector& theta) const;
  void apply(Game& game, const Vector& theta) const;
  // Smallest valid value of every entry (-inf: unbounded).
  Vector lowerBounds() const;
  // Every entry's scale at theta, max(TermParameter::scale, |theta_j|): what a
  // fit's steps and its prior's default widths are relative to.
  Vector scales(const Vector& theta) const;

 private:
  std::vector<ResolvedParameter> parameters_;
  std::vector<int> offsets_, owner_;
  int size_ = 0;
};

}  // namespace pilqr
