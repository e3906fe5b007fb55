#pragma once
// Pairwise proximity penalty on the distance d between two agents' positions:
//   C(d) = (d - d_prox)^2 if d < d_prox, else 0   (unweighted; weights live in the game).
// Derivatives are taken with respect to the position difference delta = p_i - p_j,
// so agent i sees +g, agent j sees -g, and the Hessian blocks are +H, -H.
#include <algorithm>
#include <cmath>

#include <Eigen/Core>

namespace pilqr {

struct ProximityDerivatives {
  bool active = false;     // d < d_prox; otherwise value, gradient and Hessian are zero
  double value = 0.0;
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();  // first `dim` entries used
  Eigen::Matrix3d hessian = Eigen::Matrix3d::Zero();   // top-left dim x dim used
  // Its positive semidefinite (Gauss-Newton) part 2 n n' alone.
  Eigen::Matrix3d hessian_gauss_newton = Eigen::Matrix3d::Zero();

  void scale(double factor) {
    value *= factor;
    gradient *= factor;
    hessian *= factor;
    hessian_gauss_newton *= factor;
  }
};

struct ProximityCost {
  double d_prox = 1.0;
  int dim = 2;  // 2 (xy) or 3 (xyz)

  // Below this distance the direction delta/d is numerical noise (two agents
  // on the same point, e.g. crossing paths under zero controls); the
  // derivatives then use the fixed direction +x, which keeps them finite and
  // deterministic: any unit direction is a valid descent direction at d = 0.
  static constexpr double kCoincidentDistance = 1e-9;

  // Exact Hessian: 2 n n' along the separation and 2 (d - d_prox)/d across it,
  // which tends to -infinity as d -> 0. The across-curvature factor is clamped
  // below at `curvature_floor` (the solver's default -1: exact for
  // d >= d_prox/2) so that regularization keeps the LQ subproblem convex
  // without swamping it. Pass -infinity for the exact Hessian.
  static constexpr double kDefaultCurvatureFloor = -1.0;

  double value(double d) const { return d < d_prox ? (d - d_prox) * (d - d_prox) : 0.0; }

  template <class Delta>
  ProximityDerivatives derivatives(const Delta& delta,
                                   double curvature_floor = kDefaultCurvatureFloor) const;
};

template <class Delta>
ProximityDerivatives ProximityCost::derivatives(const Delta& delta, double curvature_floor) const {
  ProximityDerivatives out;
  Eigen::Vector3d diff = Eigen::Vector3d::Zero();
  for (int a = 0; a < dim; ++a) diff(a) = delta(a);
  const double d = diff.norm();
  if (!(d < d_prox)) return out;
  out.active = true;
  out.value = (d - d_prox) * (d - d_prox);
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  if (d > kCoincidentDistance) {
    n = diff / d;
  } else {
    n(0) = 1.0;
  }
  out.gradient = 2.0 * (d - d_prox) * n;
  const double across =
      d > kCoincidentDistance ? std::max((d - d_prox) / d, curvature_floor) : curvature_floor;
  const double across_factor = std::isfinite(across) ? across : -1.0 / kCoincidentDistance;
  Eigen::Matrix3d projector = Eigen::Matrix3d::Zero();
  projector.topLeftCorner(dim, dim).setIdentity();
  const Eigen::Matrix3d nn = n * n.transpose();
  out.hessian_gauss_newton = 2.0 * nn;
  out.hessian = out.hessian_gauss_newton + 2.0 * across_factor * (projector - nn);
  return out;
}

}  // namespace pilqr
