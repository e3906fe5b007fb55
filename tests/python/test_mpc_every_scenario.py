# SPDX-License-Identifier: BSD-3-Clause
"""`pilqr mpc` reaches every agent's goal on every shipped scenario.

The folder is globbed, so a new scenario is covered without editing this
file. The reach criterion is the one `pilqr mpc` documents (docs/mpc.md):
the final executed position within the run's goal tolerance of the goal,
over the position entries the goal weighs (Q or Qf nonzero; a goal that
weighs none is always reached). It is recomputed here from RUN.json and the
scenario, not read from the run's own `reached_goal` alone."""
import json

import numpy as np
import pytest

import pilqr
from pilqr_support import SHIPPED, run_cli, scenario


@pytest.mark.parametrize("name", SHIPPED)
def test_closed_loop_reaches_every_goal(name, tmp_path):
    out = tmp_path / f"{name}.run.json"
    p = run_cli("mpc", scenario(name), "-o", out, "--no-plans")
    assert p.returncode == 0, p.stdout + p.stderr
    run = json.loads(out.read_text())
    assert run["failed_steps"] == 0
    game = pilqr.load_scenario(scenario(name))
    tolerance = game.mpc_defaults["goal_tolerance"] or 0.1  # pilqr mpc's default (docs/mpc.md)
    for i, agent in enumerate(run["agents"]):
        spec = game.agent(i)
        weighed = [d for d in range(spec["position_dim"])
                   if np.diag(np.asarray(spec["Q"]))[d] > 0 or np.diag(np.asarray(spec["Qf"]))[d] > 0]
        final = np.asarray(agent["states"][-1])[weighed]
        goal = np.asarray(spec["goal"])[weighed]
        assert np.linalg.norm(final - goal) <= tolerance, f"{agent['name']} ends {np.linalg.norm(final - goal):.3f} m from its goal"
        assert run["reached_goal"][agent["name"]] is True
