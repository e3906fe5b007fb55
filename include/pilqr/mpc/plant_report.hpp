// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// What the executed (plant) motion did, measured against the scenario:
// collisions, penetrations of obstacles and half-planes, every hard
// constraint and bound, distances swept between knots (the closest approach
// of the straight line between two consecutive states, not only the knots),
// peak accelerations (the whole, and along and across the heading). `pilqr mpc` and the Planner (over the states it is
// given) both keep one; an outside reader of the run's states finds the same.
//
// Streaming: observe() takes one executed state (and the control applied
// from the previous one) at a time; the constructor sizes everything, so
// observe() does not touch the heap.
#include <map>
#include <string>
#include <vector>

#include "pilqr/game/constraint_set.hpp"
#include "pilqr/game/game.hpp"

namespace pilqr {

struct PlantReportOptions {
  // A pair closer than this (m) collides; the pair's hard min_distance, where
  // the scenario has one, counts instead. 0: only pairs with a min_distance.
  double collision_distance = 0.0;
  // A hard constraint or bound violated by more than this (its own units) is a violation.
  double tolerance = 1e-3;
};

struct PlantViolation {
  std::string type;         // "u_bounds", "x_bounds", "min_distance", "obstacle", "halfplane"
  std::vector<int> agents;  // the agent, or the pair
  int step = 0;             // the interval [step - 1, step] (u_bounds: the control applied at step - 1)
  double violation = 0.0;
};

struct PlantReport {
  int steps = 0;                 // intervals observed
  int collisions = 0;            // (pair, interval) with a swept distance below its collision distance
  double min_swept_distance = 0.0;  // over every pair of agents, between knots; +inf with one agent
  double min_knot_distance = 0.0;   // the same at the knots only
  // Largest violation per type (0: none), over the swept intervals.
  std::map<std::string, double> max_violation;
  // Intervals violating each type by more than the tolerance (obstacle,
  // halfplane: penetrations).
  std::map<std::string, int> violations;
  PlantViolation worst;                  // the largest violation (type empty: none)
  std::vector<double> peak_acceleration;  // per agent, m/s^2, from the positions' second differences
  // Per agent, m/s^2: the largest |acceleration| along the heading (longitudinal) and across it (lateral), of the
  // model's own motion under the applied control at both ends of each interval: a unicycle's a and v omega, a
  // bicycle's a and v^2 tan(delta) / L, a double integrator's control split along and across its velocity.
  // Process noise moves the states but is not an acceleration the vehicle made, so unlike peak_acceleration these
  // do not grow with it. 0 before the first applied control.
  std::vector<double> peak_longitudinal_acceleration;
  std::vector<double> peak_lateral_acceleration;
  double tolerance = 1e-3;
  // A hard constraint or bound was violated by more than the tolerance, or a pair collided.
  bool violated() const;
};

class PlantMonitor {
 public:
  // `dt`: seconds between observed states.
  PlantMonitor(const Game& game, double dt, const PlantReportOptions& options = {});  // `game` must outlive it
  PlantMonitor(Game&&, double, const PlantReportOptions& = {}) = delete;
  // Forgets every observation.
  void reset();
  // The next executed state; `applied`: the joint control that led to it (ignored for the first state).
  void observe(const ConstVectorRef& state, const ConstVectorRef& applied);
  void observe(const ConstVectorRef& state) { observe(state, Vector()); }
  const PlantReport& report() const { return report_; }

 private:
  void note(const std::string& type, int agent_a, int agent_b, double violation);
  // The game's knot at the end of the interval being measured (for rows that
  // change along the horizon), within 1..horizon.
  int knot() const;
  void measureInterval(const ConstVectorRef& next, const ConstVectorRef& applied);
  // Largest value of row r on the segment from previous_ to next.
  double sweptRow(int r, const ConstVectorRef& next);
  // Agent i's planar acceleration along and across its heading at state x under control u: d/dt of the
  // position rate f_p(x, u) with u held, (df_p/dx) f(x, u).
  void noteHeadingAccelerations(int i, const ConstVectorRef& x, const ConstVectorRef& u);

  const Game* game_;
  double dt_;
  PlantReportOptions options_;
  ConstraintSet set_;
  std::vector<std::string> row_types_;  // per row of set_: its report key
  const std::string control_bounds_key_ = "u_bounds";
  std::vector<double> pair_collision_;  // i * N + j: the pair's collision distance (0: unchecked)
  int observed_ = 0;
  Vector previous_, before_previous_, scratch_;
  std::vector<Vector> rate_;        // per agent: f(x, u), nx
  std::vector<Matrix> rate_fx_, rate_fu_;  // per agent: df/dx (nx x nx), df/du (nx x nu)
  PlantReport report_;
};

}  // namespace pilqr
