// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// `type: lane`: follow a lane's centre line (the agent's route, or the
// entry's own `centre:` points), for agents whose state is (px, py, theta, v):
//   w_lat (d - offset)^2 + w_head (theta - psi)^2 + w_speed (v cos(theta - psi) - v_nom(t))^2
// d the signed lateral offset from the smoothed centre line, psi its heading
// at the closest point; offset the signed lateral place the agent keeps
// (positive to the left: a driver who keeps off the centre) (shapes/polyline.hpp: smooth at vertices, exact first
// and second derivatives), theta - psi wrapped to [-pi, pi), and
// v cos(theta - psi) the speed along the lane. Stage knots only.
//
// v_nom(t) = nominal_speed + speed_trend t, t = k dt the knot's time from the
// game's start: a driver who keeps accelerating (a green light) or braking (a
// platoon slowing down) follows a speed that changes over the horizon, and a
// fit of speed_trend to observed motion carries that trend into a prediction.
// A trend does not take v_nom below min(nominal_speed, 0): a braking car
// stops, it does not reverse.
//
// Progress: each knot's projection starts from that knot's last projection
// (its TermData), or the previous knot's, and descends locally along the lane
// (Polyline::project with a hint), so it does not jump to a far part of a
// lane that curves back; a knot never projected before starts from a search
// over the whole lane.
#include <memory>

#include "pilqr/core/term_arguments.hpp"
#include "pilqr/costs/agent_cost_term.hpp"
#include "pilqr/shapes/polyline.hpp"

namespace pilqr {

// The projection hints of a term on polylines: one arc length per knot and slot.
struct ProjectionHints final : TermData {
  ProjectionHints(int knots, int slots);
  // The hint for knot k's slot (NaN: none): its own, else knot k - 1's.
  double hint(int k, int slot) const;
  void store(int k, int slot, double s) { s_[static_cast<std::size_t>(k) * slots_ + slot] = s; }

 private:
  int knots_, slots_;
  std::vector<double> s_;
};

// Projects with the hints (a whole-curve search when there is none) and stores the result.
PolylineProjection projectWithHint(const Polyline& line, const Eigen::Vector2d& p, const TermKnot& knot, int slot,
                                   TermData* data);

class LaneTerm final : public AgentCostTerm {
 public:
  LaneTerm(std::shared_ptr<const Polyline> centre, double nominal_speed, double weight_lateral,
           double weight_heading, double weight_speed, double offset = 0.0, double speed_trend = 0.0,
           double dt = 0.1);

  // v_nom at knot k (the header's formula).
  double nominalSpeedAt(int k) const;

  std::string_view type() const override { return "lane"; }
  std::unique_ptr<TermData> createData(int horizon) const override;
  double value(const TermKnot& knot, const ConstVectorRef& x, const ConstVectorRef& u, TermData* data) const override;
  void addDerivatives(const TermKnot& knot, const ConstVectorRef& x, const ConstVectorRef& u, double scale,
                      AgentDerivatives& out, TermData* data) const override;
  std::vector<TermParameter> parameters() const override;
  AgentCostTermPtr withParameter(const std::string& name, const Vector& value) const override;

 private:
  std::shared_ptr<const Polyline> centre_;
  double nominal_speed_, weight_lateral_, weight_heading_, weight_speed_, offset_, speed_trend_, dt_;
};

// Arguments: nominal_speed (default: the route's speed limit), weight_lateral,
// weight_heading, weight_speed (defaults 1, 1, 1), offset (m, default 0),
// speed_trend (m/s^2, default 0), optional centre: [[x, y], ...].
AgentCostTermPtr makeLaneTerm(const TermArguments& args, const AgentTermContext& agent);

// A polyline from `key`'s rows, or else the route's points; errors name the key.
std::shared_ptr<const Polyline> polylineArgument(const TermArguments& args, const std::string& key,
                                                 const std::vector<Eigen::Vector2d>* route_points);

// The agent has a heading at x(2) and a speed at x(3) (unicycle, bicycle), else the term's error.
void requireHeadingAndSpeed(const TermArguments& args, const AgentTermContext& agent, const char* term);

}  // namespace pilqr
