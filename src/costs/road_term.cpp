// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/costs/road_term.hpp"

#include <cmath>
#include <stdexcept>

#include "pilqr/costs/lane_term.hpp"
#include "pilqr/costs/road_edges.hpp"

namespace pilqr {

RoadTerm::RoadTerm(std::shared_ptr<const Polyline> left, std::shared_ptr<const Polyline> right, Footprint footprint,
                   double margin, double weight)
    : edges_{std::move(left), std::move(right)}, footprint_(std::move(footprint)), margin_(margin),
      weight_(weight) {}

std::unique_ptr<TermData> RoadTerm::createData(int horizon) const {
  return std::make_unique<ProjectionHints>(horizon + 1, 2 * static_cast<int>(footprint_.offsets.size()));
}

// visit(clearance): one footprint circle against one edge (costs/road_edges.hpp).
template <class Visit>
void RoadTerm::forEachHinge(const TermKnot& knot, const ConstVectorRef& x, TermData* data, bool derivatives,
                            Visit&& visit) const {
  const double clearance = footprint_.radius + margin_;
  const bool heading = x.size() > 2;
  // footprintCircle's circles, with one sine and cosine of the heading for all of them.
  const double theta = heading ? x(2) : 0.0, cos_theta = std::cos(theta), sin_theta = std::sin(theta);
  for (std::size_t j = 0; j < footprint_.offsets.size(); ++j) {
    const CircleCentre c = circleCentre(x(0), x(1), cos_theta, sin_theta, heading ? footprint_.offsets[j] : 0.0);
    for (const RoadSide side : {RoadSide::kLeft, RoadSide::kRight}) {
      const int slot = static_cast<int>(2 * j + static_cast<int>(side));
      const PolylineProjection pr = projectWithHint(edges_.edge(side), c.c, knot, slot, data);
      // The derivatives only of a hinge that is on (the others add nothing).
      EdgeClearance e = edgeClearance(pr, c, side, clearance, false);
      if (derivatives && e.excess > 0.0) e = edgeClearance(pr, c, side, clearance, true);
      visit(e);
    }
  }
}

double RoadTerm::value(const TermKnot& knot, const ConstVectorRef& x, const ConstVectorRef&, TermData* data) const {
  double v = 0.0;
  forEachHinge(knot, x, data, false, [&](const EdgeClearance& e) {
    if (e.excess > 0.0) v += weight_ * e.excess * e.excess;
  });
  return v;
}

double RoadTerm::violation(const ConstVectorRef& x) const {
  double worst = -INFINITY;
  forEachHinge(TermKnot{-1, false}, x, nullptr, false,
               [&](const EdgeClearance& e) { worst = std::max(worst, e.excess); });
  return worst;
}

void RoadTerm::addDerivatives(const TermKnot& knot, const ConstVectorRef& x, const ConstVectorRef&, double scale,
                              AgentDerivatives& out, TermData* data) const {
  const bool pose = x.size() > 2 && footprint_.maxOffset() > 0.0;
  const int n = pose ? 3 : 2;
  forEachHinge(knot, x, data, true, [&](const EdgeClearance& e) {
    if (e.excess <= 0.0) return;
    const double f = 2.0 * weight_ * scale;
    const Eigen::Vector3d& gz = e.d.gradient;
    out.lx.head(n) += f * e.excess * gz.head(n);
    const Eigen::Matrix3d gg = gz * gz.transpose();
    out.lxx.topLeftCorner(n, n) += f * (gg + e.excess * e.d.hessian).topLeftCorner(n, n);
    out.lxx_gn.topLeftCorner(n, n) += f * gg.topLeftCorner(n, n);
  });
}

std::vector<TermParameter> RoadTerm::parameters() const {
  return {{"margin", Vector::Constant(1, margin_), 0.0}, {"weight", Vector::Constant(1, weight_), 0.0}};
}

AgentCostTermPtr RoadTerm::withParameter(const std::string& name, const Vector& value) const {
  if (name != "margin" && name != "weight") return AgentCostTerm::withParameter(name, value);
  if (value.size() != 1 || !(value(0) >= 0.0)) throw std::invalid_argument(name + " needs one non-negative number");
  auto copy = std::make_shared<RoadTerm>(*this);
  (name == "margin" ? copy->margin_ : copy->weight_) = value(0);
  return copy;
}

AgentCostTermPtr makeRoadTerm(const TermArguments& args, const AgentTermContext& agent) {
  args.allowOnly({"width", "length", "circles", "margin", "weight", "left", "right"});
  if (agent.position_dim != 2) args.fail("type", "a road term needs a planar agent");
  if (args.has("length") && agent.dynamics != "unicycle" && agent.dynamics != "bicycle")
    args.fail("length", "a footprint with a length needs a heading at x(2): dynamics unicycle or bicycle");
  Footprint footprint = args.has("length") ? footprintArgument(args) : Footprint::circle(0.5 * args.positive("width"));
  auto left = polylineArgument(args, "left", agent.route ? &agent.route->left : nullptr);
  auto right = polylineArgument(args, "right", agent.route ? &agent.route->right : nullptr);
  return std::make_shared<RoadTerm>(std::move(left), std::move(right), std::move(footprint),
                                    args.nonNegative("margin", 0.0), args.nonNegative("weight", 100.0));
}

}  // namespace pilqr
