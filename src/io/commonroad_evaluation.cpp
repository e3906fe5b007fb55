// SPDX-License-Identifier: BSD-3-Clause
// A result against a CommonRoad recording: displacement errors, overlaps of
// the vehicles' rectangles, knots off the road (docs/commonroad.md).
#include "pilqr/io/commonroad_evaluation.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>

#include "pilqr/io/input_error.hpp"
#include "pilqr/shapes/oriented_box.hpp"
#include "pilqr/shapes/polygon.hpp"

namespace pilqr {
namespace {

constexpr double kTimeSlack = 1e-6;   // s: knot times that meet a recording step or a horizon
constexpr double kRoadSlack = 1e-6;   // m: a point this close to a lanelet's outline is on it

struct Pose {
  Eigen::Vector2d position;
  double heading = 0.0;
};

// The recording of an obstacle at time t (s) after step t0: a recorded step,
// or linearly between the two around t; none outside the recording.
std::optional<Pose> recordedAt(const CommonRoadDynamicObstacle& o, int t0, double t, double dt) {
  const double q = t / dt;
  const double nearest = std::round(q);
  if (std::abs(q - nearest) * dt < kTimeSlack) {
    const CommonRoadState* s = o.stateAt(t0 + static_cast<int>(nearest));
    if (!s) return std::nullopt;
    return Pose{s->position, s->orientation};
  }
  const int lo = static_cast<int>(std::floor(q));
  const CommonRoadState *a = o.stateAt(t0 + lo), *b = o.stateAt(t0 + lo + 1);
  if (!a || !b) return std::nullopt;
  const double w = q - lo;
  return Pose{(1 - w) * a->position + w * b->position,
              a->orientation + w * std::remainder(b->orientation - a->orientation, 2 * M_PI)};
}

// The footprint of a shape's first primitive at a pose: a rectangle or a circle.
struct ObstacleFootprint {
  bool circle = false;
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();  // in the obstacle's frame
  double orientation = 0.0, length = 0.0, width = 0.0, radius = 0.0;

  OrientedBox box(const Pose& pose) const {
    return {center(pose), pose.heading + orientation, length, width};
  }
  Eigen::Vector2d center(const Pose& pose) const {
    const double c = std::cos(pose.heading), s = std::sin(pose.heading);
    return pose.position + Eigen::Vector2d(c * offset.x() - s * offset.y(), s * offset.x() + c * offset.y());
  }
};

std::optional<ObstacleFootprint> footprintOf(const std::vector<CommonRoadShape>& shape) {
  if (shape.empty()) return std::nullopt;
  const CommonRoadShape& s = shape.front();
  ObstacleFootprint f;
  f.offset = s.center;
  if (s.kind == CommonRoadShape::Kind::kRectangle) {
    f.orientation = s.orientation;
    f.length = s.length;
    f.width = s.width;
    return f;
  }
  if (s.kind == CommonRoadShape::Kind::kCircle) {
    f.circle = true;
    f.radius = s.radius;
    return f;
  }
  return std::nullopt;  // a polygon footprint is not compared
}

double distanceToBox(const OrientedBox& box, const Eigen::Vector2d& p) {
  const Eigen::Vector2d d = p - box.center;
  const Eigen::Vector2d u(std::cos(box.heading), std::sin(box.heading)), v(-u.y(), u.x());
  const double x = std::max(std::abs(d.dot(u)) - box.length / 2, 0.0);
  const double y = std::max(std::abs(d.dot(v)) - box.width / 2, 0.0);
  return std::hypot(x, y);
}

bool footprintsOverlap(const ObstacleFootprint& fa, const Pose& pa, const ObstacleFootprint& fb, const Pose& pb) {
  if (fa.circle && fb.circle) return (fa.center(pa) - fb.center(pb)).norm() <= fa.radius + fb.radius;
  if (fa.circle) return distanceToBox(fb.box(pb), fa.center(pa)) <= fa.radius;
  if (fb.circle) return distanceToBox(fa.box(pa), fb.center(pb)) <= fb.radius;
  return overlaps(fa.box(pa), fb.box(pb));
}

// The lanelets' outlines with their bounding boxes (a quick reject).
class Road {
 public:
  explicit Road(const CommonRoadScenario& scenario) {
    for (const CommonRoadLanelet& l : scenario.lanelets) {
      Ring r;
      r.points = l.outline();
      r.lo = r.hi = r.points.front();
      for (const Eigen::Vector2d& p : r.points) r.lo = r.lo.cwiseMin(p), r.hi = r.hi.cwiseMax(p);
      rings_.push_back(std::move(r));
    }
  }
  bool contains(const Eigen::Vector2d& p) const {
    for (const Ring& r : rings_) {
      if ((p.array() < r.lo.array() - kRoadSlack).any() || (p.array() > r.hi.array() + kRoadSlack).any()) continue;
      if (insideRing(r.points, p) || distanceToRing(r.points, p) <= kRoadSlack) return true;
    }
    return false;
  }

 private:
  struct Ring {
    std::vector<Eigen::Vector2d> points;
    Eigen::Vector2d lo, hi;
  };
  std::vector<Ring> rings_;
};

// ADE and FDE per horizon of errors e[i] at times t[i] (increasing, > 0).
DisplacementErrors displacementErrors(const std::vector<double>& t, const std::vector<double>& e,
                                      const std::vector<double>& horizons) {
  DisplacementErrors d;
  const bool any = !t.empty();
  for (double h : horizons) {
    if (!any || t.back() < h - kTimeSlack) {
      d.ade.push_back(std::nullopt);
      d.fde.push_back(std::nullopt);
      continue;
    }
    double sum = 0.0;
    std::size_t n = 0;
    while (n < t.size() && t[n] <= h + kTimeSlack) sum += e[n++];
    d.ade.push_back(n ? std::optional<double>(sum / n) : std::nullopt);
    d.fde.push_back(n ? std::optional<double>(e[n - 1]) : std::nullopt);
  }
  if (any) {
    double sum = 0.0;
    for (double v : e) sum += v;
    d.ade_all = sum / e.size();
    d.fde_all = e.back();
  }
  return d;
}

// Mean over the agents that have each entry.
DisplacementErrors meanOf(const std::vector<const DisplacementErrors*>& all, std::size_t horizons) {
  DisplacementErrors m;
  auto mean = [](const std::vector<std::optional<double>>& values) -> std::optional<double> {
    double sum = 0.0;
    int n = 0;
    for (const auto& v : values)
      if (v) sum += *v, ++n;
    return n ? std::optional<double>(sum / n) : std::nullopt;
  };
  for (std::size_t h = 0; h < horizons; ++h) {
    std::vector<std::optional<double>> ade, fde;
    for (const DisplacementErrors* d : all) ade.push_back(d->ade[h]), fde.push_back(d->fde[h]);
    m.ade.push_back(mean(ade));
    m.fde.push_back(mean(fde));
  }
  std::vector<std::optional<double>> ade, fde;
  for (const DisplacementErrors* d : all) ade.push_back(d->ade_all), fde.push_back(d->fde_all);
  m.ade_all = mean(ade);
  m.fde_all = mean(fde);
  return m;
}

// The CommonRoad id ending a name (`car_363` -> 363), or none.
std::optional<int> idInName(const std::string& name, std::string* prefix) {
  const auto underscore = name.rfind('_');
  if (underscore == std::string::npos || underscore + 1 == name.size()) return std::nullopt;
  const std::string digits = name.substr(underscore + 1);
  if (digits.size() > 9 || !std::all_of(digits.begin(), digits.end(), [](unsigned char c) { return std::isdigit(c); }))
    return std::nullopt;
  *prefix = name.substr(0, underscore);
  return std::stoi(digits);
}

// What the overlap test knows of one participant.
struct Participant {
  std::string name;
  ObstacleFootprint footprint;
  std::vector<Pose> planned;  // per knot (agents; empty for recorded obstacles)
  const CommonRoadDynamicObstacle* recording = nullptr;
  const CommonRoadStaticObstacle* fixed = nullptr;
};

std::optional<Pose> recordedPose(const Participant& p, int t0, double t, double dt) {
  if (p.fixed) return Pose{p.fixed->initial_state.position, p.fixed->initial_state.orientation};
  if (!p.recording) return std::nullopt;
  return recordedAt(*p.recording, t0, t, dt);
}

}  // namespace

bool onRoad(const CommonRoadScenario& scenario, const Eigen::Vector2d& p) { return Road(scenario).contains(p); }

CommonRoadEvaluation evaluateAgainstRecording(const CommonRoadScenario& scenario, const PlannedScene& result,
                                              const EvaluationOptions& options) {
  CommonRoadEvaluation ev;
  ev.horizons = options.horizons;
  if (options.t0 && result.t0 && *options.t0 != *result.t0)
    throw InputError(result.source, 0, "--t0",
                     "step " + std::to_string(*options.t0) + " disagrees with the result's commonroad.t0 = " +
                         std::to_string(*result.t0) + " (the step its scene was imported at)");
  if (options.t0) {
    ev.t0 = *options.t0, ev.t0_from = "flag";
  } else if (result.t0) {
    ev.t0 = *result.t0, ev.t0_from = "result";
  } else {
    ev.t0 = 0, ev.t0_from = "default";
  }
  if (!result.benchmark_id.empty() && !scenario.benchmark_id.empty() && result.benchmark_id != scenario.benchmark_id)
    ev.warnings.push_back("the result was planned on scene " + result.benchmark_id + ", not on " +
                          scenario.benchmark_id);
  const double dt = result.dt, dt_rec = scenario.dt;
  const Road road(scenario);

  std::vector<Participant> agents;
  std::set<int> agent_ids;
  for (const PlannedAgent& a : result.agents) {
    Participant part;
    part.name = a.name;
    for (std::size_t k = 0; k < a.position.size(); ++k) part.planned.push_back({a.position[k], a.heading[k]});
    for (const Eigen::Vector2d& p : a.position) {
      ++ev.planned_knots;
      ev.planned_off_road += !road.contains(p);
    }
    std::string prefix;
    const std::optional<int> id = idInName(a.name, &prefix);
    const CommonRoadDynamicObstacle* o = id ? scenario.dynamicObstacle(*id) : nullptr;
    const CommonRoadState* start = o ? o->stateAt(ev.t0) : nullptr;
    if (!id) {
      ev.not_compared.push_back({a.name, "no CommonRoad id at the end of its name (<type>_<id>)"});
    } else if (!o) {
      ev.not_compared.push_back({a.name, "the scenario has no dynamic obstacle " + std::to_string(*id)});
    } else if (!start) {
      ev.not_compared.push_back({a.name, "obstacle " + std::to_string(*id) + " is recorded at steps " +
                                             std::to_string(o->initial_state.time_step) + ".." +
                                             std::to_string(o->lastTimeStep()) + ", not at t0 = " +
                                             std::to_string(ev.t0)});
    }
    if (o) {
      agent_ids.insert(o->id);
      part.recording = o;
      if (prefix != o->type)
        ev.warnings.push_back("agent '" + a.name + "': obstacle " + std::to_string(o->id) + " is a " + o->type +
                              ", not a " + prefix);
    }
    // Its size: the result's commonroad block, else the recorded shape.
    if (const auto it = result.sizes.find(a.name); it != result.sizes.end()) {
      part.footprint.length = it->second.x();
      part.footprint.width = it->second.y();
    } else if (const auto f = o ? footprintOf(o->shape) : std::nullopt) {
      part.footprint = *f;
    } else {
      ev.unsized.push_back(a.name);
      part.footprint.length = 0;  // marks "no size"
    }
    agents.push_back(part);
    if (!start) continue;

    // Displacement errors of the plan and of constant velocity from t0.
    AgentEvaluation e;
    e.name = a.name;
    e.type = o->type;
    e.obstacle_id = o->id;
    double v0 = start->velocity.value_or(0.0);
    Eigen::Vector2d velocity = v0 * Eigen::Vector2d(std::cos(start->orientation), std::sin(start->orientation));
    if (!start->velocity)
      if (const CommonRoadState* next = o->stateAt(ev.t0 + 1)) velocity = (next->position - start->position) / dt_rec;
    std::vector<double> times, plan_error, cv_error;
    int recorded_off = 0, recorded_seen = 1;
    recorded_off += !road.contains(start->position);
    for (std::size_t k = 1; k < a.position.size(); ++k) {
      const double t = k * dt;
      const std::optional<Pose> rec = recordedAt(*o, ev.t0, t, dt_rec);
      if (!rec) break;
      times.push_back(t);
      plan_error.push_back((a.position[k] - rec->position).norm());
      cv_error.push_back((start->position + velocity * t - rec->position).norm());
      ++recorded_seen;
      recorded_off += !road.contains(rec->position);
    }
    e.knots = static_cast<int>(times.size());
    e.compared_s = times.empty() ? 0.0 : times.back();
    e.plan = displacementErrors(times, plan_error, ev.horizons);
    e.constant_velocity = displacementErrors(times, cv_error, ev.horizons);
    int planned_off = 0;
    for (const Eigen::Vector2d& p : a.position) planned_off += !road.contains(p);
    e.off_road_fraction = static_cast<double>(planned_off) / a.position.size();
    e.recorded_off_road_fraction = static_cast<double>(recorded_off) / recorded_seen;
    ev.recorded_knots += recorded_seen;
    ev.recorded_off_road += recorded_off;
    ev.agents.push_back(e);
  }
  std::vector<const DisplacementErrors*> plans, cvs;
  for (const AgentEvaluation& e : ev.agents) plans.push_back(&e.plan), cvs.push_back(&e.constant_velocity);
  ev.mean_plan = meanOf(plans, ev.horizons.size());
  ev.mean_constant_velocity = meanOf(cvs, ev.horizons.size());

  // Recorded obstacles that are no agent: fixed or moving along their recording.
  std::vector<Participant> others;
  for (const CommonRoadDynamicObstacle& o : scenario.dynamic_obstacles) {
    if (agent_ids.count(o.id)) continue;
    if (const auto f = footprintOf(o.shape)) others.push_back({"obstacle " + std::to_string(o.id), *f, {}, &o, nullptr});
  }
  for (const CommonRoadStaticObstacle& o : scenario.static_obstacles)
    if (const auto f = footprintOf(o.shape)) others.push_back({"obstacle " + std::to_string(o.id), *f, {}, nullptr, &o});

  auto sized = [](const Participant& p) { return p.footprint.circle || p.footprint.length > 0; };
  auto record = [](std::vector<Overlap>& list, const std::string& a, const std::string& b, int k, bool recorded) {
    for (Overlap& o : list)
      if (o.a == a && o.b == b) {
        ++o.knots;
        o.recorded_too = o.recorded_too && recorded;
        return;
      }
    list.push_back({a, b, k, 1, recorded});
  };
  for (std::size_t i = 0; i < agents.size(); ++i) {
    const Participant& a = agents[i];
    if (!sized(a)) continue;
    for (std::size_t k = 0; k < a.planned.size(); ++k) {
      const double t = k * dt;
      const std::optional<Pose> a_rec = recordedPose(a, ev.t0, t, dt_rec);
      for (std::size_t j = i + 1; j < agents.size(); ++j) {
        const Participant& b = agents[j];
        if (!sized(b) || k >= b.planned.size()) continue;
        const std::optional<Pose> b_rec = recordedPose(b, ev.t0, t, dt_rec);
        const bool recorded = a_rec && b_rec && footprintsOverlap(a.footprint, *a_rec, b.footprint, *b_rec);
        if (footprintsOverlap(a.footprint, a.planned[k], b.footprint, b.planned[k]))
          record(ev.planned_overlaps, a.name, b.name, static_cast<int>(k), recorded);
        if (recorded) record(ev.recorded_overlaps, a.name, b.name, static_cast<int>(k), true);
      }
      for (const Participant& b : others) {
        const std::optional<Pose> b_rec = recordedPose(b, ev.t0, t, dt_rec);
        if (!b_rec) continue;
        const bool recorded = a_rec && footprintsOverlap(a.footprint, *a_rec, b.footprint, *b_rec);
        if (footprintsOverlap(a.footprint, a.planned[k], b.footprint, *b_rec))
          record(ev.planned_overlaps, a.name, b.name, static_cast<int>(k), recorded);
      }
    }
  }
  return ev;
}

}  // namespace pilqr
