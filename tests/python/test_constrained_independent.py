# SPDX-License-Identifier: BSD-3-Clause
"""Constrained solutions re-checked by the independent NumPy/SciPy checker of
independent_constraints.py (issue "Constraints", "How this will be checked"):

- the checker itself against an external reference computed outside pilqr
  (bounded_swap2: SLSQP on the potential under every constraint) and on
  feasible non-equilibria it must reject;
- `pilqr solve` on every scenario with bounds or constraints (scenarios/,
  tests/data/constrained/, /work/shared/reference/ when present): the rollout
  of its controls is feasible (violation <= the solver's constraint_tolerance),
  every agent's SLSQP best response under its bounds and shared constraints
  gains at most 1e-5 (relative, as pilqr's certificate), the
  potential is within 1 % of the independent reference, `pilqr verify` accepts;
- an early-stopped solve and a feasible perturbed solution are rejected by the
  checker and by `pilqr verify`.
"""

import functools
import json
import math
import pathlib

import numpy as np
import pytest
import yaml

from conftest import ROOT, run
from independent_model import covers
from pilqr_support import pilqr
from independent_constraints import (ConstrainedScenario, agent_objective, best_response_gap, has_constraints,
                                     load_controls, potential_objective, reference_solve, restore_feasibility,
                                     result_json, _Problem)

DATA = ROOT / "tests" / "data" / "constrained"
EXTERNAL = pathlib.Path("/work/shared/reference")
# The solver's own standards: its constraint_tolerance and the certificate's gap.
VIOLATION = next(o["default"] for o in pilqr.solver_options() if o["name"] == "constraint_tolerance")
GAP = 1e-5
POTENTIAL_REL = 0.01
# A cold-start reference solve runs in the test only up to this many controls;
# larger scenarios compare with their stored NAME.reference.json (written by
# `python3 independent_constraints.py NAME.yaml NAME.reference.json`).
SMALL = 160
POLISH_ITERATIONS = 30
# A rejection needs only some gain above GAP: fewer SLSQP iterations suffice.
REJECT_ITERATIONS = 40


def constrained_scenarios():
    found = {}
    for folder in (ROOT / "scenarios", DATA, EXTERNAL):
        for path in sorted(folder.glob("*.yaml")) if folder.is_dir() else []:
            # Road scenes (road constraints, lanes) are test_driving_scenarios.py's (independent_model.covers).
            if path.stem not in found and has_constraints(path) and covers(path):
                found[path.stem] = path
    return found


def controls(path):
    """Number of control variables K * sum(nu) of a scenario."""
    sc = ConstrainedScenario(path)
    return sum(sc.K * a.nu for a in sc.agents)


SCENARIOS = constrained_scenarios()
BOUNDED_SWAP2 = DATA / "bounded_swap2.yaml"
# The rejection tests run where they are cheap (at most this many controls).
REJECT_MAX_CONTROLS = 300
REJECT_CASES = sorted(n for n, p in SCENARIOS.items() if controls(p) <= REJECT_MAX_CONTROLS)
BOUNDED_SWAP2_POTENTIAL = 189.584891620  # the external reference's README


@functools.lru_cache(maxsize=None)
def scenario(path):
    return ConstrainedScenario(path)


@functools.lru_cache(maxsize=None)
def cold_reference(path):
    """The independent reference solve from zero controls: (potential, controls)."""
    P, Us, _ = reference_solve(scenario(path))
    return P, Us


def stored_reference(path):
    ref = path.with_name(path.stem + ".reference.json")
    return json.loads(ref.read_text()) if ref.exists() else None


def gaps(sc, Us, stop_above=None, maxiter=150):
    """Every agent's SLSQP best-response gap (stopping early once one exceeds stop_above)."""
    out = []
    for i in range(len(sc.agents)):
        out.append(best_response_gap(sc, i, Us, maxiter=maxiter)[0])
        if stop_above is not None and out[-1] > stop_above:
            break
    return out


# -- the checker itself ----------------------------------------------------------------------------
def test_checker_reproduces_the_external_reference():
    sc = scenario(BOUNDED_SWAP2)
    ref = json.loads(BOUNDED_SWAP2.with_name("bounded_swap2.reference.json").read_text())
    Us = load_controls(sc, ref)
    report = sc.measure(Us)
    for X, agent in zip(report["states"], ref["agents"]):
        assert np.max(np.abs(X[0] - np.array(agent["states"]))) < 1e-9, agent["name"]
    P = sc.potential(report["states"], [U[None] for U in Us])[0]
    assert P == pytest.approx(BOUNDED_SWAP2_POTENTIAL, rel=1e-9)
    assert report["max_violation"] < 1e-9  # the README: 6e-12
    distance = [t for t in sc.terms if t.kind == "min_distance"]
    assert len(distance) == 1 and abs(distance[0].fn(report["states"]).min()) < 1e-6  # min_distance active at 1.0


def test_checker_best_response_gap_is_zero_on_the_external_reference():
    sc = scenario(BOUNDED_SWAP2)
    Us = load_controls(sc, json.loads(BOUNDED_SWAP2.with_name("bounded_swap2.reference.json").read_text()))
    assert max(gaps(sc, Us)) < 1e-6


def test_checker_rejects_feasible_non_equilibria():
    """A perturbed reference made feasible again, and an early-stopped
    (5-iteration) reference solve made feasible: no violation, positive gap."""
    sc = scenario(BOUNDED_SWAP2)
    Us = load_controls(sc, json.loads(BOUNDED_SWAP2.with_name("bounded_swap2.reference.json").read_text()))
    rng = np.random.default_rng(1)
    perturbed = restore_feasibility(sc, [U + rng.normal(0.0, 0.2, U.shape) for U in Us])
    _, early, _ = reference_solve(sc, maxiter=5, penalty=0)
    early = restore_feasibility(sc, early)
    for Uf in (perturbed, early):
        assert Uf is not None
        assert sc.measure(Uf)["max_violation"] < 1e-8
        assert max(gaps(sc, Uf, stop_above=GAP, maxiter=REJECT_ITERATIONS)) > GAP


def test_reference_solve_reaches_the_external_potential():
    P, Us = cold_reference(BOUNDED_SWAP2)
    sc = scenario(BOUNDED_SWAP2)
    assert sc.measure(Us)["max_violation"] < 1e-7
    assert abs(P - BOUNDED_SWAP2_POTENTIAL) <= POTENTIAL_REL * BOUNDED_SWAP2_POTENTIAL


@pytest.mark.parametrize("name", sorted(p.stem for p in DATA.glob("*.yaml")))
def test_stored_references_are_feasible_and_reproduce(name):
    path = DATA / f"{name}.yaml"
    ref = stored_reference(path)
    assert ref is not None, f"{name}: no stored reference"
    sc = scenario(path)
    Us = load_controls(sc, ref)
    report = sc.measure(Us)
    assert report["max_violation"] < 1e-7
    P = sc.potential(report["states"], [U[None] for U in Us])[0]
    assert P == pytest.approx(ref["potential"], rel=1e-9)


@pytest.mark.parametrize("name", sorted(p.stem for p in DATA.glob("*.yaml")))
def test_gradients_match_finite_differences_of_whole_rollouts(name):
    """The chain-rule gradients and constraint Jacobians against central
    differences of whole rollouts, for the potential and each J_i."""
    sc = scenario(DATA / f"{name}.yaml")
    rng = np.random.default_rng(3)
    Us = [np.clip(rng.normal(0.0, 0.5, (sc.K, a.nu)), a.u_min, a.u_max) for a in sc.agents]
    problems = [_Problem(sc, Us, range(len(sc.agents)), potential_objective(sc))]
    problems += [_Problem(sc, Us, [i], agent_objective(sc, i)) for i in range(len(sc.agents))]
    for problem in problems:
        z = problem.pack(problem.Us)
        g, J = problem.jacobians(z)
        g_fd, J_fd = problem.jacobians_brute(z)
        assert np.max(np.abs(g - g_fd)) <= 1e-6 * max(1.0, np.max(np.abs(g_fd)))
        assert J.shape == J_fd.shape and np.max(np.abs(J - J_fd), initial=0.0) <= 1e-6
        assert problem.objective.value(problem.Xs, problem.Us)[0] == pytest.approx(
            sc.potential(problem.Xs, problem.Us)[0] if len(problem.free) > 1
            else sc.agent_cost(problem.free[0], problem.Xs, problem.Us)[0], rel=1e-12)


def test_constraint_semantics(tmp_path):
    """The pinned rules on a tiny hand-checked scenario: knots k = 1..K only,
    xyz between two quadrotors and xy with a planar agent, a 3-entry obstacle
    in xy for planar agents, the halfplane normal normalized, .inf bounds."""
    doc = {"name": "tiny", "dt": 1.0, "horizon": 1, "integrator": "euler", "agents": [
        {"name": "q1", "dynamics": "quadrotor6d", "x0": [0, 0, 0, 0, 0, 0], "goal": [0] * 6, "Q": [1] * 6, "R": [1] * 6},
        {"name": "q2", "dynamics": "quadrotor6d", "x0": [0, 0, 5, 0, 0, 0], "goal": [0] * 6, "Q": [1] * 6, "R": [1] * 6},
        {"name": "d", "dynamics": "double_integrator", "x0": [0.5, 0, 0, 0], "goal": [0] * 4, "Q": [1] * 4,
         "R": [1] * 2, "x_max": [float("inf"), float("inf"), 0.5, float("inf")]}],
        "constraints": [
            {"type": "min_distance", "agents": "all", "distance": 1.0},
            {"type": "obstacle", "center": [0.5, 0.0, 9.0], "radius": 0.2, "agents": ["d"]},
            {"type": "halfplane", "normal": [0.0, 3.0], "offset": 1.0, "agents": ["d"]}]}
    path = tmp_path / "tiny.yaml"
    path.write_text(yaml.safe_dump(doc))
    assert "inf" in path.read_text()  # written as .inf, the pinned spelling
    sc = ConstrainedScenario(path)
    U = [np.zeros((1, 6)), np.zeros((1, 6)), np.array([[1.0, 0.0]])]  # d: x1 = [0.5, 0, 1, 0]
    report = sc.measure(U)
    by = report["by_type"]
    # q1-q2 are 5 m apart in xyz (no violation); q1-d and q2-d are 0.5 m apart in xy: 0.5 violation.
    assert by["min_distance"] == pytest.approx(0.5)
    assert by["obstacle"] == pytest.approx(0.2)       # d sits on the obstacle's xy center
    assert by["halfplane"] == pytest.approx(1.0)      # unit normal (0, 1): y = 0 < 1
    assert by["x_bounds"] == pytest.approx(0.5)       # vx = 1 at k = 1 above 0.5
    assert by["u_bounds"] == 0.0
    assert report["max_violation"] == pytest.approx(1.0) and report["worst"]["type"] == "halfplane"
    assert report["worst"]["step"] == 1
    # Quadrotors: a 3-entry obstacle is a sphere, a 2-entry one a cylinder, a 3-entry normal uses z.
    doc["constraints"] = [
        {"type": "obstacle", "center": [0.0, 0.0, 4.0], "radius": 1.5, "agents": ["q2"]},   # q2 at z = 5: 0.5 in
        {"type": "obstacle", "center": [0.0, 0.3], "radius": 0.5, "agents": ["q2"]},        # xy 0.3 away: 0.2 in
        {"type": "halfplane", "normal": [0.0, 0.0, -2.0], "offset": -4.0, "agents": ["q2"]}]  # z <= 4: 1.0 over
    path.write_text(yaml.safe_dump(doc))
    sc = ConstrainedScenario(path)
    Xs = sc.rollouts([np.zeros((1, 1, 6)), np.zeros((1, 1, 6)), np.zeros((1, 1, 2))])
    values = [float(t.fn(Xs)[0, 0]) for t in sc.terms if t.kind != "x_bounds"]
    assert values == pytest.approx([-0.5, -0.2, -1.0])
    # x0 itself is not constrained: zero controls keep everyone at x0, vx = 0.
    assert sc.measure([np.zeros((1, 6)), np.zeros((1, 6)), np.zeros((1, 2))])["by_type"]["x_bounds"] == 0.0


# -- pilqr's answers -------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def solved(cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("constrained")
    cache = {}

    def solve(name, *flags):
        key = (name, flags)
        if key not in cache:
            target = out / f"{name}{''.join(flags).replace('-', '_')}.json"
            proc = run(cli, "solve", SCENARIOS[name], "-o", target, "--quiet", *flags)
            cache[key] = (proc, target)
        proc, target = cache[key]
        assert proc.returncode in (0, 1), f"pilqr solve exited {proc.returncode}: {proc.stderr}"
        assert target.exists(), f"pilqr solve exited {proc.returncode} without writing {target}: {proc.stderr}"
        return json.loads(target.read_text()), target

    return solve


def report_violation(sc, Us):
    return sc.measure(Us)["max_violation"]


def flat_numbers(value):
    if isinstance(value, list):
        for v in value:
            yield from flat_numbers(v)
    else:
        yield value


@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_pilqr_solution_is_a_feasible_generalized_nash_equilibrium(solved, cli, name):
    path = SCENARIOS[name]
    sc = scenario(path)
    result, target = solved(name)
    Us = load_controls(sc, result)
    report = sc.measure(Us)
    for agent, X in zip(sc.agents, report["states"]):
        reported = next(a for a in result["agents"] if a["name"] == agent.name)
        assert np.max(np.abs(np.array(reported["states"]) - X[0])) < 1e-6, agent.name
    P = sc.potential(report["states"], [U[None] for U in Us])[0]
    assert result["potential"] == pytest.approx(P, rel=1e-6)
    assert report["max_violation"] <= VIOLATION, report["worst"]
    # The pinned "constraints" block agrees with the independent measurement.
    block = result["constraints"]
    assert block["max_violation"] == pytest.approx(report["max_violation"], abs=1e-6)
    for kind, v in report["by_type"].items():
        assert block["by_type"][kind] == pytest.approx(v, abs=1e-6), kind
    assert len(block["multipliers"]) == len(sc.constraint_specs)
    assert all(math.isfinite(m) and m >= 0.0 for m in flat_numbers(block["multipliers"]))
    agent_gaps = gaps(sc, Us)
    assert max(agent_gaps) <= GAP, agent_gaps
    proc = run(cli, "verify", path, target, "--quiet")
    assert proc.returncode == 0, proc.stdout + proc.stderr


@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_pilqr_potential_matches_the_independent_reference(solved, name):
    """Small scenarios: the cold-start reference solve. Larger ones: the stored
    reference (NAME.reference.json), else SLSQP on the potential started from
    pilqr's controls (POLISH_ITERATIONS), which must not find 1 % lower."""
    path = SCENARIOS[name]
    sc = scenario(path)
    result, _ = solved(name)
    ref = stored_reference(path)
    if controls(path) <= SMALL:
        P_ref, _ = cold_reference(path)
    elif ref is not None:
        P_ref = ref["potential"]
    else:
        P_ref, _, _ = reference_solve(sc, load_controls(sc, result), maxiter=POLISH_ITERATIONS, penalty=0)
        P_ref = min(P_ref, result["potential"])  # no feasible polish iterate: nothing lower was found
    assert abs(result["potential"] - P_ref) <= POTENTIAL_REL * abs(P_ref), (result["potential"], P_ref)


@pytest.mark.parametrize("name", REJECT_CASES)
def test_early_stopped_and_perturbed_solutions_are_rejected(solved, cli, tmp_path, name):
    """Both verdicts reject (a) pilqr stopped after 2 iterations of one outer
    iteration (capping the inner iterations alone still lets the outer loop
    run on to an equilibrium) and (b) the
    solution perturbed and made feasible again (a feasible non-equilibrium)."""
    path = SCENARIOS[name]
    sc = scenario(path)
    early, early_path = solved(name, "--max-iterations", "2", "--max-outer-iterations", "1")
    # Two iterations reach no equilibrium of these scenarios (the independent
    # check below says so): pilqr must not call the stop converged, and both
    # verdicts must reject it.
    assert early["status"] != "converged", f"{name}: a 2-iteration solve reports converged"
    Ue = load_controls(sc, early)
    infeasible = sc.measure(Ue)["max_violation"] > VIOLATION
    assert infeasible or max(gaps(sc, Ue, stop_above=GAP, maxiter=REJECT_ITERATIONS)) > GAP
    proc = run(cli, "verify", path, early_path, "--quiet")
    assert proc.returncode != 0, proc.stdout + proc.stderr
    result, _ = solved(name)
    Us = load_controls(sc, result)
    # Agent 0 perturbed (by a tenth of its control range, 0.3 where unbounded)
    # and made feasible again against the others' reported trajectories.
    rng = np.random.default_rng(7)
    a0 = sc.agents[0]
    scale = np.where(np.isfinite(a0.u_max - a0.u_min), 0.1 * (a0.u_max - a0.u_min), 0.3)
    moved = [U + scale * rng.normal(0.0, 1.0, U.shape) if i == 0 else U for i, U in enumerate(Us)]
    perturbed = restore_feasibility(sc, moved, free=[0])
    assert perturbed is not None
    assert sc.measure(perturbed)["max_violation"] <= max(1e-7, report_violation(sc, Us))
    assert best_response_gap(sc, 0, perturbed, maxiter=REJECT_ITERATIONS)[0] > GAP
    target = tmp_path / "perturbed.json"
    target.write_text(json.dumps(result_json(sc, perturbed, result.get("scenario"))))
    proc = run(cli, "verify", path, target, "--quiet")
    assert proc.returncode == 1, proc.stdout + proc.stderr
