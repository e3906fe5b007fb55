# SPDX-License-Identifier: BSD-3-Clause
"""pilqr.mpc's initial plan and constraint back-off, with the CLI's defaults:
the plan solved at rest before the first step (initial_plan, initial_time_budget,
as `pilqr mpc` and its --no-initial-plan / --initial-time-budget) and the
hard constraints planned tighter for noise (constraint_backoff: 3 x noise)."""
import json

import numpy as np
import pytest
import yaml

from pilqr_support import pilqr, run_cli, scenario

SWAP = pilqr.load_scenario(scenario("quad_swap"))


def test_the_initial_plan_is_on_by_default_and_the_first_replan_continues_it(tmp_path):
    run = pilqr.mpc(SWAP, duration=1.0)
    assert run.initial_plan["status"] == "converged" and run.initial_plan["iterations"] > 0
    assert run.initial_plan["fallback"] == "none"
    assert run.iterations[0] == 0  # the first update from the same state and time is that plan
    # The CLI's default does the same: one initial plan of as many iterations.
    out = tmp_path / "swap.run.json"
    run_cli("mpc", scenario("quad_swap"), "--duration", "1", "-q", "-o", out)
    doc = json.loads(out.read_text())
    assert doc["initial_plan"]["iterations"] == run.initial_plan["iterations"]
    assert pilqr.load_run(out).initial_plan["iterations"] == run.initial_plan["iterations"]


def test_without_the_initial_plan_the_first_replan_starts_from_zero_controls():
    run = pilqr.mpc(SWAP, duration=1.0, initial_plan=False)
    assert run.initial_plan is None
    assert run.iterations[0] > 0


def test_the_initial_plan_has_its_own_budget():
    run = pilqr.mpc(SWAP, duration=0.5, initial_time_budget=1e-12)  # gone by the first check
    assert run.initial_plan["status"] == "time_budget"
    for bad in (-1.0, float("nan"), "soon"):
        with pytest.raises(ValueError, match="initial_time_budget"):
            pilqr.mpc(SWAP, duration=0.5, initial_time_budget=bad)
    with pytest.raises(ValueError, match="initial_plan"):
        pilqr.mpc(SWAP, duration=0.5, initial_plan="yes")


def test_the_constraint_backoff_follows_the_noise_unless_given():
    game = pilqr.load_scenario(scenario("quad_swap_obstacle"))
    assert pilqr.mpc(game, duration=0.5).constraint_backoff == 0.0
    assert pilqr.mpc(game, duration=0.5, noise=0.02).constraint_backoff == pytest.approx(0.06)
    assert pilqr.mpc(game, duration=0.5, noise=0.02, constraint_backoff=0.0).constraint_backoff == 0.0
    with pytest.raises(ValueError, match="constraint_backoff"):
        pilqr.mpc(game, duration=0.5, constraint_backoff=-0.1)
    with pytest.raises(ValueError, match="constraint_backoff"):
        pilqr.Planner(game, constraint_backoff=-0.1)


def test_the_cli_writes_the_backoff_it_used(tmp_path):
    """pilqr mpc: RUN.json says the back-off (3 x --noise unless --constraint-backoff), read back by pilqr.MpcRun."""
    runs = {}
    for name, flags in {"default": ["--noise", "0.02"], "given": ["--noise", "0.02", "--constraint-backoff", "0.01"],
                        "none": []}.items():
        out = tmp_path / f"{name}.json"
        done = run_cli("mpc", scenario("quad_swap"), "--duration", "0.4", "-q", "-o", str(out), *flags)
        assert done.returncode in (0, 1), done.stderr  # 1: a run this short ends short of the goals
        runs[name] = json.loads(out.read_text())["constraint_backoff"]
    assert pilqr.load_run(tmp_path / "given.json").constraint_backoff == 0.01
    assert runs == {"default": pytest.approx(0.06), "given": 0.01, "none": 0.0}
    bad = run_cli("mpc", scenario("quad_swap"), "--constraint-backoff", "-1")
    assert bad.returncode == 2 and "--constraint-backoff" in bad.stderr


def test_the_noise_model_is_a_keyword_a_scenario_default_and_in_the_run(tmp_path):
    """noise_model="input" disturbs the controls: the unicycles hold their goals, the back-off is one step's
    effect in position, and the run (native and RUN.json) says where the noise entered."""
    game = pilqr.load_scenario(scenario("intersection3"))
    run = pilqr.mpc(game, noise=0.02, noise_model="input", duration=15.0, record_plans=False)
    assert run.noise == {"std": 0.02, "model": "input"}
    assert 0.0 < run.constraint_backoff < 0.01
    assert all(run.reached_goal.values()), run.reached_goal
    assert pilqr.mpc(game, noise=0.02, duration=0.3).noise == {"std": 0.02, "model": "state"}
    with pytest.raises(ValueError, match="noise_model"):
        pilqr.mpc(game, noise=0.02, noise_model="wind")
    doc = yaml.safe_load(scenario("quad_swap").read_text())
    doc.setdefault("mpc", {})["noise_model"] = "input"
    path = tmp_path / "swap.yaml"
    path.write_text(yaml.safe_dump(doc))
    assert pilqr.load_scenario(path).mpc_defaults["noise_model"] == "input"
    assert pilqr.mpc(path, noise=0.02, duration=0.3).noise["model"] == "input"
    out = tmp_path / "swap.run.json"
    run_cli("mpc", path, "--noise", "0.02", "--duration", "0.3", "-q", "-o", out)
    assert pilqr.load_run(out).noise == {"std": 0.02, "model": "input"}


def test_noise_scale_sets_each_entrys_share_and_round_trips(tmp_path):
    """An agent's noise_scale multiplies the plant noise entry by entry: factors of 0 leave that agent's motion
    as without noise, while the others' noise stays the seed's; game_to_dict writes the factors back."""
    doc = yaml.safe_load(scenario("intersection3").read_text())
    doc["agents"][0]["noise_scale"] = {"input": [0.0, 0.0], "state": [0.0, 0.0, 0.0, 0.0]}
    quiet_first = pilqr.game_from_dict(doc)
    again = pilqr.game_to_dict(quiet_first)
    assert again["agents"][0]["noise_scale"] == {"state": [0.0] * 4, "input": [0.0, 0.0]}
    assert "noise_scale" not in again["agents"][1]
    for model in ("input", "state"):
        clean = pilqr.mpc(quiet_first, duration=1.0, record_plans=False)
        noisy = pilqr.mpc(quiet_first, noise=0.05, noise_model=model, seed=3, duration=1.0, record_plans=False)
        plain = pilqr.mpc(pilqr.load_scenario(scenario("intersection3")), noise=0.05, noise_model=model, seed=3,
                          duration=1.0, record_plans=False)
        # The first car alone is not disturbed: its first plant step is the noise-free one.
        np.testing.assert_array_equal(noisy.agents[0].states[1], clean.agents[0].states[1])
        # The second car's first step carries the same draws as in the scenario without factors.
        np.testing.assert_array_equal(noisy.agents[1].states[1], plain.agents[1].states[1])
        assert not np.array_equal(noisy.agents[1].states[1], clean.agents[1].states[1])
    doc["agents"][0]["noise_scale"] = {"input": [1.0]}
    with pytest.raises(pilqr.InputError, match=r"agents\[0\]\.noise_scale\.input: has 1 entries"):
        pilqr.game_from_dict(doc)
