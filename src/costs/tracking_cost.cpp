#include "pilqr/costs/tracking_cost.hpp"

namespace pilqr {

// Each quadratic form is written as a sum over entries so that no temporary
// vector is allocated: these run inside the solver's hot loop.
namespace {
double quadraticForm(const Matrix& M, const ConstVectorRef& z, const Vector& ref) {
  double value = 0.0;
  const Eigen::Index n = z.size();
  for (Eigen::Index c = 0; c < n; ++c) {
    const double zc = z(c) - ref(c);
    if (zc == 0.0) continue;
    double column = 0.0;
    for (Eigen::Index r = 0; r < n; ++r) column += M(r, c) * (z(r) - ref(r));
    value += zc * column;
  }
  return value;
}

void addQuadraticGradient(const Matrix& M, const ConstVectorRef& z, const Vector& ref,
                          double scale, VectorRef g) {
  const Eigen::Index n = z.size();
  for (Eigen::Index c = 0; c < n; ++c) {
    const double zc = scale * 2.0 * (z(c) - ref(c));
    if (zc == 0.0) continue;
    for (Eigen::Index r = 0; r < n; ++r) g(r) += M(r, c) * zc;  // M symmetric
  }
}
}  // namespace

double TrackingCost::stage(const ConstVectorRef& x, const ConstVectorRef& u) const {
  return quadraticForm(Q, x, goal) + quadraticForm(R, u, u_ref);
}

double TrackingCost::terminal(const ConstVectorRef& x) const { return quadraticForm(Qf, x, goal); }

void TrackingCost::addStageGradient(const ConstVectorRef& x, const ConstVectorRef& u, double scale,
                                    VectorRef gx, VectorRef gu) const {
  addQuadraticGradient(Q, x, goal, scale, gx);
  addQuadraticGradient(R, u, u_ref, scale, gu);
}

void TrackingCost::addTerminalGradient(const ConstVectorRef& x, VectorRef gx) const {
  addQuadraticGradient(Qf, x, goal, 1.0, gx);
}

}  // namespace pilqr
