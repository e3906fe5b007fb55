// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/costs/lane_term.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "pilqr/costs/state_residual.hpp"

namespace pilqr {

ProjectionHints::ProjectionHints(int knots, int slots)
    : knots_(knots), slots_(slots),
      s_(static_cast<std::size_t>(knots) * slots, std::numeric_limits<double>::quiet_NaN()) {}

double ProjectionHints::hint(int k, int slot) const {
  if (k < 0 || k >= knots_) return std::numeric_limits<double>::quiet_NaN();
  const double own = s_[static_cast<std::size_t>(k) * slots_ + slot];
  if (std::isfinite(own) || k == 0) return own;
  return s_[static_cast<std::size_t>(k - 1) * slots_ + slot];
}

PolylineProjection projectWithHint(const Polyline& line, const Eigen::Vector2d& p, const TermKnot& knot, int slot,
                                   TermData* data) {
  auto* hints = static_cast<ProjectionHints*>(data);
  const double hint = hints ? hints->hint(knot.k, slot) : std::numeric_limits<double>::quiet_NaN();
  PolylineProjection pr = std::isfinite(hint) ? line.project(p, hint) : line.project(p);
  if (hints && knot.k >= 0) hints->store(knot.k, slot, pr.s);
  return pr;
}

std::shared_ptr<const Polyline> polylineArgument(const TermArguments& args, const std::string& key,
                                                 const std::vector<Eigen::Vector2d>* route_points) {
  std::vector<Eigen::Vector2d> points;
  if (args.has(key)) {
    const std::vector<Vector> rows = args.rows(key);
    for (std::size_t r = 0; r < rows.size(); ++r) {
      if (rows[r].size() != 2) args.fail(key, "each point needs 2 coordinates [x, y]", static_cast<int>(r));
      points.emplace_back(rows[r](0), rows[r](1));
    }
  } else if (route_points && !route_points->empty()) {
    points = *route_points;
  } else {
    args.fail(key, "missing '" + key + "' (and the agent has no route: give it a `route:` of the map's lanes)");
  }
  try {
    return std::make_shared<Polyline>(std::move(points));
  } catch (const std::invalid_argument& e) {
    args.fail(key, e.what());
  }
}

void requireHeadingAndSpeed(const TermArguments& args, const AgentTermContext& agent, const char* term) {
  if (agent.dynamics != "unicycle" && agent.dynamics != "bicycle")
    args.fail("type", std::string("a ") + term + " term needs a state (px, py, theta, v): dynamics unicycle or "
                      "bicycle, not '" + agent.dynamics + "'");
}

LaneTerm::LaneTerm(std::shared_ptr<const Polyline> centre, double nominal_speed, double weight_lateral,
                   double weight_heading, double weight_speed, double offset, double speed_trend, double dt)
    : centre_(std::move(centre)), nominal_speed_(nominal_speed), weight_lateral_(weight_lateral),
      weight_heading_(weight_heading), weight_speed_(weight_speed), offset_(offset), speed_trend_(speed_trend),
      dt_(dt) {}

double LaneTerm::nominalSpeedAt(int k) const {
  // A braking trend ends at rest, not in reverse. The floor min(nominal, 0) is
  // continuous in both parameters (a fit may pass nominal_speed through 0).
  return std::max(nominal_speed_ + speed_trend_ * (k * dt_), std::min(nominal_speed_, 0.0));
}

std::unique_ptr<TermData> LaneTerm::createData(int horizon) const {
  return std::make_unique<ProjectionHints>(horizon + 1, 1);
}

namespace {

struct LaneResiduals {
  StateResidual lateral, heading, speed;
};

double wrapAngle(double a) { return a - 2.0 * std::numbers::pi * std::floor((a + std::numbers::pi) / (2.0 * std::numbers::pi)); }

LaneResiduals residuals(const PolylineProjection& pr, const ConstVectorRef& x, double nominal_speed, double offset,
                        bool derivatives) {
  LaneResiduals out;
  out.lateral.r = pr.lateral - offset;
  const double dh = wrapAngle(x(2) - pr.heading);
  out.heading.r = dh;
  const double c = std::cos(dh), s = std::sin(dh), v = x(3);
  out.speed.r = v * c - nominal_speed;
  if (!derivatives) return out;
  out.lateral.g.head<2>() = pr.dlateral;
  out.lateral.H.topLeftCorner<2, 2>() = pr.d2lateral;
  out.heading.g << -pr.dheading, 1.0, 0.0;
  out.heading.H.topLeftCorner<2, 2>() = -pr.d2heading;
  const Eigen::Vector4d ev = Eigen::Vector4d::UnitW();
  const Eigen::Vector4d& gh = out.heading.g;
  out.speed.g = c * ev - v * s * gh;
  out.speed.H = -v * c * gh * gh.transpose() - v * s * out.heading.H - s * (ev * gh.transpose() + gh * ev.transpose());
  return out;
}

}  // namespace

double LaneTerm::value(const TermKnot& knot, const ConstVectorRef& x, const ConstVectorRef&, TermData* data) const {
  const PolylineProjection pr = projectWithHint(*centre_, x.head<2>(), knot, 0, data);
  const LaneResiduals r = residuals(pr, x, nominalSpeedAt(knot.k), offset_, false);
  return weight_lateral_ * r.lateral.r * r.lateral.r + weight_heading_ * r.heading.r * r.heading.r +
         weight_speed_ * r.speed.r * r.speed.r;
}

void LaneTerm::addDerivatives(const TermKnot& knot, const ConstVectorRef& x, const ConstVectorRef&, double scale,
                              AgentDerivatives& out, TermData* data) const {
  const PolylineProjection pr = projectWithHint(*centre_, x.head<2>(), knot, 0, data);
  const LaneResiduals r = residuals(pr, x, nominalSpeedAt(knot.k), offset_, true);
  addWeightedSquare(weight_lateral_, r.lateral, scale, out);
  addWeightedSquare(weight_heading_, r.heading, scale, out);
  addWeightedSquare(weight_speed_, r.speed, scale, out);
}

std::vector<TermParameter> LaneTerm::parameters() const {
  auto one = [](double v) { return Vector::Constant(1, v); };
  return {{"nominal_speed", one(nominal_speed_)},
          {"weight_lateral", one(weight_lateral_), 0.0},
          {"weight_heading", one(weight_heading_), 0.0},
          {"weight_speed", one(weight_speed_), 0.0},
          {"offset", one(offset_)},
          // Scale 6 m/s^2 (hard braking): a fit's default prior width is then 3 m/s^2, firm braking.
          {"speed_trend", one(speed_trend_), -std::numeric_limits<double>::infinity(), 6.0}};
}

AgentCostTermPtr LaneTerm::withParameter(const std::string& name, const Vector& value) const {
  auto copy = std::make_shared<LaneTerm>(*this);
  double* target = name == "nominal_speed"    ? &copy->nominal_speed_
                   : name == "weight_lateral" ? &copy->weight_lateral_
                   : name == "weight_heading" ? &copy->weight_heading_
                   : name == "weight_speed"   ? &copy->weight_speed_
                   : name == "offset"         ? &copy->offset_
                   : name == "speed_trend"    ? &copy->speed_trend_
                                              : nullptr;
  if (!target) return AgentCostTerm::withParameter(name, value);
  if (value.size() != 1 || !std::isfinite(value(0))) throw std::invalid_argument(name + " needs one finite number");
  if (name.starts_with("weight_") && value(0) < 0.0) throw std::invalid_argument(name + " must be non-negative");
  *target = value(0);
  return copy;
}

AgentCostTermPtr makeLaneTerm(const TermArguments& args, const AgentTermContext& agent) {
  args.allowOnly(
      {"nominal_speed", "weight_lateral", "weight_heading", "weight_speed", "offset", "speed_trend", "centre"});
  requireHeadingAndSpeed(args, agent, "lane");
  auto centre = polylineArgument(args, "centre", agent.route ? &agent.route->centre : nullptr);
  double nominal = 0.0;
  if (args.has("nominal_speed")) {
    nominal = args.number("nominal_speed");
  } else if (agent.route && std::isfinite(agent.route->speed_limit)) {
    nominal = agent.route->speed_limit;
  } else {
    args.fail("nominal_speed", "missing 'nominal_speed' (the route has no speed limit to take it from)");
  }
  return std::make_shared<LaneTerm>(std::move(centre), nominal, args.nonNegative("weight_lateral", 1.0),
                                    args.nonNegative("weight_heading", 1.0), args.nonNegative("weight_speed", 1.0),
                                    args.number("offset", 0.0), args.number("speed_trend", 0.0), agent.dt);
}

}  // namespace pilqr
