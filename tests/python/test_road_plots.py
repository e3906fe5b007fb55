# SPDX-License-Identifier: BSD-3-Clause
"""The plots of a scene on lanes: a scenario's map lanes (bounds solid, centre
lines dashed, at the map's coordinates), polygon constraints filled, the
vehicles' rectangles at a few knots where they have a footprint, and a long
road's panel stretched so that the road stays readable."""
import json
import math

import numpy as np
import yaml

from pilqr_support import run_cli, run_plot

from pilqr import figures
from pilqr import _road_drawing as road

SCENARIO = """
name: lanes
dt: 0.5
horizon: 4
map:
  lanes:
    - id: a
      left: [[0, 3.5], [20, 3.5], [40, 5]]
      right: [[0, 0], [20, 0], [40, 1.5]]
      successors: [b]
    - id: b
      centre: [[40, 3.25], [60, 4.0], [80, 8.0]]
      width: 3.5
agents:
  - name: car
    dynamics: unicycle
    x0: [2, 1.75, 0, 8]
    goal: [30, 1.75, 0, 8]
    Q: [0, 1, 0, 1]
    R: [1, 1]
    route: [a, b]
    costs:
      - {type: road, length: 4.5, width: 1.8, margin: 0.1}
  - name: bike
    dynamics: unicycle
    x0: [2, -5, 0, 3]
    goal: [10, -5, 0, 3]
    Q: [0, 1, 0, 1]
    R: [1, 1]
constraints:
  - {type: polygon_obstacle, agents: [car], points: [[24, -3], [28, -3], [28, -1], [24, -1]], radius: 0.5}
"""


def states(x0, speed, turn, n=5, dt=0.5):
    """A unicycle path: constant speed, constant yaw rate."""
    out = [list(x0)]
    for _ in range(n - 1):
        px, py, th, v = out[-1]
        out.append([px + dt * v * math.cos(th), py + dt * v * math.sin(th), th + dt * turn, v])
    return out


def result_file(tmp_path):
    doc = {"scenario": "lanes", "dt": 0.5, "horizon": 4, "status": "converged", "iterations": 3,
           "agents": [{"name": "car", "dynamics": "unicycle", "states": states([2, 1.75, 0, 8], 8, 0.05),
                       "controls": [[0.05, 0]] * 4},
                      {"name": "bike", "dynamics": "unicycle", "states": states([2, -5, 0, 3], 3, 0.0),
                       "controls": [[0, 0]] * 4}]}
    path = tmp_path / "r.json"
    path.write_text(json.dumps(doc))
    return path, doc


def with_gid(ax, gid):
    return [a for a in ax.get_children() if a.get_gid() == gid]


def test_lanes_and_footprints_are_drawn_at_the_maps_coordinates(tmp_path):
    (tmp_path / "s.yaml").write_text(SCENARIO)
    path, doc = result_file(tmp_path)
    fig = figures.trajectories(str(path), str(tmp_path / "s.yaml"))
    ax = fig.axes[0]
    lanes = yaml.safe_load(SCENARIO)["map"]["lanes"]

    bounds = with_gid(ax, road.LANE_BOUND_GID)
    centres = with_gid(ax, road.LANE_CENTRE_GID)
    assert len(bounds) == 2 * len(lanes) and len(centres) == len(lanes)
    assert all(line.get_linestyle() == "-" for line in bounds)
    assert all(line.get_linestyle() == "--" for line in centres)
    drawn = [line.get_xydata() for line in bounds]
    # Lane a: its own bounds, and its centre the midpoints (as the loader makes it).
    np.testing.assert_array_equal(drawn[0], np.array(lanes[0]["left"], dtype=float))
    np.testing.assert_array_equal(drawn[1], np.array(lanes[0]["right"], dtype=float))
    np.testing.assert_allclose(centres[0].get_xydata(),
                               0.5 * (np.array(lanes[0]["left"], float) + np.array(lanes[0]["right"], float)))
    # Lane b: its centre line as given, the bounds 1.75 m to either side (at the bend, along the mean normal).
    c = np.array(lanes[1]["centre"], dtype=float)
    np.testing.assert_array_equal(centres[1].get_xydata(), c)
    for bound, side in ((drawn[2], 1.0), (drawn[3], -1.0)):
        for k in (0, 2):  # the ends: square to their segment
            seg = c[1] - c[0] if k == 0 else c[2] - c[1]
            normal = np.array([-seg[1], seg[0]]) / np.linalg.norm(seg)
            np.testing.assert_allclose(bound[k], c[k] + side * 1.75 * normal, atol=1e-12)
        # Away from the ends the bound keeps the lane's half width from both segments' lines.
        for seg_start, seg_end in ((c[0], c[1]), (c[1], c[2])):
            d = seg_end - seg_start
            normal = np.array([-d[1], d[0]]) / np.linalg.norm(d)
            assert abs((bound[1] - seg_start) @ normal - side * 1.75) < 1e-9

    # The car has a footprint (its road term): its rectangle at 4 knots, 0 to the end; the bike none.
    patches = with_gid(ax, road.FOOTPRINT_GID)
    assert len(patches) == 4
    car = np.array(doc["agents"][0]["states"])
    for patch, k in zip(patches, (0, 1, 3, 4)):
        corners = patch.get_xy()[:4]
        np.testing.assert_allclose(corners.mean(axis=0), car[k, :2], atol=1e-12)
        length_axis = corners[0] - corners[1]
        width_axis = corners[0] - corners[3]
        assert abs(np.linalg.norm(length_axis) - 4.5) < 1e-12 and abs(np.linalg.norm(width_axis) - 1.8) < 1e-12
        assert abs(math.atan2(length_axis[1], length_axis[0]) - car[k, 2]) < 1e-12

    # The polygon constraint is a filled region at its points.
    regions = [p for p in with_gid(ax, "pilqr-obstacle") if p.get_fill()]
    assert len(regions) == 1
    np.testing.assert_array_equal(regions[0].get_xy()[:4], np.array([[24, -3], [28, -3], [28, -1], [24, -1]], float))


def test_footprints_from_a_results_commonroad_block_without_a_scenario(tmp_path):
    path, doc = result_file(tmp_path)
    doc["commonroad"] = {"t0": 0, "dt": 0.5, "agents": {"bike": {"length": 2.0, "width": 0.7}}}
    path.write_text(json.dumps(doc))
    fig = figures.trajectories(str(path))
    patches = with_gid(fig.axes[0], road.FOOTPRINT_GID)
    assert len(patches) == 4
    first = patches[0].get_xy()[:4]
    assert abs(np.linalg.norm(first[0] - first[1]) - 2.0) < 1e-12
    assert not with_gid(fig.axes[0], road.LANE_BOUND_GID), "no scenario: no lanes"


def road_height_pixels(fig, ax, lane_y):
    fig.canvas.draw()
    (x0, y0), (x1, y1) = ax.transData.transform([(0.0, min(lane_y)), (0.0, max(lane_y))])
    return abs(y1 - y0)


def test_a_long_road_stays_readable(tmp_path):
    doc = yaml.safe_load(SCENARIO)
    doc["map"]["lanes"] = [{"id": "long", "left": [[0, 7], [400, 7]], "right": [[0, 0], [400, 0]]}]
    doc["agents"][0]["route"] = ["long"]
    doc["agents"][1]["x0"][1] = doc["agents"][1]["goal"][1] = 5.0
    doc.pop("constraints")
    scenario = tmp_path / "long.yaml"
    scenario.write_text(yaml.safe_dump(doc))
    path, result = result_file(tmp_path)
    result["agents"][0]["states"] = states([2, 1.75, 0, 90], 90, 0.0)
    result["agents"][1]["states"] = states([2, 5.0, 0, 3], 3, 0.0)
    path.write_text(json.dumps(result))

    fig = figures.trajectories(str(path), str(scenario), size=(1000, 800))
    ax = fig.axes[0]
    height = road_height_pixels(fig, ax, [0, 7])
    # At equal scales 400 m across ~850 px leave the 7 m road ~15 px high; stretched it takes a quarter of the panel.
    assert height > 0.15 * 800, height
    assert ax.get_aspect() > 5
    assert "y drawn" in ax.get_title()

    # A square scene keeps equal scales.
    (tmp_path / "s.yaml").write_text(SCENARIO)
    path, _ = result_file(tmp_path)
    fig = figures.trajectories(str(path), str(tmp_path / "s.yaml"))
    assert fig.axes[0].get_aspect() == 1.0
    assert "drawn" not in fig.axes[0].get_title()


def test_mpc_panels_draw_the_lanes_and_each_footprint_at_the_panels_time(tmp_path):
    # mpc's goal test reads the weighed position entries only: weigh x too, or the car (at its goal's y)
    # has arrived at the start and the run has one step.
    (tmp_path / "s.yaml").write_text(SCENARIO.replace("Q: [0, 1, 0, 1]", "Q: [0.1, 1, 0, 1]"))
    p = run_cli("mpc", str(tmp_path / "s.yaml"), "-o", str(tmp_path / "run.json"), "--duration", "1", "-q")
    assert p.returncode in (0, 1), p.stderr  # 1: a goal not reached within the second, the run is written
    fig = figures.mpc_snapshots(str(tmp_path / "run.json"), str(tmp_path / "s.yaml"), snapshots=2)
    run = json.loads((tmp_path / "run.json").read_text())
    car = np.array(next(a for a in run["agents"] if a["name"] == "car")["states"])
    steps = len(car) - 1
    at = sorted(set(np.linspace(0, max(steps - 1, 0), 2).round().astype(int).tolist()))
    panels = [ax for ax in fig.axes if with_gid(ax, road.LANE_BOUND_GID)]
    assert len(panels) == len(at) == 2
    for ax, k in zip(panels, at):
        assert len(with_gid(ax, road.LANE_BOUND_GID)) == 4
        (patch,) = with_gid(ax, road.FOOTPRINT_GID)  # the car alone has a footprint, at the panel's step
        np.testing.assert_allclose(patch.get_xy()[:4].mean(axis=0), car[k, :2], atol=1e-12)


def test_plot_command_writes_a_road_picture(tmp_path):
    (tmp_path / "s.yaml").write_text(SCENARIO)
    path, _ = result_file(tmp_path)
    p = run_plot("trajectories", str(path), "--scenario", str(tmp_path / "s.yaml"), "-o", str(tmp_path / "r.png"))
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "r.png").stat().st_size > 1000
