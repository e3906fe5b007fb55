# SPDX-License-Identifier: BSD-3-Clause
"""Every shipped driving scenario is drivable in closed loop and its
equilibrium is certified (issue "Roads and real traffic", part 8).

For each scenario of DRIVING (the three built on lanes and the drivable
variant of the paper's intersection; intersection3.yaml stays as the paper
has it): `pilqr solve --verify` converges with the Nash certificate holding;
`pilqr mpc`, with the scenario's settings and with small process noise,
keeps every vehicle's |longitudinal a| and |lateral a| within 4 m/s^2, its
speed at or above 0, every footprint corner on the map's lanes and no two
footprints overlapping (for the scenarios with a map and footprints;
intersection3_limits has neither, and its hard 2 m separation is the plant
report's collision test), and reaches every goal (over the position entries
each goal weighs). The figures are recomputed from RUN.json and the scenario
file by driving_checks.py (not pilqr), and must match the run's own plant
report."""
import json

import pytest
import yaml

from driving_checks import LIMIT_LATERAL, LIMIT_LONGITUDINAL, examine
from pilqr_support import SCENARIOS, run_cli, scenario

DRIVING = ["intersection3_limits", "left_turn_pedestrian", "onramp_merge", "roundabout_entry"]
# Small process noise: per state entry and plant step (docs/mpc.md), 1 cm and 0.01 rad, 0.01 m/s.
NOISE = 0.01
# A noisy run's speed is the measured one: the noise itself moves it below 0 by about its size.
NOISE_FLOOR = 5 * NOISE
LIMIT_SLACK = 1e-6  # the model's accelerations at a bound, to rounding
# A noisy run's accelerations are the model's at the measured states: a vehicle planned at its bounds
# (intersection3_limits: v <= 4 m/s, |omega| <= 1 rad/s, so v omega <= 4 exactly) is over by what the noise adds
# to its speed, up to about 5 sigma times |omega|.
NOISY_SLACK = 5 * NOISE * 1.0


def load(name):
    return yaml.safe_load(scenario(name).read_text())


def test_every_scenario_with_a_map_is_a_driving_scenario():
    with_map = sorted(p.stem for p in SCENARIOS.glob("*.yaml") if "map" in yaml.safe_load(p.read_text()))
    assert set(with_map) <= set(DRIVING), with_map
    assert len(with_map) == 3


@pytest.mark.parametrize("name", DRIVING)
def test_solve_is_a_certified_equilibrium(name, tmp_path):
    out = tmp_path / "r.json"
    p = run_cli("solve", scenario(name), "--verify", "-o", out, "-q")
    assert p.returncode == 0, p.stderr
    result = json.loads(out.read_text())
    assert result["status"] == "converged"
    assert result["nash"]["holds"] is True and result["nash"]["max_gap"] <= result["nash"]["tolerance"]


@pytest.mark.parametrize("noise", [0.0, NOISE], ids=["exact", "noisy"])
@pytest.mark.parametrize("name", DRIVING)
def test_closed_loop_is_drivable(name, noise, tmp_path):
    out = tmp_path / "run.json"
    p = run_cli("mpc", scenario(name), "-o", out, "--no-plans", "--noise", noise, "--seed", 1)
    run = json.loads(out.read_text())
    doc = load(name)
    figures = examine(doc, run)
    plant = run["plant"]
    assert plant["collisions"] == 0 and figures["overlaps"] == 0, (plant["collisions"], figures["overlaps"])
    assert figures["off_road_knots"] == 0, {n: f.get("off_road_knots") for n, f in figures["agents"].items()}
    floor = -NOISE_FLOOR if noise else -1e-9
    slack = NOISY_SLACK if noise else LIMIT_SLACK
    for agent in doc["agents"]:
        name_i, f = agent["name"], figures["agents"][agent["name"]]
        assert f["longitudinal"] <= LIMIT_LONGITUDINAL + slack, (name_i, f)
        assert f["lateral"] <= LIMIT_LATERAL + slack, (name_i, f)
        assert f["min_speed"] >= floor, (name_i, f)
        # The run's own report says the same.
        assert plant["peak_longitudinal_acceleration"][name_i] == pytest.approx(f["longitudinal"], abs=1e-9)
        assert plant["peak_lateral_acceleration"][name_i] == pytest.approx(f["lateral"], abs=1e-9)
        tolerance = (doc.get("mpc") or {}).get("goal_tolerance", 0.1)
        assert f["goal_error"] <= tolerance, (name_i, f)
        assert run["reached_goal"][name_i] is True
    if not noise:
        # Every hard constraint and bound held (with noise, a state bound the plan rides, such as
        # intersection3_limits' v <= 4 m/s, is crossed by the noise itself).
        assert not plant["violated"], plant["worst"]
        assert run["failed_steps"] == 0
        assert p.returncode == 0, p.stdout + p.stderr
    # The summary prints the peaks beside each other.
    assert "peak acceleration longitudinal / lateral (m/s^2):" in p.stderr + p.stdout
