# SPDX-License-Identifier: BSD-3-Clause
"""pilqr.sensitivity, pilqr.fit, the Planner's online estimation and the
dataset-fitting example (docs/inverse.md)."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

import pilqr
from pilqr_support import PYTHON_PATH, ROOT, cli_path, run_cli, scenario

UNSEEN = ROOT / "tests" / "data" / "intersection3_unseen.yaml"
PARAMS = ["agents[car2].goal[0,1]", "couplings[0].weight"]
# The unseen game's goals (positions, speeds) of every agent and its coupling weight differ from the scenario's.
UNSEEN_PARAMS = ["agents[car1].goal[0,1,3]", "agents[car2].goal[0,1,3]", "agents[car3].goal[0,1,3]",
                 "couplings[0].weight"]
UNSEEN_TRUTH = [0.8, 7.0, 0.5, -7.0, 0.6, 0.8, 6.0, 5.2, 0.3, 140.0]


def joint_states(result):
    return np.concatenate([a.states for a in result.agents], axis=1)


def changed(game, goal_x=0.0, weight=0.0):
    """The game with car2's goal x and every coupling weight moved, through the scenario dict (not parameter paths)."""
    doc = pilqr.game_to_dict(game)
    doc["agents"][1]["goal"][0] += goal_x
    for c in doc["couplings"]:
        c["weight"] += weight
    return pilqr.game_from_dict(doc)


def test_the_jacobian_matches_central_differences_of_re_solves():
    game = pilqr.load_scenario(scenario("intersection3"))
    s = pilqr.sensitivity(game, PARAMS, tolerance=1e-10)
    assert s.status == "ok" and s.usable and s.kind == "potential"
    assert s.labels == ["agents[car2].goal[0]", "agents[car2].goal[1]", "couplings[0].weight"]
    assert s.values.tolist() == [-8.0, 0.0, 100.0]
    dx, du = s.jacobian()
    assert dx.shape == (game.horizon + 1, game.state_dim, 3) and du.shape == (game.horizon, game.control_dim, 3)
    for column, (h_goal, h_weight) in ((0, (1e-4, 0.0)), (2, (0.0, 1e-3))):
        plus = pilqr.sensitivity(changed(game, h_goal, h_weight), PARAMS, tolerance=1e-10).joint_states
        minus = pilqr.sensitivity(changed(game, -h_goal, -h_weight), PARAMS, tolerance=1e-10).joint_states
        fd = (plus - minus) / (2.0 * (h_goal + h_weight))
        assert np.abs(fd).max() > 1e-3  # the parameter moves the equilibrium
        assert np.abs(dx[:, :, column] - fd).max() <= 1e-5 * np.abs(fd).max()


def test_the_adjoint_gradient_is_the_jacobian_contracted():
    game = pilqr.load_scenario(scenario("intersection3"))
    s = pilqr.sensitivity(game, PARAMS)
    rng = np.random.default_rng(3)
    wx = rng.normal(size=(game.horizon + 1, game.state_dim))
    wu = rng.normal(size=(game.horizon, game.control_dim))
    dx, du = s.jacobian()
    expected = np.einsum("kn,knp->p", wx, dx) + np.einsum("km,kmp->p", wu, du)
    np.testing.assert_allclose(s.loss_gradient(wx, wu), expected, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(s.loss_gradient(wx), np.einsum("kn,knp->p", wx, dx), rtol=1e-8, atol=1e-10)


def test_fit_recovers_an_unseen_game_from_arrays_and_from_a_result():
    game = pilqr.load_scenario(scenario("intersection3"))
    truth_result = pilqr.solve(pilqr.load_scenario(UNSEEN))
    params, truth = UNSEEN_PARAMS, UNSEEN_TRUTH
    r = pilqr.fit(game, truth_result, params)
    assert r.status == "converged", r.message
    np.testing.assert_allclose(r.theta, truth, atol=1e-3, rtol=1e-4)
    assert r.values["couplings[0].weight"] == pytest.approx(140.0, rel=0.01)
    assert r.rms < 1e-4 < r.rms_initial and r.solves >= 1
    assert r.standard_deviation.shape == (10,) and r.covariance.shape == (10, 10)
    # Every Jacobian from the equilibrium's sensitivity: no entry's column was taken by differences.
    assert list(r.differenced_per_entry) == [0] * 10 and r.differenced_columns == 0
    assert r.joint_states.shape == (game.horizon + 1, game.state_dim)
    fitted = pilqr.game_to_dict(r.game)
    assert fitted["agents"][1]["goal"][0] == pytest.approx(-7.0, abs=1e-3)
    # Partial and noisy: positions of every agent at every other knot, 0.1 m noise.
    observed = joint_states(truth_result)
    rng = np.random.default_rng(7)
    observed = observed + rng.normal(0.0, 0.1, observed.shape)
    observed[:, [2, 3, 6, 7, 10, 11]] = np.nan
    observed[1::2] = np.nan
    partial = pilqr.fit(game, observed, params, noise=0.1)
    assert partial.status in ("converged", "stalled"), partial.message
    goals = [0, 1, 3, 4, 6, 7]  # the goal positions' entries of theta
    assert np.abs(partial.theta[goals] - np.array(truth)[goals]).max() < 0.3
    assert abs(partial.theta[9] - 140.0) < 0.2 * 140.0
    assert np.all(partial.standard_deviation > 0)
    assert partial.starts == 1 and not partial.far_from_observations, partial.message  # at the noise
    # The weight alone cannot explain goals that moved: every start ends far from the observations, and the
    # result says so.
    weight_only = pilqr.fit(game, observed, ["couplings[0].weight"], noise=0.1)
    assert weight_only.far_from_observations and weight_only.starts >= 2
    assert "farther from the observations" in weight_only.message


def test_bad_input_is_a_clear_error():
    game = pilqr.load_scenario(scenario("intersection3"))
    with pytest.raises(ValueError, match=r"agents\[car9\]"):
        pilqr.sensitivity(game, "agents[car9].goal")
    with pytest.raises(ValueError, match="observed must have shape"):
        pilqr.fit(game, np.zeros((3, 3)), PARAMS)
    with pytest.raises(ValueError, match="no finite entry"):
        pilqr.fit(game, np.full((game.horizon + 1, game.state_dim), np.nan), PARAMS)
    with pytest.raises(ValueError, match="params must be"):
        pilqr.fit(game, np.zeros((game.horizon + 1, game.state_dim)), [])
    with pytest.raises(TypeError, match="tolerence"):
        pilqr.fit(game, np.zeros((game.horizon + 1, game.state_dim)), PARAMS, tolerence=1e-3)
    with pytest.raises(ValueError, match="controls must have shape"):
        pilqr.sensitivity(game, PARAMS, controls=np.zeros((2, 2)))


def test_the_planner_learns_the_other_agents_goals():
    game = pilqr.load_scenario(scenario("intersection3"))
    doc = pilqr.game_to_dict(game)
    doc["agents"][1]["goal"][:2] = [-7.0, 0.6]
    truth = pilqr.game_from_dict(doc)
    planner = pilqr.Planner(game, plan_horizon=10, estimate=["agents[car2].goal[0,1]"], observe=["car2", "car3"])
    truth_planner = pilqr.Planner(truth, plan_horizon=10)
    assert planner.estimates == [("agents[car2].goal[0]", -8.0), ("agents[car2].goal[1]", 0.0)]
    x = game.initial_state
    estimated = []
    for step in range(30):
        t = step * game.dt
        plan = planner.update(t, x)
        estimated.append(plan.estimated)
        x = truth_planner.update(t, x).states[1]  # every agent moves by the truth's plan
    assert estimated[:2] == [False, False] and all(estimated[2:])
    values = dict(planner.estimates)
    assert values["agents[car2].goal[0]"] == pytest.approx(-7.0, abs=0.05)
    assert values["agents[car2].goal[1]"] == pytest.approx(0.6, abs=0.05)
    with pytest.raises(ValueError, match="observe is for estimate"):
        pilqr.Planner(game, observe=["car2"])
    with pytest.raises(ValueError, match="window"):
        pilqr.Planner(game, estimate=["agents[car2].goal"], window=1)


def test_the_planners_estimation_prior_keywords():
    # A 1 mm prior on car2's goal holds its first refits at the scenario's value; without a prior they move.
    game = pilqr.load_scenario(scenario("intersection3"))
    doc = pilqr.game_to_dict(game)
    doc["agents"][1]["goal"][:2] = [-7.0, 0.6]
    truth = pilqr.game_from_dict(doc)
    first = {}
    for name, keywords in {"tight": dict(estimate_prior_width=[1e-3, 1e-3]), "none": dict(estimate_prior=None)}.items():
        planner = pilqr.Planner(game, plan_horizon=10, estimate=["agents[car2].goal[0,1]"], observe=["car2", "car3"],
                                **keywords)
        truth_planner = pilqr.Planner(truth, plan_horizon=10)
        x = game.initial_state
        for step in range(4):
            planner.update(step * game.dt, x)
            x = truth_planner.update(step * game.dt, x).states[1]
        first[name] = dict(planner.estimates)["agents[car2].goal[0]"]
    assert first["tight"] == pytest.approx(-8.0, abs=1e-2)
    assert abs(first["none"] + 8.0) > 0.5
    with pytest.raises(ValueError, match="one width per parameter entry"):
        pilqr.Planner(game, estimate=["agents[car2].goal[0,1]"], estimate_prior_width=[1.0])
    with pytest.raises(ValueError, match="'scenario' or 'previous'"):
        pilqr.Planner(game, estimate=["agents[car2].goal[0,1]"], estimate_prior="posterior")
    with pytest.raises(ValueError, match="noise"):
        pilqr.Planner(game, estimate=["agents[car2].goal[0,1]"], estimate_noise=0.0)


def test_the_example_fits_a_batch_dataset(tmp_path):
    pytest.importorskip("distributed")
    env = dict(os.environ, PYTHONPATH=PYTHON_PATH)
    batch = subprocess.run([sys.executable, "-m", "pilqr.batch", "dataset", "--scenario", str(UNSEEN), "--n", "3",
                            "--chunk", "3", "--scheduler", "local", "--workers", "1", "-q", "-o", str(tmp_path / "ds")],
                           capture_output=True, text=True, env=env)
    assert batch.returncode == 0, batch.stderr
    run = subprocess.run([sys.executable, str(ROOT / "examples" / "python" / "fit_dataset.py"), str(tmp_path / "ds"),
                          str(scenario("intersection3")), *[a for p in UNSEEN_PARAMS for a in ("--param", p)],
                          "--json", str(tmp_path / "fit.json")],
                         capture_output=True, text=True, env=env)
    assert run.returncode == 0, run.stderr
    assert "3 instances:" in run.stdout
    doc = json.loads((tmp_path / "fit.json").read_text())
    assert [i["instance"] for i in doc["instances"]] == [0, 1, 2]
    # The goals' positions and speeds; the coupling weight is not pinned down by
    # every start (docs/inverse.md, "Python").
    for row in doc["instances"]:
        values = [row["values"][label] for label in doc["parameters"]]
        np.testing.assert_allclose(values[:9], UNSEEN_TRUTH[:9], atol=0.05)
    missing = subprocess.run([sys.executable, str(ROOT / "examples" / "python" / "fit_dataset.py"), str(tmp_path),
                              str(scenario("intersection3")), "--param", "couplings[0].weight"],
                             capture_output=True, text=True, env=env)
    assert missing.returncode != 0 and "no shards" in missing.stderr


def test_a_prior_pulls_a_fitted_entry_to_the_games_value():
    """pilqr.fit(prior=..., prior_width=...), as pilqr fit --prior: the truth's car2 goal x and coupling weight
    differ from the game's; the first knots alone determine both without a prior, and a narrow prior on the
    weight holds it at the game's value instead (the goal then takes up the difference)."""
    game = pilqr.load_scenario(scenario("intersection3"))
    truth = pilqr.solve(changed(game, goal_x=0.5, weight=20.0))
    observed = joint_states(truth)
    observed[4:] = np.nan  # the first knots only
    params = ["agents[car2].goal[0]", "couplings[0].weight"]
    doc = pilqr.game_to_dict(game)
    goal_x, weight = doc["agents"][1]["goal"][0], doc["couplings"][0]["weight"]
    plain = pilqr.fit(game, observed, params)
    assert not plain.has_prior
    np.testing.assert_allclose(plain.theta, [goal_x + 0.5, weight + 20.0], rtol=1e-3)
    held = pilqr.fit(game, observed, params, prior_width=[float("inf"), 0.1])
    assert held.has_prior and held.prior_mean[1] == pytest.approx(weight)
    assert held.theta[1] == pytest.approx(weight, abs=0.5)
    assert held.prior_cost > 0.0 and held.rms > plain.rms  # the prior costs fit to the observations
    defaults = pilqr.fit(game, observed, params, prior=True)
    assert defaults.has_prior and np.all(defaults.prior_width > 0)
    with pytest.raises(ValueError, match="prior_width: expected 2"):
        pilqr.fit(game, observed, params, prior_width=[1.0])
    with pytest.raises(ValueError, match=r"prior_width\[0\]"):
        pilqr.fit(game, observed, params, prior_width=[0.0, 1.0])


def test_a_fit_out_of_time_returns_its_start_with_status_time_budget(tmp_path):
    """pilqr.fit(time_budget=...) and pilqr fit --time-budget bound the whole fit: a budget over before the first
    solve ends returns the start's values, status time_budget (CLI: exit 1, the fitted scenario and the report
    written); a long fit's progress line on a pipe names its counters."""
    game = pilqr.load_scenario(scenario("intersection3"))
    truth_result = pilqr.solve(pilqr.load_scenario(UNSEEN))
    r = pilqr.fit(game, truth_result, UNSEEN_PARAMS, time_budget=1e-9)
    assert r.status == "time_budget" and "time budget" in r.message
    assert np.all(np.isfinite(r.theta)) and np.isnan(r.rms)
    np.testing.assert_array_equal(r.theta, r.theta_start)
    full = pilqr.fit(game, truth_result, UNSEEN_PARAMS)
    assert full.status == "converged" and full.solves + full.continuations > r.solves + r.continuations
    with pytest.raises(ValueError, match="time_budget"):
        pilqr.fit(game, truth_result, UNSEEN_PARAMS, time_budget=-1.0)

    observed = tmp_path / "unseen.json"
    assert run_cli("solve", UNSEEN, "-o", observed, "-q").returncode == 0
    params = [a for p in UNSEEN_PARAMS for a in ("--param", p)]
    fitted, report = tmp_path / "fitted.yaml", tmp_path / "fit.json"
    env = dict(os.environ, PILQR_PROGRESS_INTERVAL="0")  # a line at once, as a batch log shows one every 10 s
    done = subprocess.run([cli_path(), "fit", scenario("intersection3"), observed, *params, "-o", fitted,
                           "--report", report, "--time-budget", "1e-9"], capture_output=True, text=True, env=env)
    assert done.returncode == 1, done.stderr
    doc = json.loads(report.read_text())
    assert doc["status"] == "time_budget" and doc["rms"] is None
    assert fitted.exists()
    assert "fit time_budget" in done.stdout
    assert "fitting 10 parameter entries of" in done.stderr and " solves, " in done.stderr
    bad = run_cli("fit", scenario("intersection3"), observed, *params, "-o", fitted, "--time-budget", "-1")
    assert bad.returncode == 2 and "--time-budget" in bad.stderr


BRAKING = """dt: 0.1
horizon: 30
agents:
  - {name: lead, dynamics: bicycle, x0: [0, 0.2, 0, 12], goal: [0, 0, 0, 0], Q: [0, 0, 0, 0], R: [1, 1],
     Qf: [0, 0, 0, 0], costs: [{type: lane, centre: [[-10, 0], [80, 0]], weight_speed: 4, nominal_speed: 12%s}]}
"""


def test_pilqr_fit_writes_a_speed_trend_the_scenario_did_not_give(tmp_path):
    """A driver braking at 3 m/s^2, observed by its positions (the CSV): pilqr fit recovers the lane term's trend
    and writes it into the fitted scenario, where the input had no such key."""
    import yaml
    truth, start = tmp_path / "truth.yaml", tmp_path / "start.yaml"
    truth.write_text(BRAKING % ", speed_trend: -3")
    start.write_text(BRAKING % "")
    result = tmp_path / "truth.json"
    assert run_cli("solve", truth, "-o", result, "-q").returncode == 0
    states = json.loads(result.read_text())["agents"][0]["states"]
    csv = tmp_path / "observed.csv"
    csv.write_text("agent,step,x,y\n" + "".join(f"lead,{k},{s[0]!r},{s[1]!r}\n" for k, s in enumerate(states)))
    fitted = tmp_path / "fitted.yaml"
    done = run_cli("fit", start, csv, "--param", "agents[lead].costs[0].speed_trend", "-o", fitted, "-q")
    assert done.returncode == 0, done.stderr
    lane = yaml.safe_load(fitted.read_text())["agents"][0]["costs"][0]
    assert lane["speed_trend"] == pytest.approx(-3.0, abs=1e-3)
    assert lane["nominal_speed"] == 12
    # The fitted scenario reads back and brakes as the observed driver did.
    again = tmp_path / "again.json"
    assert run_cli("solve", fitted, "-o", again, "-q").returncode == 0
    replayed = json.loads(again.read_text())["agents"][0]["states"]
    assert np.abs(np.array(replayed)[:, :2] - np.array(states)[:, :2]).max() < 1e-3
