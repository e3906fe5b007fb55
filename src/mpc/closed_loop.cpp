#include "pilqr/mpc/closed_loop.hpp"

#include <cmath>
#include <memory>
#include <random>
#include <stdexcept>

#include "pilqr/objective.hpp"
#include "pilqr/solvers/ilqgames.hpp"
#include "pilqr/solvers/ilqr.hpp"

namespace pilqr {
namespace {

// The solver behind each replan: Potential iLQR for a potential game,
// open-loop iLQGames otherwise; both keep their workspace across replans.
class Planner {
 public:
  Planner(const Game& game, int horizon, const SolverOptions& options) : game_(game) {
    game_.horizon = horizon;
    if (checkPotential(game_).is_potential) {
      potential_ = std::make_unique<PotentialIlqr>(game_, options);
    } else {
      game_solver_ = std::make_unique<IlqGamesSolver>(game_, Equilibrium::kOpenLoop, options);
    }
  }
  const SolveResult& plan(const Vector& x0, const std::vector<Vector>& warm) {
    if (potential_) {
      potential_->setInitialState(x0);
      return potential_->solve(warm);
    }
    game_solver_->setInitialState(x0);
    return game_solver_->solve(warm);
  }

 private:
  Game game_;
  std::unique_ptr<PotentialIlqr> potential_;
  std::unique_ptr<IlqGamesSolver> game_solver_;
};

bool allFinite(const std::vector<Vector>& v) {
  for (const auto& x : v)
    if (!x.allFinite()) return false;
  return true;
}

double positionError(const Game& game, int i, const Vector& x) {
  const auto& a = game.agents[i];
  const int o = game.stateOffset(i), dim = a.dynamics->positionDim();
  return (x.segment(o, dim) - a.tracking.goal.head(dim)).norm();
}

}  // namespace

MpcRun runClosedLoop(const Game& game, const MpcOptions& options,
                     const std::function<void(const Waypoint&)>& on_waypoint,
                     const std::function<void(double, double)>& progress) {
  if (options.plan_horizon <= 0) throw std::invalid_argument("plan horizon must be positive");
  const double rate = options.rate.value_or(1.0 / game.dt);
  if (!(rate > 0.0) || !std::isfinite(rate)) throw std::invalid_argument("rate must be positive");
  const double duration = options.duration > 0.0 ? options.duration : 3.0 * game.horizon * game.dt;

  MpcRun run;
  run.dt = game.dt;
  run.plant_dt = 1.0 / rate;
  run.plan_horizon = options.plan_horizon;
  const int H = options.plan_horizon, m = game.controlDim();
  // Plan steps the plant advances per replan (0 when replanning faster than dt).
  const int shift = static_cast<int>(std::floor(run.plant_dt / game.dt + 1e-9));

  Planner planner(game, H, options.solver);
  Game plant_game = game;
  plant_game.dt = run.plant_dt * options.plant_time_scale;
  JointDynamics plant(plant_game);
  std::mt19937 rng(options.seed);
  std::normal_distribution<double> noise(0.0, options.noise > 0.0 ? options.noise : 1.0);

  Vector x = game.jointInitialState();
  run.states.push_back(x);
  std::vector<Vector> warm(H, Vector::Zero(m)), previous(H, Vector::Zero(m));
  std::vector<Vector> previous_states(H + 1, x);
  const int max_steps = static_cast<int>(std::ceil(duration / run.plant_dt - 1e-9));
  Vector next(game.stateDim());

  for (int step = 0; step < max_steps; ++step) {
    bool arrived = true;
    for (int i = 0; i < game.agentCount(); ++i) arrived = arrived && positionError(game, i, x) <= options.goal_tolerance;
    if (arrived) break;

    const double t = step * run.plant_dt;
    if (!options.warm_start)
      for (auto& u : warm) u.setZero();
    const SolveResult& result = planner.plan(x, warm);
    run.solve_times_ms.push_back(result.solve_time_ms);
    run.iterations.push_back(result.iterations);
    if (!result.converged()) ++run.failed_steps;
    // A usable plan: finite, and the solver's best iterate (converged or
    // stopped at the iteration cap). Otherwise the shifted previous plan.
    const bool usable = (result.converged() || result.status == SolverStatus::kMaxIterations) &&
                        allFinite(result.trajectory.u) && allFinite(result.trajectory.x);
    if (usable) {
      previous = result.trajectory.u;
      previous_states = result.trajectory.x;
    }
    if (options.record_plans) {
      MpcPlan plan;
      plan.step = step;
      plan.time = t;
      plan.status = result.status;
      plan.iterations = result.iterations;
      plan.solve_time_ms = result.solve_time_ms;
      plan.states = previous_states;
      run.plans.push_back(std::move(plan));
    }
    if (on_waypoint) {
      const Vector& target = previous_states[std::min(1, H)];
      for (int i = 0; i < game.agentCount(); ++i) {
        const auto& model = *game.agents[i].dynamics;
        const int o = game.stateOffset(i);
        const auto xi = target.segment(o, model.stateDim());
        on_waypoint({t, i, xi(0), xi(1), model.positionDim() == 3 ? xi(2) : 0.0, model.yaw(xi)});
      }
    }

    const Vector u = previous[0];
    plant.step(x, u, next);
    if (options.noise > 0.0)
      for (int a = 0; a < next.size(); ++a) next(a) += noise(rng);
    x = next;
    run.controls.push_back(u);
    run.states.push_back(x);
    ++run.steps;

    // Warm start: the plan shifted by the time the plant advanced; its last
    // control repeats. A kept plan is shifted too, so commands stay in time.
    for (int k = 0; k < H; ++k) warm[k] = previous[std::min(k + shift, H - 1)];
    for (int k = 0; k <= H; ++k) previous_states[k] = previous_states[std::min(k + shift, H)];
    previous = warm;
    if (progress) progress(t + run.plant_dt, duration);
  }

  run.min_distance = minPairDistance(game, run.states);
  // minPairDistance skips the last state; include it for the executed run.
  for (const auto& c : game.couplings)
    run.min_distance = std::min(run.min_distance, couplingDistance(game, c, run.states.back()));
  for (int i = 0; i < game.agentCount(); ++i)
    run.reached_goal.push_back(positionError(game, i, run.states.back()) <= options.goal_tolerance);
  return run;
}

}  // namespace pilqr
