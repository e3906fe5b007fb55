#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""The issue's own check of `pilqr import commonroad` + `pilqr solve`, by an
outside reader of the XML (docs/commonroad.md, "The audit"):

    scripts/commonroad_audit.py [--cli build/pilqr] [--t0 0,5,10] [--others interactive,recorded]
                                [--horizon-s 3] [--no-derived] [--per-agent] [--out DIR] [SCENE.xml ...]

For every scene (default: the shipped ones, and the scenes
scripts/commonroad_derive.py makes of each: the other format version, ids
renumbered with the lanelets reordered, the ego moved to another lanelet;
and US-101 tiled to 25 road users), every start step t0 and both `--others`
modes: `pilqr import commonroad SCENE --horizon-s H --t0 T0 --others M`,
`pilqr solve`, then, reading nothing of pilqr but the result's states:

- every agent named `<type>_<id>` against its recorded obstacle (the type
  must be the obstacle's): ADE over 0 < t <= H of the plan and of constant
  velocity from the recorded state at t0, their ratio (mean over agents);
- every knot's centre inside the union of the lanelet polygons (left bound,
  then the right bound backwards; within 1e-6 m of an edge is inside);
- every pair of vehicle rectangles at every knot (separating axes) for
  overlap; a pair whose recordings overlap at that step is not counted. With
  `--others recorded` the ego against every recorded road user at its
  recorded pose. The ego is CommonRoad's vehicle type 2 (4.508 x 1.61 m).

A scene derived by format or by numbering must give the original's
potential (`same`). Exit code 0 when every run converged with no knot off
the road and no new overlap, 1 otherwise (the ADE ratio is reported, not
judged)."""
from __future__ import annotations

import argparse
import json
import math
import pathlib
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import commonroad_derive as derive  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
SCENES = ["USA_US101-3_3_T-1.xml", "FRA_Anglet-1_1_T-1.xml", "ZAM_Tutorial-1_2_T-1.xml"]
EGO_LENGTH, EGO_WIDTH = 4.508, 1.61  # CommonRoad vehicle type 2 (BMW 320i)
ON_EDGE = 1e-6


# --- the outside reader -----------------------------------------------------------------------------------


def _point(e):
    return float(e.findtext("x")), float(e.findtext("y"))


def _value(e, path):
    """An <exact> value, or the midpoint of an interval; None when absent."""
    v = e.find(path)
    if v is None:
        return None
    if v.findtext("exact") is not None:
        return float(v.findtext("exact"))
    if v.findtext("intervalStart") is not None:
        return 0.5 * (float(v.findtext("intervalStart")) + float(v.findtext("intervalEnd")))
    return None


class Scene:
    def __init__(self, path):
        root = ET.parse(path).getroot()
        self.version = root.get("commonRoadVersion")
        self.dt = float(root.get("timeStepSize"))
        self.polygons = []
        for l in root.findall("lanelet"):
            left = [_point(p) for p in l.find("leftBound").findall("point")]
            right = [_point(p) for p in l.find("rightBound").findall("point")]
            self.polygons.append(left + right[::-1])
        self.obstacles = {}  # id: {type, length, width, static, states {step: (x, y, theta, v or None)}}
        for o in root:
            dynamic, static = derive.is_dynamic(o), derive.is_static(o)
            if not (dynamic or static):
                continue
            rect = o.find("shape/rectangle")
            circle = o.find("shape/circle")
            if rect is not None:
                length, width = float(rect.findtext("length")), float(rect.findtext("width"))
            elif circle is not None:
                length = width = 2 * float(circle.findtext("radius"))
            else:
                continue
            states = {}
            for s in [o.find("initialState")] + list(o.find("trajectory") or []):
                if s.find("position/point") is None:
                    continue  # a position given as a shape: no point to compare with
                states[round(_value(s, "time"))] = (*_point(s.find("position/point")),
                                                    _value(s, "orientation") or 0.0, _value(s, "velocity"))
            self.obstacles[int(o.get("id"))] = {"type": o.findtext("type") or o.findtext("obstacleType"),
                                                "length": length, "width": width, "static": static,
                                                "states": states}

    def last_step(self) -> int:
        """The last time step with a recorded state of a dynamic road user."""
        return max((max(o["states"]) for o in self.obstacles.values() if not o["static"] and o["states"]), default=0)

    def horizon_within(self, t0: int, horizon_s: float) -> float:
        """`horizon_s`, or less where the recording ends sooner after t0 (whole time steps)."""
        steps = min(round(horizon_s / self.dt), self.last_step() - t0)
        if steps < 1:
            raise ValueError(f"the recording ends at step {self.last_step()}, not after t0 = {t0}")
        return round(steps * self.dt, 9)

    def on_road(self, p) -> bool:
        return any(_inside(poly, p) for poly in self.polygons)

    def pose(self, oid, step):
        o = self.obstacles[oid]
        if o["static"]:
            return o["states"][min(o["states"])]
        return o["states"].get(step)


def _inside(poly, p) -> bool:
    x, y = p
    inside = False
    n = len(poly)
    for i in range(n):
        (x1, y1), (x2, y2) = poly[i], poly[(i + 1) % n]
        if _segment_distance(p, (x1, y1), (x2, y2)) <= ON_EDGE:
            return True
        if (y1 > y) != (y2 > y) and x < x1 + (y - y1) * (x2 - x1) / (y2 - y1):
            inside = not inside
    return inside


def _segment_distance(p, a, b) -> float:
    dx, dy = b[0] - a[0], b[1] - a[1]
    L2 = dx * dx + dy * dy
    t = 0.0 if L2 == 0 else max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / L2))
    return math.hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy)


def rectangle(x, y, theta, length, width):
    c, s = math.cos(theta), math.sin(theta)
    return [(x + c * a - s * b, y + s * a + c * b)
            for a, b in ((length / 2, width / 2), (-length / 2, width / 2), (-length / 2, -width / 2),
                         (length / 2, -width / 2))]


def overlap(r1, r2) -> bool:
    """Separating axes of two rectangles: they overlap when no edge normal separates them."""
    for r in (r1, r2):
        for i in range(4):
            ex, ey = r[(i + 1) % 4][0] - r[i][0], r[(i + 1) % 4][1] - r[i][1]
            nx, ny = -ey, ex
            a = [nx * q[0] + ny * q[1] for q in r1]
            b = [nx * q[0] + ny * q[1] for q in r2]
            if max(a) < min(b) or max(b) < min(a):
                return False
    return True


def check(scene: Scene, result: dict, t0: int, horizon_s: float) -> dict:
    """The outside verdict on one result."""
    dt = result["dt"]
    ratio = round(dt / scene.dt)
    if abs(ratio * scene.dt - dt) > 1e-9:
        raise SystemExit(f"the result's dt {dt} is not a multiple of the recording's {scene.dt}")
    agents = []  # (name, obstacle id or None, length, width, states)
    errors = []
    for a in result["agents"]:
        name = a["name"]
        kind, _, tail = name.rpartition("_")
        oid = int(tail) if tail.isdigit() and kind else None
        if oid is not None and oid not in scene.obstacles:
            errors.append(f"{name}: no obstacle {oid} in the scene")
            oid = None
        if oid is not None and scene.obstacles[oid]["type"] != kind:
            errors.append(f"{name}: obstacle {oid} is a {scene.obstacles[oid]['type']}")
        size = (scene.obstacles[oid]["length"], scene.obstacles[oid]["width"]) if oid is not None else (
            EGO_LENGTH, EGO_WIDTH)
        agents.append((name, oid, size[0], size[1], a["states"]))
    # Displacement errors against the recording, and constant velocity's.
    plan_ade, cv_ade, per_agent = [], [], []
    for name, oid, _, _, states in agents:
        if oid is None or t0 not in scene.obstacles[oid]["states"]:
            continue
        rec = scene.obstacles[oid]["states"]
        x0, y0, th0, v0 = rec[t0]
        if v0 is None:
            nxt = rec.get(t0 + 1)
            v0 = 0.0 if nxt is None else math.hypot(nxt[0] - x0, nxt[1] - y0) / scene.dt
        e_plan, e_cv = [], []
        for k in range(1, len(states)):
            t = k * dt
            if t > horizon_s + 1e-9 or (t0 + k * ratio) not in rec:
                break
            r = rec[t0 + k * ratio]
            e_plan.append(math.hypot(states[k][0] - r[0], states[k][1] - r[1]))
            e_cv.append(math.hypot(x0 + v0 * t * math.cos(th0) - r[0], y0 + v0 * t * math.sin(th0) - r[1]))
        if e_plan:
            plan_ade.append(sum(e_plan) / len(e_plan))
            cv_ade.append(sum(e_cv) / len(e_cv))
            per_agent.append({"name": name, "ade_plan": plan_ade[-1], "ade_cv": cv_ade[-1]})
    # Knots off the road.
    knots = off = 0
    for _, _, _, _, states in agents:
        for s in states:
            knots += 1
            off += not scene.on_road((s[0], s[1]))
    # Overlaps between the planned vehicles, and with the recorded road users that are not agents.
    planned_ids = {oid for _, oid, _, _, _ in agents if oid is not None}
    new_overlaps = []
    K = min(len(a[4]) for a in agents)
    for k in range(K):
        step = t0 + k * ratio
        rects = [rectangle(s[k][0], s[k][1], s[k][2], L, W) for _, _, L, W, s in agents]
        for i in range(len(agents)):
            for j in range(i + 1, len(agents)):
                if not overlap(rects[i], rects[j]):
                    continue
                oi, oj = agents[i][1], agents[j][1]
                pi = scene.pose(oi, step) if oi is not None else None
                pj = scene.pose(oj, step) if oj is not None else None
                if pi and pj and overlap(rectangle(*pi[:3], agents[i][2], agents[i][3]),
                                         rectangle(*pj[:3], agents[j][2], agents[j][3])):
                    continue  # the recording overlaps too
                new_overlaps.append((agents[i][0], agents[j][0], k))
        for oid, o in scene.obstacles.items():
            if oid in planned_ids:
                continue
            pose = scene.pose(oid, step)
            if pose is None:
                continue
            r = rectangle(*pose[:3], o["length"], o["width"])
            for i, (name, _, _, _, _) in enumerate(agents):
                if overlap(rects[i], r):
                    new_overlaps.append((name, f"{o['type']}_{oid} (recorded)", k))
    mean = lambda v: sum(v) / len(v) if v else None  # noqa: E731
    return {"compared": len(plan_ade), "ade_plan": mean(plan_ade), "ade_cv": mean(cv_ade),
            "ratio": (mean(plan_ade) / mean(cv_ade)) if plan_ade and mean(cv_ade) > 0 else None,
            "knots": knots, "off_road": off, "overlaps": new_overlaps, "errors": errors, "per_agent": per_agent}


# --- the runs -----------------------------------------------------------------------------------------------


def run(command):
    done = subprocess.run([str(c) for c in command], capture_output=True, text=True)
    if done.returncode not in (0, 1):
        raise RuntimeError(f"failed ({done.returncode}): {' '.join(map(str, command))}\n{done.stderr}")
    return done


def scenes_to_audit(paths, out: pathlib.Path, derived: bool):
    """(label, path, the label of the scene it must equal or None)."""
    for path in paths:
        yield path.stem, path, None
        if not derived:
            continue
        root = ET.parse(path).getroot()
        other = "2020a" if root.get("commonRoadVersion") == "2018b" else "2018b"
        derived = [(f"{path.stem} as {other}", derive.convert(root, other), path.stem),
                   (f"{path.stem} renumbered", derive.renumber(root), path.stem)]
        try:
            derived.append((f"{path.stem} ego moved", derive.move_ego(root), None))
        except ValueError as e:
            print(f"({path.stem}: no scene with the ego moved: {e})")
        for label, tree, same in derived:
            target = out / (label.replace(" ", "_") + ".xml")
            derive.write(tree, str(target))
            yield label, target, same
        if path.stem.startswith("USA_US101"):
            target = out / f"{path.stem}_tiled.xml"
            derive.write(derive.tile(root, 0.0, 300.0), str(target))
            yield f"{path.stem} tiled", target, None


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("scenes", nargs="*", help="CommonRoad XML files (default: the three shipped scenes)")
    p.add_argument("--cli", default=str(ROOT / "build" / "pilqr"))
    p.add_argument("--t0", default="0,5,10", help="start steps, comma separated (default 0,5,10)")
    p.add_argument("--others", default="interactive,recorded")
    p.add_argument("--horizon-s", type=float, default=3.0)
    p.add_argument("--no-derived", action="store_true", help="only the scenes given, none derived from them")
    p.add_argument("--out", help="folder for the scenes, scenarios and results (default: a temporary one)")
    p.add_argument("--json", help="write the rows as JSON here")
    p.add_argument("--per-agent", action="store_true",
                   help="after each row, every compared agent's ADE of the plan and of constant velocity")
    a = p.parse_args(argv)
    paths = [pathlib.Path(s) for s in a.scenes] or [ROOT / "tests" / "data" / "commonroad" / s for s in SCENES]
    t0s = [int(t) for t in a.t0.split(",")]
    modes = a.others.split(",")
    rows, potentials, failed = [], {}, 0
    with tempfile.TemporaryDirectory() as scratch:
        out = pathlib.Path(a.out or scratch)
        out.mkdir(parents=True, exist_ok=True)
        print("| scene | version | t0 | others | agents | solve | off road | new overlaps | ADE plan / CV (m) "
              "| ratio | same |")
        print("|---|---|---|---|---|---|---|---|---|---|---|")
        for label, path, same in scenes_to_audit(paths, out, not a.no_derived):
            scene = Scene(path)
            for t0 in t0s:
                for mode in modes:
                    stem = out / f"{label.replace(' ', '_')}_{t0}_{mode}"
                    run([a.cli, "import", "commonroad", path, "-o", f"{stem}.yaml", "--horizon-s", a.horizon_s,
                         "--t0", t0, "--others", mode, "-q"])
                    run([a.cli, "solve", f"{stem}.yaml", "-o", f"{stem}.json", "-q"])
                    result = json.loads(pathlib.Path(f"{stem}.json").read_text())
                    c = check(scene, result, t0, a.horizon_s)
                    potentials[(label, t0, mode)] = result["potential"]
                    equal = "-"
                    if same is not None:
                        ref = potentials.get((same, t0, mode))
                        equal = "yes" if ref is not None and abs(ref - result["potential"]) <= 1e-9 * max(
                            1.0, abs(ref)) else f"no ({ref} vs {result['potential']})"
                    ok = (result["status"] == "converged" and c["off_road"] == 0 and not c["overlaps"]
                          and not c["errors"] and equal in ("-", "yes"))
                    failed += not ok
                    ade = "-" if c["ade_plan"] is None else f"{c['ade_plan']:.3f} / {c['ade_cv']:.3f}"
                    ratio = "-" if c["ratio"] is None else f"{c['ratio']:.3f}"
                    overlaps = str(len(c["overlaps"])) + (
                        "" if not c["overlaps"] else " (" + ", ".join(f"{x} - {y} at knot {k}"
                                                                      for x, y, k in c["overlaps"][:3]) + ")")
                    print(f"| {label} | {scene.version} | {t0} | {mode} | {len(result['agents'])} ({c['compared']}) "
                          f"| {result['status']}, {result['iterations']} it. | {c['off_road']} of {c['knots']} "
                          f"| {overlaps} | {ade} | {ratio} | {equal} |" + ("" if ok else " FAILED")
                          + ("" if not c["errors"] else " " + "; ".join(c["errors"])))
                    if a.per_agent:
                        for e in sorted(c["per_agent"], key=lambda e: e["ade_cv"] - e["ade_plan"]):
                            print(f"    {e['name']}: ADE plan {e['ade_plan']:.3f} / CV {e['ade_cv']:.3f} m "
                                  f"({e['ade_plan'] - e['ade_cv']:+.3f})")
                    rows.append({"scene": label, "version": scene.version, "t0": t0, "others": mode,
                                 "agents": len(result["agents"]), "status": result["status"],
                                 "iterations": result["iterations"], "potential": result["potential"],
                                 "same_as_original": equal, **c, "ok": ok})
    if a.json:
        pathlib.Path(a.json).write_text(json.dumps(rows, indent=1))
    print(f"\n{len(rows) - failed} of {len(rows)} runs pass (converged, on the road, no new overlap)")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
