// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// The joint dynamics along a trajectory to second order: at every step k the
// Jacobians A_k (n x n), B_k (n x m) of the discrete map F and, for the
// Hessian of a Lagrangian, the curvature sum_a lambda_a d^2 F_a / dz^2,
// z = (x_k, u_k).
//
// Exact curvature (Curvature::kExact) is the discrete map's own, RK4
// included, from central differences of its exact Jacobians: error
// O(h^2 F'''') + O(eps / h) with h = 1e-5 (1 + |z|), about 1e-10 relative;
// the derivatives of an equilibrium use it. Curvature::kEuler is the
// model's analytic Euler part dt lambda' f_zz (DiscreteDynamics::addCurvature:
// exact for Euler, O(dt^2) off for RK4): a dozen times cheaper, but Newton
// steps with it converge only linearly on RK4 games (about a digit a step),
// so the sensitivities' polish takes the exact one.
#include <vector>

#include "pilqr/game/trajectory.hpp"

namespace pilqr {

class TrajectoryDynamics {
 public:
  enum class Curvature { kNone, kEuler, kExact };

  explicit TrajectoryDynamics(const Game& game);  // `game` must outlive it
  explicit TrajectoryDynamics(Game&&) = delete;

  void linearize(const Trajectory& t, Curvature curvature = Curvature::kExact);

  int horizon() const { return static_cast<int>(A_.size()); }
  const Matrix& A(int k) const { return A_[k]; }  // n x n, block diagonal
  const Matrix& B(int k) const { return B_[k]; }  // n x m, block diagonal
  // Adds the curvature of lambda' F at step k into joint blocks (lambda: n);
  // not after linearize(t, kNone).
  void addCurvature(int k, const ConstVectorRef& lambda, MatrixRef hxx, MatrixRef hux, MatrixRef huu) const;

 private:
  const Game* game_;
  JointDynamics dynamics_;
  Curvature curvature_ = Curvature::kNone;
  std::vector<Vector> x_, u_;  // [k]: the linearization point (kEuler's curvature needs it)
  std::vector<Matrix> A_, B_;
  // [k][agent][c]: d [A_i B_i] / d z_c for c over agent i's (x_i, u_i): nx_i x (nx_i + nu_i).
  std::vector<std::vector<std::vector<Matrix>>> dJ_;
  mutable std::vector<Matrix> curvature_scratch_;  // [agent]: (nx_i + nu_i)^2, addCurvature's work space
};

}  // namespace pilqr
