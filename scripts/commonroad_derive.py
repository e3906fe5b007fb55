#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""CommonRoad scenes derived from a recorded one, to check that what pilqr
makes of a scene does not depend on how its file is written
(scripts/commonroad_audit.py, docs/commonroad.md "The audit"):

    scripts/commonroad_derive.py SCENE.xml -o OUT.xml (--version 2018b|2020a | --renumber | --move-ego | --tile DX,DY)

- `--version`: the same scene in the other format version (2018b's
  `<obstacle><role>dynamic</role>` and lanelet `<speedLimit>`, 2020a's
  `<dynamicObstacle>` and maximum-speed traffic signs);
- `--renumber`: every lanelet and obstacle id shifted (lanelets by 50000,
  obstacles by 70000) and the lanelets written in reverse order;
- `--move-ego`: the planning problem's initial state moved onto another
  lanelet (the first free place, 10 m from every recorded road user, on the
  centre line with the lane's heading, its speed kept);
- `--tile DX,DY`: a copy of the lanelets and road users translated by
  (DX, DY) m beside the original (new ids), the planning problem kept: a scene
  of twice the road users, in two groups that never meet when the shift is
  large.

Plain xml.etree: nothing of pilqr."""
from __future__ import annotations

import argparse
import copy
import math
import sys
import xml.etree.ElementTree as ET

LANELET_OFFSET, OBSTACLE_OFFSET = 50000, 70000
# Maximum-speed signs: Germany's and the ZAM scenes' 274, the USA's R2-1 (as pilqr's reader takes them).
SPEED_SIGNS = ("274", "R2-1")
# 2020a elements 2018b does not have.
NOT_IN_2018B = ("location", "scenarioTags", "trafficSign", "trafficLight", "intersection")


def is_dynamic(e) -> bool:
    return e.tag == "dynamicObstacle" or (e.tag == "obstacle" and e.findtext("role") == "dynamic")


def is_static(e) -> bool:
    return e.tag == "staticObstacle" or (e.tag == "obstacle" and e.findtext("role") == "static")


def speed_limits(root) -> dict:
    """{lanelet id: m/s} from either format's way of saying it."""
    signs = {}
    for s in root.findall("trafficSign"):
        values = [float(el.findtext("additionalValue")) for el in s.findall("trafficSignElement")
                  if el.findtext("trafficSignID") in SPEED_SIGNS and el.findtext("additionalValue")]
        if values:
            signs[s.get("id")] = min(values)
    out = {}
    for l in root.findall("lanelet"):
        if l.findtext("speedLimit"):
            out[l.get("id")] = float(l.findtext("speedLimit"))
        refs = [signs[r.get("ref")] for r in l.findall("trafficSignRef") if r.get("ref") in signs]
        if refs:
            out[l.get("id")] = min(refs)
    return out


def convert(root, version: str):
    """The scene in format `version`."""
    out = copy.deepcopy(root)
    limits = speed_limits(root)
    out.set("commonRoadVersion", version)
    for e in [e for e in out if e.tag in NOT_IN_2018B]:
        out.remove(e)
    for l in out.findall("lanelet"):
        for tag in ("speedLimit", "trafficSignRef", "trafficLightRef", "stopLine"):
            for e in l.findall(tag):
                l.remove(e)
    if version == "2018b":
        for l in out.findall("lanelet"):
            if l.get("id") in limits:
                ET.SubElement(l, "speedLimit").text = repr(limits[l.get("id")])
        for e in list(out):
            if e.tag in ("dynamicObstacle", "staticObstacle"):
                role = ET.Element("role")
                role.text = "dynamic" if e.tag == "dynamicObstacle" else "static"
                e.tag = "obstacle"
                e.insert(0, role)
    else:
        next_id = 1 + max(int(e.get("id")) for e in out.iter() if e.get("id") and e.get("id").lstrip("-").isdigit())
        for l in out.findall("lanelet"):
            if l.get("id") not in limits:
                continue
            sign = ET.Element("trafficSign", id=str(next_id))
            element = ET.SubElement(sign, "trafficSignElement")
            ET.SubElement(element, "trafficSignID").text = "274"
            ET.SubElement(element, "additionalValue").text = repr(limits[l.get("id")])
            ET.SubElement(l, "trafficSignRef", ref=str(next_id))
            out.insert(list(out).index(out.findall("lanelet")[-1]) + 1, sign)
            next_id += 1
        for e in out.findall("obstacle"):
            role = e.findtext("role")
            e.tag = "dynamicObstacle" if role == "dynamic" else "staticObstacle"
            e.remove(e.find("role"))
    return out


def renumber(root, lanelet_offset: int = LANELET_OFFSET, obstacle_offset: int = OBSTACLE_OFFSET):
    """Every lanelet and obstacle id shifted, the lanelets in reverse order."""
    out = copy.deepcopy(root)
    lanelet_ids = {l.get("id") for l in out.findall("lanelet")}
    for l in out.findall("lanelet"):
        l.set("id", str(int(l.get("id")) + lanelet_offset))
        for tag in ("predecessor", "successor", "adjacentLeft", "adjacentRight"):
            for r in l.findall(tag):
                if r.get("ref") in lanelet_ids:
                    r.set("ref", str(int(r.get("ref")) + lanelet_offset))
    for r in out.iter("lanelet"):  # goal positions' <lanelet ref=>
        if r.get("ref") in lanelet_ids:
            r.set("ref", str(int(r.get("ref")) + lanelet_offset))
    for e in out:
        if is_dynamic(e) or is_static(e):
            e.set("id", str(int(e.get("id")) + obstacle_offset))
    lanelets = out.findall("lanelet")
    at = list(out).index(lanelets[0])
    for l in lanelets:
        out.remove(l)
    for i, l in enumerate(reversed(lanelets)):
        out.insert(at + i, l)
    return out


def points(bound):
    return [(float(p.findtext("x")), float(p.findtext("y"))) for p in bound.findall("point")]


def recorded_positions(root, step: int):
    out = []
    for o in root:
        if not is_dynamic(o):
            continue
        for s in [o.find("initialState")] + list(o.find("trajectory") or []):
            if s.findtext("time/exact") is not None and int(s.findtext("time/exact")) == step:
                out.append((float(s.findtext("position/point/x")), float(s.findtext("position/point/y"))))
    return out


def move_ego(root, clearance: float = 10.0):
    """The planning problem's initial state on the first free place of another lanelet."""
    out = copy.deepcopy(root)
    problem = out.find("planningProblem")
    if problem is None:
        raise ValueError("the scene has no planning problem")
    start = problem.find("initialState")
    step = int(start.findtext("time/exact") or 0)
    here = (float(start.findtext("position/point/x")), float(start.findtext("position/point/y")))
    others = recorded_positions(out, step)
    for l in out.findall("lanelet"):
        left, right = points(l.find("leftBound")), points(l.find("rightBound"))
        centre = [((a[0] + b[0]) / 2, (a[1] + b[1]) / 2) for a, b in zip(left, right)]
        for i in range(1, len(centre) - 1):
            p = centre[i]
            if math.dist(p, here) < 20.0 or any(math.dist(p, q) < clearance for q in others):
                continue
            if min(math.dist(p, centre[0]), math.dist(p, centre[-1])) < 15.0:
                continue  # room ahead and behind on the lane
            heading = math.atan2(centre[i + 1][1] - centre[i - 1][1], centre[i + 1][0] - centre[i - 1][0])
            start.find("position/point/x").text = f"{p[0]:.4f}"
            start.find("position/point/y").text = f"{p[1]:.4f}"
            start.find("orientation/exact").text = f"{heading:.6f}"
            return out
    raise ValueError("no free place for the ego on any lanelet")


def tile(root, dx: float, dy: float):
    """A translated copy of the lanelets and the road users beside the original, new ids."""
    out = copy.deepcopy(root)
    top = 1 + max(int(e.get("id")) for e in out.iter() if e.get("id") and e.get("id").lstrip("-").isdigit())
    lanelet_ids = {l.get("id") for l in root.findall("lanelet")}
    shift = lambda i: str(int(i) + top)  # noqa: E731
    added = []
    for e in root:
        if e.tag != "lanelet" and not is_dynamic(e) and not is_static(e):
            continue
        c = copy.deepcopy(e)
        c.set("id", shift(c.get("id")))
        for r in c.iter():
            if r.get("ref") in lanelet_ids:
                r.set("ref", shift(r.get("ref")))
        for tag in ("trafficSignRef", "trafficLightRef"):
            for r in c.findall(tag):
                c.remove(r)
        for p in c.iter("point"):
            p.find("x").text = repr(float(p.findtext("x")) + dx)
            p.find("y").text = repr(float(p.findtext("y")) + dy)
        added.append(c)
    at = list(out).index(out.findall("planningProblem")[0]) if out.findall("planningProblem") else len(out)
    for i, c in enumerate(added):
        out.insert(at + i, c)
    return out


def write(root, path: str) -> None:
    ET.ElementTree(root).write(path, encoding="utf-8", xml_declaration=True)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("scene")
    p.add_argument("-o", "--output", required=True)
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--version", choices=["2018b", "2020a"])
    g.add_argument("--renumber", action="store_true")
    g.add_argument("--move-ego", action="store_true")
    g.add_argument("--tile", metavar="DX,DY")
    a = p.parse_args(argv)
    root = ET.parse(a.scene).getroot()
    if a.version:
        root = convert(root, a.version)
    elif a.renumber:
        root = renumber(root)
    elif a.move_ego:
        try:
            root = move_ego(root)
        except ValueError as e:
            p.error(str(e))
    else:
        dx, dy = (float(v) for v in a.tile.split(","))
        root = tile(root, dx, dy)
    write(root, a.output)
    return 0


if __name__ == "__main__":
    sys.exit(main())
