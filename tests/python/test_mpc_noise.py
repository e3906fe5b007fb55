# SPDX-License-Identifier: BSD-3-Clause
"""Closed loops with process noise keep the scenario's hard constraints in
the executed motion (docs/mpc.md, "Noise").

The highway merge with noise 0.02 (2 cm, 0.02 rad, 0.02 m/s per entry and
0.2 s step): with its road planned as the scenario gives it, the noise on
the heading turned the lead car's footprint 3.4 cm over the road's edge
(seed 6, 6 intervals). Planned with the back-off (the road's margin raised
by the back-off times its rows' gradient norm), every footprint stays on
the road. Without a deadline (--time-budget 0), so the run does not depend
on the machine; the corners are checked against the map's lanes by
driving_checks.py, not by pilqr."""
import json

import pytest
import yaml

from driving_checks import examine
from pilqr_support import run_cli, scenario


@pytest.mark.parametrize("seed", [3, 6])
def test_the_merge_with_noise_keeps_every_footprint_on_the_road(seed, tmp_path):
    out = tmp_path / "run.json"
    p = run_cli("mpc", scenario("onramp_merge"), "--noise", 0.02, "--seed", seed, "--time-budget", 0,
                "-o", out, "--no-plans")
    assert p.returncode in (0, 1), p.stderr
    run = json.loads(out.read_text())
    assert run["constraint_backoff"] == pytest.approx(0.06)
    plant = run["plant"]
    assert plant["violations"]["road"] == 0, plant["worst"]
    assert plant["max_violation"]["road"] <= plant["tolerance"]
    figures = examine(yaml.safe_load(scenario("onramp_merge").read_text()), run)
    assert figures["off_road_knots"] == 0, {n: f.get("off_road_knots") for n, f in figures["agents"].items()}
    assert plant["collisions"] == 0 and figures["overlaps"] == 0
    assert all(run["reached_goal"].values()), run["reached_goal"]


@pytest.mark.parametrize("seed", [1, 2])
def test_the_merge_with_input_noise_keeps_the_road_and_reaches_its_goals(seed, tmp_path):
    """--noise-model input: 0.02 rad of steering and 0.02 m/s^2 per step, within the control bounds. One
    step's steering at 20 m/s moves a car about 6 cm sideways, so the back-off is about 0.18 m, not 0.06."""
    out = tmp_path / "run.json"
    p = run_cli("mpc", scenario("onramp_merge"), "--noise", 0.02, "--noise-model", "input", "--seed", seed,
                "--time-budget", 0, "-o", out, "--no-plans")
    assert p.returncode in (0, 1), p.stderr
    run = json.loads(out.read_text())
    assert run["noise"] == {"std": 0.02, "model": "input"}
    assert 0.1 < run["constraint_backoff"] < 0.3
    plant = run["plant"]
    assert not plant["violated"], plant["worst"]
    figures = examine(yaml.safe_load(scenario("onramp_merge").read_text()), run)
    assert figures["off_road_knots"] == 0, {n: f.get("off_road_knots") for n, f in figures["agents"].items()}
    assert plant["collisions"] == 0 and figures["overlaps"] == 0
    assert all(run["reached_goal"].values()), run["reached_goal"]
