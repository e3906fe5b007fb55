# SPDX-License-Identifier: BSD-3-Clause
"""`pilqr solve` results re-checked by an independent NumPy model: the states
follow the dynamics from x0, the reported costs are J_i and P, and no agent
can lower its own cost by changing only its own controls (open-loop Nash)."""

import json
import pathlib

import numpy as np
import pytest
import yaml
from scipy.optimize import minimize

from conftest import ROOT, run
from independent_constraints import has_constraints
from independent_model import Scenario, covers

# The road scenes (lanes, footprints, road constraints) are outside the NumPy model: test_driving_scenarios.py
# checks them (test_every_scenario_is_checked_somewhere below makes sure none falls between the two).
ALL_FILES = sorted((ROOT / "scenarios").glob("*.yaml")) + sorted((ROOT / "tests" / "data").glob("*.yaml"))
SHIPPED = [p for p in ALL_FILES if covers(p)]


# Road scenes that are test data of one closed-loop suite, each checked there.
CHECKED_BY_THEIR_SUITE = {"onramp_merge_stalled", "onramp_merge_blocked"}  # test_mpc_stalled_merge.py


def test_every_scenario_is_checked_somewhere():
    from test_driving_scenarios import DRIVING
    left_out = {p.stem for p in ALL_FILES if not covers(p)}
    assert left_out <= set(DRIVING) | CHECKED_BY_THEIR_SUITE, left_out


def random_scenario(seed):
    """A small random game of mixed dynamics whose agents cross near the origin."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 5))
    agents = []
    for a in range(n):
        model = rng.choice(["unicycle", "bicycle", "double_integrator"])
        angle = 2 * np.pi * a / n + rng.uniform(-0.3, 0.3)
        start = 7.0 * np.array([np.cos(angle), np.sin(angle)])
        goal = -start + rng.uniform(-1, 1, 2)
        heading = float(np.arctan2(goal[1] - start[1], goal[0] - start[0]))
        if model == "double_integrator":
            v = 1.5 * (goal - start) / np.linalg.norm(goal - start)
            x0, xg = [*start, *v], [*goal, *v]
        else:
            x0, xg = [*start, heading, 1.5], [*goal, heading, 1.5]
        agents.append({"name": f"agent{a}", "dynamics": str(model), "x0": [float(v) for v in x0],
                       "goal": [float(v) for v in xg], "Q": [1.0, 1.0, 0.0 if model != "double_integrator" else 0.5, 1.0],
                       "R": [float(rng.uniform(1, 4)), 1.0], "Qf": [10.0, 10.0, 1.0, 5.0]})
    return {"name": f"random{seed}", "dt": 0.1, "horizon": 40,
            "integrator": str(rng.choice(["rk4", "euler"])), "agents": agents,
            "couplings": [{"type": "proximity", "agents": "all", "d_prox": 2.0, "weight": 80.0}]}


def asymmetric_scenario(seed):
    """A random game whose agents weigh each other differently: no potential."""
    doc = random_scenario(100 + seed)
    doc["name"] = f"asymmetric{seed}"
    rng = np.random.default_rng(seed)
    doc["couplings"][0]["weight"] = {a["name"]: float(rng.uniform(40, 160)) for a in doc["agents"]}
    return doc


ASYMMETRIC = 4
# The C++ iLQGames tests' asymmetric games (tests/test_ilqgames.cpp): open-loop
# iLQGames polishes with pilqr's own best responses, so its output is
# certified here, independently, rather than by certifyNash.
ASYMMETRIC_DATA = {"head_on2": 0.5, "t_junction3": 0.2}


def asymmetric_data_scenario(name, ratio):
    """The data scenario with each coupling's first agent keeping its weight and the others' scaled by ratio."""
    doc = yaml.safe_load((ROOT / "tests" / "data" / f"{name}.yaml").read_text())
    names = [a["name"] for a in doc["agents"]]
    doc["name"] = f"asymmetric_{name}"
    for c in doc["couplings"]:
        members = names if c["agents"] == "all" else list(c["agents"])
        w = float(c["weight"])
        c["weight"] = {m: (w if j == 0 else ratio * w) for j, m in enumerate(members)}
    return doc


def scenario_files(tmp_path_factory):
    files = list(SHIPPED)
    folder = tmp_path_factory.mktemp("random")
    for seed in range(4):
        path = folder / f"random{seed}.yaml"
        path.write_text(yaml.safe_dump(random_scenario(seed)))
        files.append(path)
    for seed in range(ASYMMETRIC):
        path = folder / f"asymmetric{seed}.yaml"
        path.write_text(yaml.safe_dump(asymmetric_scenario(seed)))
        files.append(path)
    for name, ratio in ASYMMETRIC_DATA.items():
        path = folder / f"asymmetric_{name}.yaml"
        path.write_text(yaml.safe_dump(asymmetric_data_scenario(name, ratio)))
        files.append(path)
    return files


def load_result(scenario, result):
    Xs, Us = [], []
    for agent, reported in zip(scenario.agents, result["agents"]):
        assert reported["name"] == agent.name
        Xs.append(np.array(reported["states"])[None])
        Us.append(np.array(reported["controls"])[None])
    return Xs, Us


def best_response_gap(scenario, i, Xs, Us):
    """Relative improvement of J_i from agent i's best response, others fixed."""
    agent = scenario.agents[i]
    shape = Us[i].shape[1:]
    h = 1e-6

    def cost_and_gradient(z):
        base = z.reshape(shape)
        batch = np.repeat(base[None], 2 * z.size + 1, axis=0)
        for j in range(z.size):
            batch[1 + 2 * j].flat[j] += h
            batch[2 + 2 * j].flat[j] -= h
        xs, us = list(Xs), list(Us)
        xs[i], us[i] = scenario.rollout(agent, batch), batch
        J = scenario.agent_cost(i, xs, us)
        return J[0], (J[1::2] - J[2::2]) / (2 * h)

    start = Us[i][0].ravel()
    J0 = cost_and_gradient(start)[0]
    best = minimize(cost_and_gradient, start, jac=True, method="L-BFGS-B",
                    options={"maxiter": 300, "ftol": 1e-13, "gtol": 1e-9})
    return (J0 - min(best.fun, J0)) / max(1.0, abs(J0))


@pytest.fixture(scope="module")
def solved(cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("results")
    results = {}
    for path in scenario_files(tmp_path_factory):
        target = out / (path.stem + ".json")
        proc = run(cli, "solve", path, "-o", target, "--quiet")
        results[path.stem] = (path, proc.returncode, proc.stderr, target)
    return results


def cases():
    return ([p.stem for p in SHIPPED] + [f"random{s}" for s in range(4)] +
            [f"asymmetric{s}" for s in range(ASYMMETRIC)] + [f"asymmetric_{n}" for n in ASYMMETRIC_DATA])


@pytest.mark.parametrize("name", cases())
def test_result_matches_independent_model(solved, name):
    path, code, stderr, target = solved[name]
    assert code == 0, f"pilqr solve exited {code}: {stderr}"
    scenario = Scenario(path)
    result = json.loads(pathlib.Path(target).read_text())
    Xs, Us = load_result(scenario, result)
    for agent, X, U in zip(scenario.agents, Xs, Us):
        assert X.shape == (1, scenario.K + 1, agent.nx) and U.shape == (1, scenario.K, agent.nu)
        replay = scenario.rollout(agent, U)
        assert np.max(np.abs(replay - X)) < 1e-6, agent.name
    for i, reported in enumerate(result["agents"]):
        J = scenario.agent_cost(i, Xs, Us)[0]
        assert abs(reported["cost"] - J) <= 1e-6 * max(1.0, abs(J)), reported["name"]
    if name.startswith("asymmetric"):
        assert result["solver"] == "ilqgames" and result["potential"] is None
    else:
        P = scenario.potential(Xs, Us)[0]
        assert abs(result["potential"] - P) <= 1e-6 * max(1.0, abs(P))
    if scenario.pairs:
        assert result["min_distance"] == pytest.approx(scenario.min_distance(Xs), rel=1e-9)


def unconstrained_cases():
    """The cases without bounds or constraints (the generated ones have none); the
    others are generalized equilibria, checked by test_constrained_independent.py."""
    constrained = {p.stem for p in SHIPPED if has_constraints(p)}
    return [name for name in cases() if name not in constrained]


@pytest.mark.parametrize("name", unconstrained_cases())
def test_result_is_open_loop_nash(solved, name):
    path, code, stderr, target = solved[name]
    assert code == 0, stderr
    scenario = Scenario(path)
    Xs, Us = load_result(scenario, json.loads(pathlib.Path(target).read_text()))
    gaps = [best_response_gap(scenario, i, Xs, Us) for i in range(len(scenario.agents))]
    assert max(gaps) <= 1e-4, gaps


def test_nash_check_detects_a_profitable_deviation(solved):
    """The check above can fail: perturb one agent's controls and it must see
    the improvement that agent can make."""
    path, code, stderr, target = solved["intersection3"]
    scenario = Scenario(path)
    Xs, Us = load_result(scenario, json.loads(pathlib.Path(target).read_text()))
    rng = np.random.default_rng(0)
    Us[1] = Us[1] + rng.normal(0.0, 0.2, Us[1].shape)
    Xs[1] = scenario.rollout(scenario.agents[1], Us[1])
    assert best_response_gap(scenario, 1, Xs, Us) > 1e-3
