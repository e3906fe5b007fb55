// SPDX-License-Identifier: BSD-3-Clause
#include "pilqr/io/commonroad_import.hpp"

#include "commonroad_edge_window.hpp"
#include "commonroad_ego_start.hpp"
#include "commonroad_lane_choice.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <iomanip>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

#include "pilqr/io/input_error.hpp"
#include "pilqr/io/scenario_loader.hpp"
#include "pilqr/shapes/polygon.hpp"

namespace pilqr {
namespace {

// The weights of the imported game (docs/commonroad.md, "pilqr import commonroad", "The lane term's values" and
// "Lane changes, detours and the ego's start").
constexpr double kEffortOmega = 2.0, kEffortAccel = 0.5;
constexpr double kRoadWeight = 50.0, kRoadMargin = 0.1;
constexpr double kLimitWeight = 10.0, kLongitudinalMax = 4.0, kLateralMax = 4.0;
constexpr double kProximityWeight = 20.0, kClearance = 0.3;
constexpr double kObstacleWeight = 1000.0;  // a road user that does not yield: touching it costs more than braking
// A standing obstacle (a parked car) weighs less: a push as strong as the road users' off its rear corner, in the
// first iterate, decides on which side a car passes it, whatever lane its route chose.
constexpr double kStandingObstacleWeight = 100.0;
constexpr double kEgoLength = 4.508, kEgoWidth = 1.61;  // CommonRoad's vehicle type 2 (BMW 320i)
constexpr double kSamePoint = 1e-3;
constexpr double kEdgeSlack = 10.0;  // m of road edge kept beyond a vehicle's reach, behind and ahead
constexpr double kHeadwayS = 2.0;    // s: the gap a driver keeps to the car ahead (the two-second rule)

std::string num(double v) {
  std::ostringstream o;
  o << std::setprecision(10) << (std::abs(v) < 1e-12 ? 0.0 : v);
  return o.str();
}

std::string points(const std::vector<Eigen::Vector2d>& p) {
  std::string s = "[";
  for (std::size_t i = 0; i < p.size(); ++i) s += (i ? ", [" : "[") + num(p[i].x()) + ", " + num(p[i].y()) + "]";
  return s + "]";
}

std::string numbers(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v[i]);
  return s + "]";
}

// Drops repeated points and spikes (a turn of more than 170 degrees), which real maps have and a polyline refuses.
std::vector<Eigen::Vector2d> cleanPolyline(std::vector<Eigen::Vector2d> p) {
  for (bool changed = true; changed;) {
    changed = false;
    std::vector<Eigen::Vector2d> out;
    for (const auto& q : p) {
      if (!out.empty() && (out.back() - q).norm() < kSamePoint) {
        changed = true;
        continue;
      }
      if (out.size() >= 2) {
        const Eigen::Vector2d a = out[out.size() - 1] - out[out.size() - 2], b = q - out.back();
        if (a.normalized().dot(b.normalized()) < std::cos(170.0 * std::numbers::pi / 180.0)) {
          out.pop_back();
          changed = true;
          if (!out.empty() && (out.back() - q).norm() < kSamePoint) continue;
        }
      }
      out.push_back(q);
    }
    p = std::move(out);
  }
  return p;
}

struct Lane {
  const CommonRoadLanelet* lanelet;
  std::vector<Eigen::Vector2d> centre, left, right, outline;
  double length = 0.0;
};

double headingAtClosest(const std::vector<Eigen::Vector2d>& line, const Eigen::Vector2d& p, double* along = nullptr) {
  double best = INFINITY, heading = 0.0, s = 0.0, best_s = 0.0;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const Eigen::Vector2d d = line[i + 1] - line[i];
    const double L = d.norm();
    const double t = std::clamp((p - line[i]).dot(d) / (L * L), 0.0, 1.0);
    const double dist = (line[i] + t * d - p).norm();
    if (dist < best) best = dist, heading = std::atan2(d.y(), d.x()), best_s = s + t * L;
    s += L;
  }
  if (along) *along = best_s;
  return heading;
}

// The signed offset of p from a polyline (left of it positive), at its closest segment.
double lateralFrom(const std::vector<Eigen::Vector2d>& line, const Eigen::Vector2d& p) {
  double best = INFINITY, lateral = 0.0;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const Eigen::Vector2d d = line[i + 1] - line[i];
    const double t = std::clamp((p - line[i]).dot(d) / d.squaredNorm(), 0.0, 1.0);
    const double dist = (line[i] + t * d - p).norm();
    if (dist < best) best = dist, lateral = (d.x() * (p - line[i]).y() - d.y() * (p - line[i]).x()) / d.norm();
  }
  return lateral;
}

double recordedSpeed(const CommonRoadDynamicObstacle& o, const CommonRoadState& st, double dt) {
  if (st.velocity) return std::max(0.0, *st.velocity);
  if (const CommonRoadState* next = o.stateAt(st.time_step + 1)) return (next->position - st.position).norm() / dt;
  return 0.0;
}

void rectangleOf(const CommonRoadDynamicObstacle& o, double& length, double& width) {
  for (const CommonRoadShape& sh : o.shape) {
    if (sh.kind == CommonRoadShape::Kind::kRectangle && sh.length > 0 && sh.width > 0) {
      length = sh.length, width = sh.width;
      return;
    }
    if (sh.kind == CommonRoadShape::Kind::kCircle && sh.radius > 0) {
      length = width = 2.0 * sh.radius;
      return;
    }
  }
}

double angleBetween(double a, double b) { return std::abs(std::remainder(a - b, 2.0 * std::numbers::pi)); }

class Importer {
 public:
  Importer(const CommonRoadScenario& s, const CommonRoadImportOptions& o) : s_(s), o_(o) {
    for (const auto& l : s.lanelets) {
      Lane lane{&l, cleanPolyline(l.centerLine()), cleanPolyline(l.left.points), cleanPolyline(l.right.points),
                l.outline()};
      if (lane.centre.size() < 2 || lane.left.size() < 2 || lane.right.size() < 2) {
        warnings_.push_back("lanelet " + std::to_string(l.id) + " has fewer than 2 distinct points: left out");
        continue;
      }
      for (std::size_t i = 0; i + 1 < lane.centre.size(); ++i) lane.length += (lane.centre[i + 1] - lane.centre[i]).norm();
      index_[l.id] = lanes_.size();
      lanes_.push_back(std::move(lane));
    }
  }

  // The lanelet a pose is in (best aligned of those containing it; else the nearest within 2 m), or -1.
  int laneOf(const Eigen::Vector2d& p, double heading) const {
    int best = -1;
    double best_score = INFINITY;
    for (std::size_t i = 0; i < lanes_.size(); ++i) {
      const Lane& l = lanes_[i];
      const double off = insideRing(l.outline, p) ? 0.0 : distanceToRing(l.outline, p);
      if (off > 2.0) continue;
      const double misalignment = angleBetween(heading, headingAtClosest(l.centre, p));
      if (misalignment > std::numbers::pi / 2) continue;
      const double score = 10.0 * off + misalignment;
      if (score < best_score) best_score = score, best = static_cast<int>(i);
    }
    return best;
  }

  // From lane `start`, along the straightest successors until `distance` m past the point at arc length `s0`.
  std::vector<int> successorRoute(int start, double s0, double distance, std::vector<int> route = {}) const {
    if (route.empty()) route.push_back(start);
    double remaining = distance - (lanes_[start].length - s0);
    int current = route.back();
    std::set<int> seen(route.begin(), route.end());
    while (remaining > 0.0) {
      const Lane& l = lanes_[current];
      const double end_heading = std::atan2(l.centre.back().y() - l.centre[l.centre.size() - 2].y(),
                                            l.centre.back().x() - l.centre[l.centre.size() - 2].x());
      int next = -1;
      double best = INFINITY;
      for (int id : l.lanelet->successors) {
        const auto it = index_.find(id);
        if (it == index_.end() || seen.count(static_cast<int>(it->second))) continue;
        const Lane& c = lanes_[it->second];
        const double turn = angleBetween(end_heading, std::atan2(c.centre[1].y() - c.centre[0].y(),
                                                                  c.centre[1].x() - c.centre[0].x()));
        if (turn < best) best = turn, next = static_cast<int>(it->second);
      }
      if (next < 0) break;
      route.push_back(next);
      seen.insert(next);
      remaining -= lanes_[next].length;
      current = next;
    }
    return route;
  }

  // Shortest path over successors from `start` to any of `goals` (lane indices), or empty.
  std::vector<int> pathTo(int start, const std::set<int>& goals) const {
    std::map<int, int> parent{{start, -1}};
    std::deque<int> queue{start};
    while (!queue.empty()) {
      const int c = queue.front();
      queue.pop_front();
      if (goals.count(c)) {
        std::vector<int> path;
        for (int at = c; at >= 0; at = parent[at]) path.push_back(at);
        std::reverse(path.begin(), path.end());
        return path;
      }
      for (int id : lanes_[c].lanelet->successors) {
        const auto it = index_.find(id);
        if (it == index_.end() || parent.count(static_cast<int>(it->second))) continue;
        parent[static_cast<int>(it->second)] = c;
        queue.push_back(static_cast<int>(it->second));
      }
    }
    return {};
  }

  CommonRoadImport run();

 private:
  struct Vehicle {
    std::string name;
    Eigen::Vector4d x0;
    double length = 4.5, width = 1.8;
    std::vector<int> route;  // lane indices
    double reach = 0.0;      // m along the route it may drive within the horizon (with room to spare)
    bool on_lane = false;
    std::vector<Eigen::Vector3d> recorded;  // poses at the knots (others recorded)
    int obstacle_id = -1;                   // the CommonRoad obstacle it stands for; -1: the ego
    std::string type;
    bool standing = false;                  // a static obstacle
    commonroad_import::LaneIntent intent = commonroad_import::LaneIntent::kKeep;  // its route's first lane
  };
  void chooseLane(Vehicle& v, const CommonRoadDynamicObstacle& o) const;
  struct Leader {
    std::string name;
    double gap = 0.0, ahead_at_t0 = 0.0;  // m along the centre line ahead of v's start at `step` and at t0
    double speed = 0.0, length = 0.0;     // at t0
  };
  std::optional<Leader> leaderOf(const Vehicle& v, const std::vector<Eigen::Vector2d>& centre, int step) const;
  int sameDirectionNeighbour(int lane, bool left) const;
  bool blockedAhead(int lane, const Vehicle& v) const;
  bool inAFork(int lane, const Eigen::Vector2d& p, double heading) const;

  // The YAML anchor of an agent's road edge ("left" or "right"), unique per agent.
  static std::string edgeAnchor(const Vehicle& v, const char* side) {
    return std::string("road_") + side + "_" + (v.obstacle_id < 0 ? std::string("ego") : std::to_string(v.obstacle_id));
  }
  void writeMap(std::ostringstream& y) const;
  void writeOrigin(std::ostringstream& y, const CommonRoadPlanningProblem* problem,
                   const std::vector<const Vehicle*>& agents) const;
  std::string roadConstraints(const std::string& scenario, const std::vector<const Vehicle*>& agents);
  std::pair<std::vector<Eigen::Vector2d>, std::vector<Eigen::Vector2d>> drivableEdges(const Vehicle& v) const;
  void writeAgent(std::ostringstream& y, const Vehicle& v, const std::vector<const Vehicle*>& obstacles) const;
  Vehicle vehicleFrom(const std::string& name, const CommonRoadState& state, double velocity, double length,
                      double width, double route_distance) const;

  const CommonRoadScenario& s_;
  const CommonRoadImportOptions& o_;
  std::vector<Lane> lanes_;
  std::map<int, std::size_t> index_;
  std::vector<std::string> warnings_;
  int horizon_ = 0;
};

Importer::Vehicle Importer::vehicleFrom(const std::string& name, const CommonRoadState& state, double velocity,
                                        double length, double width, double route_distance) const {
  Vehicle v;
  v.name = name;
  v.x0 << state.position.x(), state.position.y(), state.orientation, velocity;
  v.length = length;
  v.width = width;
  v.reach = route_distance;
  const int lane = laneOf(state.position, state.orientation);
  if (lane >= 0) {
    double s0 = 0.0;
    headingAtClosest(lanes_[lane].centre, state.position, &s0);
    v.route = successorRoute(lane, s0, route_distance);
    v.on_lane = true;
  }
  return v;
}

// The recorded road user closest ahead of v in v's route's lanes at `step` and still in them at t0 (one that
// left them holds nobody back), driving along them where it is.
std::optional<Importer::Leader> Importer::leaderOf(const Vehicle& v, const std::vector<Eigen::Vector2d>& centre,
                                                  int step) const {
  double own = 0.0;
  headingAtClosest(centre, v.x0.head<2>(), &own);
  const auto inRoute = [&](const Eigen::Vector2d& p) {
    return std::any_of(v.route.begin(), v.route.end(), [&](int lane) { return insideRing(lanes_[lane].outline, p); });
  };
  std::optional<Leader> best;
  double best_s = INFINITY;
  for (const auto& o : s_.dynamic_obstacles) {
    const CommonRoadState *then = o.stateAt(step), *now = o.stateAt(o_.t0);
    if (!then || !now || !inRoute(then->position) || !inRoute(now->position)) continue;
    double s_then = 0.0, s_now = 0.0;
    const double lane_heading = headingAtClosest(centre, then->position, &s_then);
    if (angleBetween(then->orientation, lane_heading) > std::numbers::pi / 4 || s_then <= own || s_then >= best_s)
      continue;
    headingAtClosest(centre, now->position, &s_now);
    best_s = s_then;
    double length = 4.5, width = 1.8;
    rectangleOf(o, length, width);
    best = Leader{o.type + "_" + std::to_string(o.id), s_then - own, s_now - own, recordedSpeed(o, *now, s_.dt),
                  length};
  }
  return best;
}

int Importer::sameDirectionNeighbour(int lane, bool left) const {
  const auto& adjacent = left ? lanes_[lane].lanelet->adjacent_left : lanes_[lane].lanelet->adjacent_right;
  if (!adjacent || !adjacent->same_direction) return -1;
  const auto it = index_.find(adjacent->id);
  return it == index_.end() ? -1 : static_cast<int>(it->second);
}

// A static obstacle (a parked car) ahead of v within its reach along the route from `lane` (its successors too:
// a lanelet may end just ahead of the car).
bool Importer::blockedAhead(int lane, const Vehicle& v) const {
  double s0 = 0.0;
  headingAtClosest(lanes_[lane].centre, v.x0.head<2>(), &s0);
  double start = -s0;  // arc length of the current lanelet's start, from v
  for (int at : successorRoute(lane, s0, v.reach)) {
    if (start >= v.reach) break;
    for (const auto& o : s_.static_obstacles) {
      const Eigen::Vector2d p = o.initial_state.position;
      if (!insideRing(lanes_[at].outline, p)) continue;
      double s = 0.0;
      headingAtClosest(lanes_[at].centre, p, &s);
      if (start + s > 0.0 && start + s < v.reach) return true;
    }
    start += lanes_[at].length;
  }
  return false;
}

// Another lanelet overlaps `lane` at p (p inside it, not on its edge: a successor or a neighbour only touches)
// and `heading` is as well aligned with it as with `lane` (kAlikeMisalignmentRad): a fork it has not taken yet.
bool Importer::inAFork(int lane, const Eigen::Vector2d& p, double heading) const {
  constexpr double kInside = 0.1;  // m inside the other lanelet's outline
  const double own = angleBetween(heading, headingAtClosest(lanes_[lane].centre, p));
  for (std::size_t i = 0; i < lanes_.size(); ++i) {
    if (static_cast<int>(i) == lane || !insideRing(lanes_[i].outline, p) || distanceToRing(lanes_[i].outline, p) < kInside)
      continue;
    const double other = angleBetween(heading, headingAtClosest(lanes_[i].centre, p));
    if (std::abs(other - own) < commonroad_import::kAlikeMisalignmentRad) return true;
  }
  return false;
}

// The lane a recorded road user drives in over the horizon (docs/commonroad.md, "Lane changes, detours and the
// ego's start"): its own, or the neighbour it is moving into or must move into.
void Importer::chooseLane(Vehicle& v, const CommonRoadDynamicObstacle& o) const {
  if (!v.on_lane) return;
  const int lane = v.route.front();
  const Lane& l = lanes_[lane];
  const Eigen::Vector2d p = v.x0.head<2>();
  commonroad_import::LateralState at;
  at.to_left = -lateralFrom(l.left, p);
  at.to_right = lateralFrom(l.right, p);
  at.lateral_speed = v.x0(3) * std::sin(v.x0(2) - headingAtClosest(l.centre, p));
  // What the positions did up to t0 is known at t0, and steadier than one recorded heading: the earliest state
  // within the window.
  const int window = std::max(1, static_cast<int>(std::lround(commonroad_import::kLateralSpeedWindowS / s_.dt)));
  for (int k = std::min(window, o_.t0); k >= 1; --k)
    if (const CommonRoadState* before = o.stateAt(o_.t0 - k)) {
      at.lateral_speed = commonroad_import::lateralSpeedObserved(lateralFrom(l.centre, before->position),
                                                                 lateralFrom(l.centre, p), k * s_.dt);
      at.observed = true;
      break;
    }
  const int left = sameDirectionNeighbour(lane, true), right = sameDirectionNeighbour(lane, false);
  using commonroad_import::LaneChange;
  LaneChange change = commonroad_import::laneChangeFrom(at, left >= 0, right >= 0);
  commonroad_import::LaneIntent intent = commonroad_import::LaneIntent::kChanging;
  if (change == LaneChange::kNone && blockedAhead(lane, v)) {
    change = commonroad_import::detourSide(at.lateral_speed, left >= 0 && !blockedAhead(left, v),
                                           right >= 0 && !blockedAhead(right, v));
    intent = commonroad_import::LaneIntent::kDetour;
  }
  if (change == LaneChange::kNone) {
    if (o_.undecided_follow_heading &&
        (commonroad_import::laneUndecided(at, left >= 0, right >= 0) || inAFork(lane, p, v.x0(2))))
      v.intent = commonroad_import::LaneIntent::kUndecided;
    return;
  }
  v.intent = intent;
  const int next = change == LaneChange::kLeft ? left : right;
  double s0 = 0.0;
  headingAtClosest(lanes_[next].centre, p, &s0);
  v.route = successorRoute(next, s0, v.reach);
}

void Importer::writeMap(std::ostringstream& y) const {
  y << "map:\n  lanes:\n";
  for (const Lane& l : lanes_) {
    y << "    - id: " << l.lanelet->id << "\n";
    y << "      centre: " << points(l.centre) << "\n";
    y << "      left: " << points(l.left) << "\n";
    y << "      right: " << points(l.right) << "\n";
    std::vector<std::string> succ;
    for (int id : l.lanelet->successors)
      if (index_.count(id)) succ.push_back(std::to_string(id));
    if (!succ.empty()) {
      y << "      successors: [";
      for (std::size_t i = 0; i < succ.size(); ++i) y << (i ? ", " : "") << succ[i];
      y << "]\n";
    }
    if (l.lanelet->adjacent_left && l.lanelet->adjacent_left->same_direction && index_.count(l.lanelet->adjacent_left->id))
      y << "      left_neighbour: " << l.lanelet->adjacent_left->id << "\n";
    if (l.lanelet->adjacent_right && l.lanelet->adjacent_right->same_direction &&
        index_.count(l.lanelet->adjacent_right->id))
      y << "      right_neighbour: " << l.lanelet->adjacent_right->id << "\n";
    if (l.lanelet->speed_limit && *l.lanelet->speed_limit > 0.0)
      y << "      speed_limit: " << num(*l.lanelet->speed_limit) << "\n";
  }
}

// YAML's double-quoted scalar: a file name may hold anything.
std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

// Where the scenario came from (docs/commonroad.md, "The scene's origin"): results carry it to the evaluation
// and the export.
void Importer::writeOrigin(std::ostringstream& y, const CommonRoadPlanningProblem* problem,
                           const std::vector<const Vehicle*>& agents) const {
  y << "commonroad:\n";
  if (!s_.benchmark_id.empty()) y << "  benchmark_id: " << quoted(s_.benchmark_id) << "\n";
  y << "  file: " << quoted(s_.source) << "\n";
  if (!s_.version.empty()) y << "  version: " << quoted(s_.version) << "\n";
  if (problem) y << "  planning_problem: " << problem->id << "\n";
  y << "  t0: " << o_.t0 << "\n  t0_s: " << num(o_.t0 * s_.dt) << "\n  dt: " << num(s_.dt) << "\n";
  y << "  others: " << (o_.others_recorded ? "recorded" : "interactive") << "\n";
  y << "  agents:\n";
  for (const Vehicle* v : agents) {
    y << "    " << v->name << ": {";
    if (v->obstacle_id >= 0)
      y << "obstacle_id: " << v->obstacle_id << ", type: " << quoted(v->type) << ", ";
    else if (problem)
      y << "planning_problem: " << problem->id << ", ";
    y << "length: " << num(v->length) << ", width: " << num(v->width) << "}\n";
  }
}

void Importer::writeAgent(std::ostringstream& y, const Vehicle& v, const std::vector<const Vehicle*>& obstacles) const {
  const double speed = v.x0(3);
  y << "  - name: " << v.name << "\n    dynamics: unicycle\n";
  y << "    x0: " << numbers({v.x0(0), v.x0(1), v.x0(2), v.x0(3)}) << "\n";
  y << "    goal: " << numbers({v.x0(0), v.x0(1), v.x0(2), speed}) << "\n";
  y << "    Q: [0, 0, 0, 0]\n    R: " << numbers({kEffortOmega, kEffortAccel}) << "\n";
  if (v.on_lane) {
    y << "    route: [";
    for (std::size_t i = 0; i < v.route.size(); ++i) y << (i ? ", " : "") << lanes_[v.route[i]].lanelet->id;
    y << "]\n";
  }
  y << "    costs:\n";
  if (v.on_lane) {
    std::vector<const std::vector<Eigen::Vector2d>*> centres;
    for (int lane : v.route) centres.push_back(&lanes_[lane].centre);
    const commonroad_import::LaneChoice lane =
        commonroad_import::laneChoiceFor(commonroad_import::routeCentre(centres), v.x0, v.intent);
    y << "      - {type: lane, nominal_speed: " << num(lane.nominal_speed) << ", offset: " << num(lane.offset)
      << ", weight_lateral: " << num(lane.weight_lateral) << ", weight_heading: " << num(lane.weight_heading)
      << ", weight_speed: " << num(lane.weight_speed) << "}\n";
    y << "      - {type: road, length: " << num(v.length) << ", width: " << num(v.width) << ", margin: "
      << num(kRoadMargin) << ", weight: " << num(kRoadWeight);
    // The drivable area's edges, as the hard constraint's: on its own lane's edges the term pushed a car that
    // straddles two lanes (in a lane change, a wide truck) into its lane, which the recordings do not do.
    const auto [left, right] = drivableEdges(v);
    y << ",\n         left: &" << edgeAnchor(v, "left") << " " << points(left) << ",\n         right: &"
      << edgeAnchor(v, "right") << " " << points(right) << "}\n";
  } else {
    // Off the map (a pedestrian on a pavement, a car in a car park): constant velocity as its reference.
    std::vector<std::vector<double>> states;
    for (int k = 0; k <= horizon_; ++k) {
      const double t = k * s_.dt;
      states.push_back({v.x0(0) + speed * t * std::cos(v.x0(2)), v.x0(1) + speed * t * std::sin(v.x0(2)), v.x0(2),
                        speed});
    }
    y << "      - type: reference\n        Q: [1, 1, 0, 1]\n        states: [";
    for (std::size_t k = 0; k < states.size(); ++k) y << (k ? ", " : "") << numbers(states[k]);
    y << "]\n";
  }
  y << "      - {type: acceleration_limits, longitudinal_max: " << num(kLongitudinalMax)
    << ", lateral_max: " << num(kLateralMax) << ", speed_min: 0, weight: " << num(kLimitWeight) << "}\n";
  for (const Vehicle* o : obstacles) {
    std::vector<Eigen::Vector2d> p;
    std::vector<double> h;
    for (const auto& pose : o->recorded) p.emplace_back(pose.x(), pose.y()), h.push_back(pose.z());
    y << "      # " << o->name << " as recorded\n"
      << "      - {type: moving_obstacle, positions: " << points(p) << ",\n         headings: " << numbers(h) << ",\n"
      << "         obstacle_length: " << num(o->length) << ", obstacle_width: " << num(o->width)
      << ", length: " << num(v.length) << ", width: " << num(v.width) << ", clearance: " << num(kClearance)
      << ", weight: " << num(o->standing ? kStandingObstacleWeight : kObstacleWeight) << "}\n";
  }
}

// The edges of the drivable area along a route: at each of its lanes, the left bound of its leftmost neighbour
// of the same direction and the right bound of its rightmost (a lane change stays on the road, the lane term
// keeps the lane), cut to the vertices around the part the vehicle can reach (commonroad_edge_window.hpp).
std::pair<std::vector<Eigen::Vector2d>, std::vector<Eigen::Vector2d>> Importer::drivableEdges(const Vehicle& v) const {
  const std::vector<int>& route = v.route;
  std::vector<Eigen::Vector2d> left, right;
  const auto outermost = [this](int lane, bool to_left) {
    std::set<int> seen{lane};
    for (;;) {
      const auto& adjacent = to_left ? lanes_[lane].lanelet->adjacent_left : lanes_[lane].lanelet->adjacent_right;
      if (!adjacent || !adjacent->same_direction) return lane;
      const auto it = index_.find(adjacent->id);
      if (it == index_.end() || !seen.insert(static_cast<int>(it->second)).second) return lane;
      lane = static_cast<int>(it->second);
    }
  };
  for (int lane : route) {
    const auto& l = lanes_[outermost(lane, true)].left;
    const auto& r = lanes_[outermost(lane, false)].right;
    left.insert(left.end(), l.begin(), l.end());
    right.insert(right.end(), r.begin(), r.end());
  }
  const Eigen::Vector2d start = v.x0.head<2>();
  const double behind = v.length + kEdgeSlack, ahead = v.reach + v.length + kEdgeSlack;
  return {commonroad_import::edgeWindow(cleanPolyline(left), start, behind, ahead),
          commonroad_import::edgeWindow(cleanPolyline(right), start, behind, ahead)};
}

// The hard road constraint of every agent on a lane, with the margin its recorded start allows (up to
// kRoadMargin): the rows hold from knot 1, so a start across its lane's edge (a truck wider than its lane, a car
// in the middle of a lane change) is left to the soft road term, with a warning.
std::string Importer::roadConstraints(const std::string& scenario, const std::vector<const Vehicle*>& agents) {
  std::vector<const Vehicle*> on_lane;
  for (const Vehicle* v : agents)
    if (v->on_lane) on_lane.push_back(v);
  if (on_lane.empty()) return "";
  // The edges are the soft road term's (YAML aliases of its anchors: the points once in the file, which the
  // loader then reads once; US-101's scenario is a quarter shorter).
  const auto entry = [](const Vehicle& v, double margin) {
    return "  - {type: road, agents: [" + v.name + "], length: " + num(v.length) + ", width: " + num(v.width) +
           ", margin: " + num(margin) + ", left: *" + edgeAnchor(v, "left") + ", right: *" + edgeAnchor(v, "right") +
           "}\n";
  };
  std::string trial = scenario + "constraints:\n";
  for (const Vehicle* v : on_lane) trial += entry(*v, 0.0);
  const Game game = loadScenarioString(trial, s_.source);
  std::string out;
  for (std::size_t i = 0; i < on_lane.size(); ++i) {
    const Constraint& road = *game.constraints[i];
    const Vector& x0 = game.agents[road.agents().front()].x0;
    double excess = -INFINITY;
    for (int j = 0; j < road.rowCount(); ++j) excess = std::max(excess, road.value(j, 0, x0, Vector()));
    if (excess > 0.0) {
      warnings_.push_back(on_lane[i]->name + " starts " + num(std::round(excess * 100.0) / 100.0) +
                          " m across its lane's edge: no road constraint for it (the soft road term only)");
      continue;
    }
    out += entry(*on_lane[i], std::min(kRoadMargin, -excess));
  }
  return out.empty() ? "" : "constraints:\n" + out;
}

CommonRoadImport Importer::run() {
  if (!(s_.dt > 0.0)) throw InputError(s_.source, 0, "commonRoad", "the scenario has no time step size");
  horizon_ = std::max(1, static_cast<int>(std::lround(o_.horizon_s / s_.dt)));
  const double horizon_s = horizon_ * s_.dt;

  // The ego.
  const CommonRoadPlanningProblem* problem = nullptr;
  if (o_.planning_problem) {
    for (const auto& p : s_.planning_problems)
      if (p.id == *o_.planning_problem) problem = &p;
    if (!problem) throw InputError(s_.source, 0, "--planning-problem", "no planning problem with id " + std::to_string(*o_.planning_problem));
  } else if (!s_.planning_problems.empty()) {
    problem = &s_.planning_problems.front();
  }
  std::vector<Vehicle> vehicles;
  std::optional<Eigen::Vector2d> ego_position;
  if (problem) {
    CommonRoadState st = problem->initial_state;
    double speed = std::max(0.0, st.velocity.value_or(0.0));
    Vehicle ego = vehicleFrom("ego", st, speed, kEgoLength, kEgoWidth, speed * horizon_s + 40.0);
    if (st.time_step < o_.t0) {
      // Moved on to t0 at its initial speed along its lane (commonroad_ego_start.hpp).
      double distance = speed * (o_.t0 - st.time_step) * s_.dt;
      std::string behind;
      Eigen::Vector3d pose(st.position.x(), st.position.y(), st.orientation);
      if (ego.on_lane) {
        std::vector<const std::vector<Eigen::Vector2d>*> centres;
        for (int lane : ego.route) centres.push_back(&lanes_[lane].centre);
        const std::vector<Eigen::Vector2d> centre = commonroad_import::routeCentre(centres);
        // Behind the road user ahead of it, it keeps at least the smaller of its initial gap and two seconds
        // at its speed, and starts at no more than that one's speed: the traffic is recorded and the ego is not,
        // so moved on at its own speed it can end up closing in on a car that braked meanwhile, and the coupling
        // then pushes the recorded car ahead of its recording.
        if (const auto leader = leaderOf(ego, centre, st.time_step)) {
          const double bumpers = 0.5 * (leader->length + kEgoLength);
          const double kept = std::max(0.0, std::min(leader->gap - bumpers, kHeadwayS * speed));
          const double room = leader->ahead_at_t0 - bumpers - kept;
          if (room < distance) {
            distance = std::max(0.0, room);
            speed = std::min(speed, leader->speed);
            behind = ", kept behind " + leader->name + " (its gap at step " + std::to_string(st.time_step) +
                     " or 2 s, the smaller) at " + num(std::round(speed * 100.0) / 100.0) + " m/s";
          }
        }
        pose = commonroad_import::alongCentre(centre, pose, distance);
      } else {
        pose.head<2>() += distance * Eigen::Vector2d(std::cos(pose.z()), std::sin(pose.z()));
      }
      warnings_.push_back("the planning problem starts at step " + std::to_string(st.time_step) + ", before t0 = " +
                          std::to_string(o_.t0) + ": the ego starts " + num(std::round(distance * 100.0) / 100.0) +
                          " m further along its lane, where its initial speed takes it by t0" + behind);
      st.position = pose.head<2>();
      st.orientation = pose.z();
      st.time_step = o_.t0;
      ego = vehicleFrom("ego", st, speed, kEgoLength, kEgoWidth, speed * horizon_s + 40.0);
    } else if (st.time_step > o_.t0) {
      warnings_.push_back("the planning problem starts at step " + std::to_string(st.time_step) + ", after t0 = " +
                          std::to_string(o_.t0) + ": the ego starts from its initial state");
    }
    // A route to the goal's lanelets where the successors reach one.
    std::set<int> goals;
    for (const auto& g : problem->goals) {
      for (int id : g.lanelets)
        if (index_.count(id)) goals.insert(static_cast<int>(index_.at(id)));
      for (const auto& r : g.regions) {
        Eigen::Vector2d c = r.center;
        if (r.kind == CommonRoadShape::Kind::kPolygon && !r.points.empty()) {
          c.setZero();
          for (const auto& p : r.points) c += p / static_cast<double>(r.points.size());
        }
        for (std::size_t i = 0; i < lanes_.size(); ++i)
          if (insideRing(lanes_[i].outline, c)) goals.insert(static_cast<int>(i));
      }
    }
    if (ego.on_lane && !goals.empty()) {
      const std::vector<int> path = pathTo(ego.route.front(), goals);
      if (!path.empty()) {
        double s0 = 0.0;
        headingAtClosest(lanes_[path.front()].centre, st.position, &s0);
        ego.route = successorRoute(path.front(), s0, speed * horizon_s + 40.0, path);
      } else {
        warnings_.push_back("no route along successors from the ego's lanelet to its goal: the ego follows its lane");
      }
    }
    if (!ego.on_lane) warnings_.push_back("the ego is on no lanelet: it has no lane and road terms");
    ego_position = st.position;
    vehicles.push_back(std::move(ego));
  }

  // The recorded road users at t0.
  std::vector<Vehicle> recorded;
  for (const auto& o : s_.dynamic_obstacles) {
    const CommonRoadState* st = o.stateAt(o_.t0);
    if (!st) continue;
    if (o_.radius && ego_position && (st->position - *ego_position).norm() > *o_.radius) continue;
    double length = 4.5, width = 1.8;
    rectangleOf(o, length, width);
    const double speed = recordedSpeed(o, *st, s_.dt);
    Vehicle v = vehicleFrom(o.type + "_" + std::to_string(o.id), *st, speed, length, width, speed * horizon_s + 30.0);
    v.obstacle_id = o.id;
    v.type = o.type;
    chooseLane(v, o);
    if (o_.others_recorded) {
      const CommonRoadState* last = st;
      for (int k = 0; k <= horizon_; ++k) {
        if (const CommonRoadState* at = o.stateAt(o_.t0 + k)) last = at;
        v.recorded.emplace_back(last->position.x(), last->position.y(), last->orientation);
      }
    }
    recorded.push_back(std::move(v));
  }
  if (vehicles.empty() && (recorded.empty() || o_.others_recorded))
    throw InputError(s_.source, 0, "", "nothing to plan: " +
                     (o_.others_recorded ? std::string("--others recorded needs a planning problem (the ego)")
                                         : "no dynamic obstacle is recorded at step " + std::to_string(o_.t0)));

  CommonRoadImport out;
  std::ostringstream y;
  y << "# Imported from " << s_.source << " (CommonRoad " << s_.version << ") by pilqr import commonroad\n";
  y << "# at step t0 = " << o_.t0 << " for " << num(horizon_s) << " s; others "
    << (o_.others_recorded ? "recorded" : "interactive") << "\n";
  y << "name: " << (s_.benchmark_id.empty() ? std::string("commonroad") : s_.benchmark_id) << "\n";
  y << "dt: " << num(s_.dt) << "\nhorizon: " << horizon_ << "\n";
  y << "solver:\n  max_iterations: 300\n";
  std::vector<const Vehicle*> agents, obstacles;
  for (const auto& v : vehicles) agents.push_back(&v);
  for (const auto& v : recorded) (o_.others_recorded ? obstacles : agents).push_back(&v);
  writeOrigin(y, problem, agents);
  writeMap(y);
  y << "agents:\n";
  // Static obstacles (a parked car) near an agent's reach in the horizon: moving_obstacle terms that stand still.
  std::vector<Vehicle> statics;
  for (const auto& o : s_.static_obstacles) {
    Vehicle v;
    v.name = o.type + "_" + std::to_string(o.id);
    for (const CommonRoadShape& sh : o.shape)
      if (sh.kind == CommonRoadShape::Kind::kRectangle && sh.length > 0 && sh.width > 0) {
        v.length = sh.length, v.width = sh.width;
        break;
      }
    v.x0 << o.initial_state.position.x(), o.initial_state.position.y(), o.initial_state.orientation, 0.0;
    v.recorded.emplace_back(v.x0(0), v.x0(1), v.x0(2));
    v.standing = true;
    statics.push_back(std::move(v));
  }
  for (const Vehicle* v : agents) {
    std::vector<const Vehicle*> near = v->name == "ego" ? obstacles : std::vector<const Vehicle*>{};
    for (const Vehicle& st : statics)
      if ((st.x0.head<2>() - v->x0.head<2>()).norm() < v->x0(3) * horizon_s + 20.0 + st.length) near.push_back(&st);
    writeAgent(y, *v, near);
  }
  out.agents = static_cast<int>(agents.size());
  out.recorded_obstacles = static_cast<int>(obstacles.size());
  // Couplings: only the pairs that can come within reach during the horizon.
  std::ostringstream c;
  for (std::size_t i = 0; i < agents.size(); ++i)
    for (std::size_t j = i + 1; j < agents.size(); ++j) {
      const Vehicle &a = *agents[i], &b = *agents[j];
      const double reach = 0.5 * (a.length + b.length) + kClearance + 0.5 * (a.width + b.width);
      const double gap = (a.x0.head<2>() - b.x0.head<2>()).norm();
      if (gap > reach + (a.x0(3) + b.x0(3) + 2.0 * kLongitudinalMax * horizon_s) * horizon_s) continue;
      c << "  - {type: footprint_proximity, agents: [" << a.name << ", " << b.name << "], length: "
        << numbers({a.length, b.length}) << ", width: " << numbers({a.width, b.width}) << ", d_prox: "
        << num(kClearance) << ", weight: " << num(kProximityWeight) << "}\n";
      ++out.couplings;
    }
  if (out.couplings > 0) y << "couplings:\n" << c.str();
  y << roadConstraints(y.str(), agents);
  out.yaml = y.str();
  out.warnings = warnings_;
  return out;
}

}  // namespace

CommonRoadImport importCommonRoad(const CommonRoadScenario& scenario, const CommonRoadImportOptions& options) {
  if (!(options.horizon_s > 0.0)) throw InputError(scenario.source, 0, "--horizon-s", "must be positive");
  Importer importer(scenario, options);
  return importer.run();
}

}  // namespace pilqr
