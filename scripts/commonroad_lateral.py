#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Every road user near its lane's line at t0, read from a CommonRoad XML by an outside reader
(docs/commonroad.md, "Lane changes, detours and the ego's start"):

    scripts/commonroad_lateral.py [--t0 0,5,10,15] [--within 3] [SCENE.xml]

For each road user at each t0, in the lanelet it is in (best aligned of those containing it): its lateral speed
and the time its centre takes to its lane's line, from its recorded heading (v sin(heading - lane heading)) and
from its positions (the change of its offset from the lanelet's centre line over the last 0.5 s, where the scene
has states before t0), and whether the recording has it in the same lanelet 3 s later. Printed are those whose
line is within `--within` s by either reading."""
from __future__ import annotations

import argparse
import math
import pathlib
import sys
import xml.etree.ElementTree as ET

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import commonroad_audit as audit  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
WINDOW_S = 0.5


def closest(line, p):
    """(distance, signed offset left of the line, heading) at the line's segment closest to p."""
    best = (math.inf, 0.0, 0.0)
    for (x1, y1), (x2, y2) in zip(line, line[1:]):
        dx, dy = x2 - x1, y2 - y1
        L2 = dx * dx + dy * dy
        if L2 < 1e-12:
            continue
        t = max(0.0, min(1.0, ((p[0] - x1) * dx + (p[1] - y1) * dy) / L2))
        d = math.hypot(x1 + t * dx - p[0], y1 + t * dy - p[1])
        if d < best[0]:
            best = (d, (dx * (p[1] - y1) - dy * (p[0] - x1)) / math.sqrt(L2), math.atan2(dy, dx))
    return best


def time_to_line(lateral_speed, to_left, to_right):
    if lateral_speed > 0:
        return to_left / lateral_speed
    if lateral_speed < 0:
        return to_right / -lateral_speed
    return math.inf


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scene", nargs="?", default=str(ROOT / "tests/data/commonroad/USA_US101-3_3_T-1.xml"))
    p.add_argument("--t0", default="0,5,10,15")
    p.add_argument("--within", type=float, default=3.0, help="s to the line by either reading (default 3)")
    a = p.parse_args(argv)
    lanes = []
    for l in ET.parse(a.scene).getroot().findall("lanelet"):
        left = [audit._point(q) for q in l.find("leftBound").findall("point")]
        right = [audit._point(q) for q in l.find("rightBound").findall("point")]
        centre = [((u[0] + v[0]) / 2, (u[1] + v[1]) / 2) for u, v in zip(left, right)]
        lanes.append({"id": l.get("id"), "left": left, "right": right, "centre": centre,
                      "outline": left + right[::-1]})
    scene = audit.Scene(a.scene)
    window = max(1, round(WINDOW_S / scene.dt))
    print("| t0 | road user | lanelet | from the heading | from the positions | same lanelet 3 s later |")
    print("|---|---|---|---|---|---|")
    for t0 in (int(t) for t in a.t0.split(",")):
        for oid, o in sorted(scene.obstacles.items()):
            st = None if o["static"] else o["states"].get(t0)
            if st is None:
                continue
            pos, heading, speed = st[:2], st[2], st[3] or 0.0
            inside = [l for l in lanes if audit._inside(l["outline"], pos)]
            if not inside:
                continue
            lane = min(inside, key=lambda l: abs(math.remainder(heading - closest(l["centre"], pos)[2], 2 * math.pi)))
            _, offset, lane_heading = closest(lane["centre"], pos)
            to_left, to_right = -closest(lane["left"], pos)[1], closest(lane["right"], pos)[1]
            v_heading = speed * math.sin(heading - lane_heading)
            t_heading = time_to_line(v_heading, to_left, to_right)
            v_positions = t_positions = None
            for k in range(min(window, t0), 0, -1):
                before = o["states"].get(t0 - k)
                if before is not None:
                    v_positions = (offset - closest(lane["centre"], before[:2])[1]) / (k * scene.dt)
                    t_positions = time_to_line(v_positions, to_left, to_right)
                    break
            if min(t_heading, math.inf if t_positions is None else t_positions) > a.within:
                continue
            later = o["states"].get(t0 + round(3.0 / scene.dt)) or o["states"][max(o["states"])]
            observed = "-" if v_positions is None else f"{v_positions:+.2f} m/s, {t_positions:.2f} s"
            print(f"| {t0} | {o['type']}_{oid} | {lane['id']} | {v_heading:+.2f} m/s, {t_heading:.2f} s | {observed} "
                  f"| {'yes' if audit._inside(lane['outline'], later[:2]) else 'no'} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
