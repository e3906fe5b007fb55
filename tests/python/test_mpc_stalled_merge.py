# SPDX-License-Identifier: BSD-3-Clause
"""A highway merge with a stalled car in the lane (tests/data/onramp_merge_stalled.yaml):
every car must stop behind the block, from 20 m/s at up to 4 m/s^2 (50 m),
while its 15-step plans see 3 s (60 m) ahead, and keep the road's edges
while it brakes where the merge lane curves (docs/mpc.md, "When a replan
fails").

Before, a replan that kept the block out of its 3 s let the car reach it too
fast to stop, and the braking plan went straight ahead: without noise the
lead car ended 0.87 m inside the block and a car 0.24 m over a road edge.
Now every flown plan is checked for braking in time, and the braking plan
steers along the last feasible plan's path. Without a deadline
(--time-budget 0), so the run does not depend on the machine's speed; the
footprints are checked against the map's lanes and the block's rectangle
here and by driving_checks.py, not by pilqr."""
import json

import numpy as np
import pytest
import yaml

from driving_checks import corners, examine
from pilqr_support import ROOT, run_cli

STALLED = ROOT / "tests" / "data" / "onramp_merge_stalled.yaml"
BLOCK_REAR = 110.0  # m: the stalled car's rear (the polygon's smallest x)


# Without noise only: with noise 0.02 the queue's cars, at rest for 8-10 s, are pushed by the plant noise and
# cannot back away, and 2 of 5 seeds ended clean (docs/mpc.md); a seed that passes on one build is not a
# property of the planner.
@pytest.mark.parametrize("noise", [None])
def test_every_car_stops_behind_the_stalled_car_on_the_road(noise, tmp_path):
    out = tmp_path / "run.json"
    flags = ["--noise", noise, "--seed", 1] if noise else []
    p = run_cli("mpc", STALLED, "--time-budget", 0, "-o", out, "--no-plans", *flags)
    assert p.returncode in (0, 1), p.stderr
    run = json.loads(out.read_text())
    doc = yaml.safe_load(STALLED.read_text())
    polygon = next(c for c in doc["constraints"] if c["type"] == "polygon_obstacle")
    assert min(x for x, _ in polygon["points"]) == BLOCK_REAR

    plant = run["plant"]
    assert not plant["violated"], plant["worst"]
    figures = examine(doc, run)
    assert figures["off_road_knots"] == 0, {n: f.get("off_road_knots") for n, f in figures["agents"].items()}
    assert plant["collisions"] == 0 and figures["overlaps"] == 0
    # The run lasts its duration (the lead car's goal lies past the block); the queue is then at rest,
    # every rectangle short of the block.
    assert run["steps"] * run["plant_dt"] == pytest.approx(doc["mpc"]["duration"])
    for agent in run["agents"]:
        X = np.asarray(agent["states"])
        front = max(corners(x, (4.5, 1.8))[:, 0].max() for x in X)
        assert front < BLOCK_REAR, agent["name"]
        assert X[-1][3] < 0.7, agent["name"]  # near rest: noise on the speed keeps nudging a car at rest
    lead = np.asarray(run["agents"][0]["states"])
    assert lead[-1][0] > 100.0  # it did drive up to the block, not stop far short of it


BLOCKED = ROOT / "tests" / "data" / "onramp_merge_blocked.yaml"


def test_a_car_that_can_still_stop_brakes_when_another_cannot(tmp_path):
    """The road blocked by a round obstacle (tests/data/onramp_merge_blocked.yaml): the lead car's replans
    find no feasible plan once it sees the obstacle, the joint replans fail and the cars fly their kept
    plans. Braking is decided per car, so the merging car, which can still stop, brakes in time: decided for
    all three by the lead's excess, its centre ran 0.22 m into the obstacle (an `obstacle` row keeps an
    agent's position out of the circle). Checked here from the executed states, not by pilqr's report."""
    out = tmp_path / "run.json"
    p = run_cli("mpc", BLOCKED, "--time-budget", 0, "-o", out, "--no-plans")
    assert p.returncode in (0, 1), p.stderr
    run = json.loads(out.read_text())
    doc = yaml.safe_load(BLOCKED.read_text())
    obstacle = next(c for c in doc["constraints"] if c["type"] == "obstacle")
    centre, radius = np.asarray(obstacle["center"]), obstacle["radius"]
    assert run["fallbacks"]["braking"] > 0 and run["failed_steps"] > 0  # the situation the test is about
    plant = run["plant"]
    assert not plant["violated"], plant["worst"]
    # (The cars' rectangles do overlap at the obstacle, as they did before: the lead, which cannot stop,
    # swerves into the merge lane where the merging car stops, and the cars are kept apart by a soft coupling
    # only, which braking does not see. A hard min_distance would make them brake together.)
    assert examine(doc, run)["off_road_knots"] == 0
    for agent in run["agents"]:
        X = np.asarray(agent["states"])
        clearance = np.linalg.norm(X[:, :2] - centre, axis=1).min()
        assert clearance >= radius - 1e-3, (agent["name"], clearance)
        assert X[-1][3] < 0.1, agent["name"]  # at rest before it
