# SPDX-License-Identifier: BSD-3-Clause
"""The issue's outside check (scripts/commonroad_audit.py, plain xml.etree)
and the scenes scripts/commonroad_derive.py makes: the checker itself finds
what it must (a result driven off the road, two rectangles on each other,
the recording's own errors), a scene written in the other format version or
with every id renumbered and its lanelets reordered imports and solves to
the same plans, a scene imported at a step after its planning problem's
start plans without collisions, an exported solution keeps CommonRoad's
conventions, and `pilqr mpc` keeps the scene's origin in RUN.json."""
import json
import math
import sys
import xml.etree.ElementTree as ET

import pytest

from pilqr_support import ROOT, run_cli

sys.path.insert(0, str(ROOT / "scripts"))
import commonroad_audit as audit  # noqa: E402
import commonroad_derive as derive  # noqa: E402

DATA = ROOT / "tests" / "data" / "commonroad"
ZAM, FRA, US101 = DATA / "ZAM_Tutorial-1_2_T-1.xml", DATA / "FRA_Anglet-1_1_T-1.xml", DATA / "USA_US101-3_3_T-1.xml"


def recorded_result(scene, t0=0, knots=30, move=None):
    """Every dynamic obstacle driven along its recording (unicycle states), optionally moved."""
    agents = []
    for oid, o in scene.obstacles.items():
        if o["static"] or t0 not in o["states"]:
            continue
        states = []
        for k in range(knots + 1):
            x, y, th, v = o["states"].get(t0 + k, o["states"][max(o["states"])])
            if move:
                x, y = move(oid, k, x, y)
            states.append([x, y, th, v or 0.0])
        agents.append({"name": f"{o['type']}_{oid}", "dynamics": "unicycle", "states": states})
    return {"dt": scene.dt, "agents": agents}


def test_the_checker_sees_the_recording_as_it_is():
    scene = audit.Scene(US101)
    c = audit.check(scene, recorded_result(scene), 0, 3.0)
    assert c["compared"] == 12 and c["ade_plan"] == 0.0 and c["ade_cv"] > 1.0
    assert c["off_road"] == 0 and c["knots"] == 12 * 31
    assert c["overlaps"] == [] and c["errors"] == []


def test_the_checker_finds_a_car_off_the_road_and_two_on_each_other():
    scene = audit.Scene(US101)
    first, second = sorted(scene.obstacles)[:2]
    p = scene.obstacles[second]["states"]

    def move(oid, k, x, y):
        if oid == first and k >= 20:
            return x + 200.0, y + 200.0  # far off every lanelet
        if oid == first and k == 10:
            return p[10][0] + 0.5, p[10][1]  # onto the other car
        return x, y

    c = audit.check(scene, recorded_result(scene, move=move), 0, 3.0)
    assert c["off_road"] == 11
    assert [(a, b, k) for a, b, k in c["overlaps"]] == [
        (f"car_{first}", f"car_{second}", 10)] or [(a, b, k) for a, b, k in c["overlaps"]] == [
        (f"car_{second}", f"car_{first}", 10)]
    assert c["ade_plan"] > 0.0


def test_the_checker_names_an_agent_of_the_wrong_type():
    scene = audit.Scene(ZAM)
    r = recorded_result(scene)
    r["agents"][0]["name"] = "truck_" + r["agents"][0]["name"].split("_")[1]
    assert any("is a car" in e for e in audit.check(scene, r, 0, 3.0)["errors"])


def test_overlap_by_separating_axes():
    a = audit.rectangle(0, 0, 0, 4, 2)
    assert audit.overlap(a, audit.rectangle(3.9, 0, 0, 4, 2))
    assert not audit.overlap(a, audit.rectangle(4.1, 0, 0, 4, 2))
    # Turned 45 degrees: the corner reaches 2.83 m from its centre along x.
    assert audit.overlap(a, audit.rectangle(2 + 2.0, 0, math.pi / 4, 2.0 * math.sqrt(2), 2.0 * math.sqrt(2)))
    assert not audit.overlap(a, audit.rectangle(2 + 2.1, 0, math.pi / 4, 2.0 * math.sqrt(2), 2.0 * math.sqrt(2)))


def solved(tmp_path, xml, name, *flags):
    yaml, result = tmp_path / f"{name}.yaml", tmp_path / f"{name}.json"
    p = run_cli("import", "commonroad", xml, "-o", yaml, "--horizon-s", "3", "-q", *flags)
    assert p.returncode == 0, p.stderr
    p = run_cli("solve", yaml, "-o", result, "-q")
    assert p.returncode == 0, p.stderr
    return json.loads(result.read_text())


@pytest.mark.parametrize("xml", [ZAM, FRA], ids=["ZAM", "FRA"])
def test_the_same_scene_written_otherwise_gives_the_same_plans(xml, tmp_path):
    root = ET.parse(xml).getroot()
    other = "2018b" if root.get("commonRoadVersion") == "2020a" else "2020a"
    converted, renumbered = tmp_path / "converted.xml", tmp_path / "renumbered.xml"
    derive.write(derive.convert(root, other), str(converted))
    derive.write(derive.renumber(root), str(renumbered))
    assert ET.parse(converted).getroot().get("commonRoadVersion") == other
    original = solved(tmp_path, xml, "original")
    # The converted file imports to the same scenario, speed limits included (2018b's <speedLimit>, 2020a's signs),
    # but for where it came from.
    def scenario_text(name):
        return [line for line in (tmp_path / f"{name}.yaml").read_text().splitlines()
                if not line.startswith("#") and not line.strip().startswith(("file:", "version:"))]
    for name, path, rename in (("converted", converted, lambda n: n),
                               ("renumbered", renumbered,
                                lambda n: n if n == "ego" else
                                f"{n.rsplit('_', 1)[0]}_{int(n.rsplit('_', 1)[1]) - derive.OBSTACLE_OFFSET}")):
        r = solved(tmp_path, path, name)
        assert r["status"] == "converged"
        if name == "converted":
            assert scenario_text(name) == scenario_text("original")
            assert ("speed_limit:" in "\n".join(scenario_text(name))) == (xml == FRA)
        by_name = {rename(a["name"]): a["states"] for a in r["agents"]}
        assert sorted(by_name) == sorted(a["name"] for a in original["agents"])
        for a in original["agents"]:
            assert by_name[a["name"]] == a["states"], (name, a["name"])


@pytest.mark.parametrize("others", ["interactive", "recorded"])
def test_a_later_start_step_plans_without_collisions(others, tmp_path):
    # The ZAM road at t0 = 5: the planning problem starts at step 0, and car_42 changes into the ego's lane from
    # behind; an ego left at its step-0 place was run into (5 to 10 knots of overlap, the outside check found).
    r = solved(tmp_path, ZAM, "late", "--t0", "5", "--others", others)
    c = audit.check(audit.Scene(ZAM), r, 5, 3.0)
    assert r["status"] == "converged"
    assert c["overlaps"] == [] and c["off_road"] == 0 and c["errors"] == []


def test_the_audit_passes_on_a_shipped_scene(tmp_path):
    assert audit.main([str(ZAM), "--no-derived", "--t0", "0", "--out", str(tmp_path), "--json",
                       str(tmp_path / "rows.json")]) == 0
    rows = json.loads((tmp_path / "rows.json").read_text())
    assert [(r["t0"], r["others"], r["ok"]) for r in rows] == [(0, "interactive", True), (0, "recorded", True)]


def test_mpc_keeps_the_scenes_origin(tmp_path):
    yaml, run = tmp_path / "zam.yaml", tmp_path / "zam.run.json"
    p = run_cli("import", "commonroad", ZAM, "-o", yaml, "--horizon-s", "2", "--t0", "5", "--others", "recorded", "-q")
    assert p.returncode == 0, p.stderr
    p = run_cli("mpc", yaml, "-o", run, "--duration", "0.3", "--no-plans", "-q")
    assert p.returncode in (0, 1), p.stderr
    origin = json.loads(run.read_text())["commonroad"]
    assert origin["t0"] == 5 and origin["benchmark_id"] == "ZAM_Tutorial-1_1_T-1" and origin["version"] == "2020a"
    assert origin["others"] == "recorded" and origin["agents"]["ego"]["planning_problem"] == 100


@pytest.mark.parametrize("xml", [ZAM, US101], ids=["ZAM", "US101"])
def test_an_exported_solution_passes_commonroads_own_conventions(xml, tmp_path):
    # CommonRoad's solution checker (commonroad_dc) centres the vehicle type's rectangle on each state's x, y, checks
    # it against the recorded obstacles at the state's time step, and wants the first state within 0.1 (position,
    # orientation) of the planning problem's initial state; the KS model's rear axle it derives itself.
    solved(tmp_path, xml, "ego", "--others", "recorded")
    solution = tmp_path / "solution.xml"
    p = run_cli("export", "commonroad", tmp_path / "ego.json", "--agent", "ego", "-o", solution)
    assert p.returncode == 0, p.stderr
    states = ET.parse(solution).getroot().find("ksTrajectory").findall("ksState")
    start = ET.parse(xml).getroot().find("planningProblem/initialState")
    assert abs(float(states[0].findtext("x")) - float(start.findtext("position/point/x"))) <= 0.1
    assert abs(float(states[0].findtext("y")) - float(start.findtext("position/point/y"))) <= 0.1
    assert abs(float(states[0].findtext("orientation")) - float(start.findtext("orientation/exact"))) <= 0.1
    scene = audit.Scene(xml)
    for s in states:
        step = int(s.findtext("time"))
        ego = audit.rectangle(float(s.findtext("x")), float(s.findtext("y")), float(s.findtext("orientation")),
                              audit.EGO_LENGTH, audit.EGO_WIDTH)
        assert scene.on_road((float(s.findtext("x")), float(s.findtext("y")))), step
        for oid, o in scene.obstacles.items():
            pose = scene.pose(oid, step)
            if pose is not None:
                assert not audit.overlap(ego, audit.rectangle(*pose[:3], o["length"], o["width"])), (oid, step)
