# SPDX-License-Identifier: BSD-3-Clause
"""What a driving researcher checks of an executed (closed-loop) run, from
RUN.json and the scenario file alone, without pilqr: every vehicle's
longitudinal and lateral acceleration (from its model, its executed states
and controls), its speed, every footprint corner on the drivable area (the
union of the map's lane polygons), rectangles that overlap, goals reached
over the position entries the goal weighs.

`python3 driving_checks.py SCENARIO.yaml RUN.json` prints the figures."""
import json
import sys

import numpy as np
import yaml

LIMIT_LONGITUDINAL = 4.0  # m/s^2
LIMIT_LATERAL = 4.0       # m/s^2


def offset_polyline(points, distance):
    """The polyline moved `distance` to its left, each vertex along its corner's bisector (a mitre)."""
    p = np.asarray(points, dtype=float)
    d = np.diff(p, axis=0)
    t = d / np.linalg.norm(d, axis=1)[:, None]
    n = np.stack([-t[:, 1], t[:, 0]], axis=1)  # left normals of the segments
    normals = np.empty_like(p)
    normals[0], normals[-1] = n[0], n[-1]
    for i in range(1, len(p) - 1):
        bisector = n[i - 1] + n[i]
        bisector /= np.linalg.norm(bisector)
        normals[i] = bisector / max(np.dot(bisector, n[i]), 1e-9)  # keeps the segments' offset distance
    return p + distance * normals


def lane_polygon(lane):
    """A lane's region: its left bound, then its right bound backwards."""
    if "left" in lane:
        left, right = np.asarray(lane["left"], float), np.asarray(lane["right"], float)
    else:
        half = 0.5 * float(lane["width"])
        left, right = offset_polyline(lane["centre"], half), offset_polyline(lane["centre"], -half)
    return np.concatenate([left, right[::-1]])


def inside(polygon, points):
    """Even-odd rule, points (m, 2) against one polygon (n, 2); a point on an edge may go either way."""
    x, y = points[:, 0][:, None], points[:, 1][:, None]
    a, b = polygon, np.roll(polygon, -1, axis=0)
    crosses = (a[:, 1] > y) != (b[:, 1] > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        at = a[:, 0] + (y - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
    return np.count_nonzero(crosses & (x < at), axis=1) % 2 == 1


def footprints(doc):
    """Each agent's rectangle (length, width) from its own road term or constraint, or a footprint coupling."""
    names = [a["name"] for a in doc["agents"]]
    sizes = {}

    def take(name, length, width):
        sizes.setdefault(name, (float(length), float(width)))

    for a in doc["agents"]:
        for term in a.get("costs") or []:
            if term["type"] == "road" and "width" in term:
                take(a["name"], term.get("length", term["width"]), term["width"])
    for c in doc.get("constraints") or []:
        if c["type"] == "road" and "width" in c:
            for name in names if c["agents"] == "all" else c["agents"]:
                take(name, c.get("length", c["width"]), c["width"])
    for c in doc.get("couplings") or []:
        if c["type"] == "footprint_proximity":
            members = names if c["agents"] == "all" else c["agents"]
            for k, name in enumerate(members):
                pick = lambda v: v[k] if isinstance(v, list) else v  # noqa: E731
                take(name, pick(c["length"]), pick(c["width"]))
    return sizes


def corners(state, size):
    """The rectangle's corners (4, 2) at a pose (px, py, heading)."""
    length, width = size
    c, s = np.cos(state[2]), np.sin(state[2])
    along, across = np.array([c, s]), np.array([-s, c])
    return np.array([state[:2] + 0.5 * (i * length * along + j * width * across)
                     for i, j in ((1, 1), (1, -1), (-1, -1), (-1, 1))])


def rectangles_overlap(a, b):
    """Separating axes of two rectangles given by their corners."""
    for poly in (a, b):
        for k in range(2):
            edge = poly[k + 1] - poly[k]
            axis = np.array([-edge[1], edge[0]])
            pa, pb = a @ axis, b @ axis
            if pa.max() < pb.min() or pb.max() < pa.min():
                return False
    return True


def accelerations(agent_doc, states, controls):
    """(longitudinal, lateral) per executed interval at both of its ends, from the model and the applied control;
    None for a model without a heading and a speed."""
    model = agent_doc["dynamics"]
    if model not in ("unicycle", "bicycle") or len(controls) == 0:
        return None
    X, U = np.asarray(states), np.asarray(controls)
    v = np.concatenate([X[:-1, 3], X[1:, 3]])
    u = np.concatenate([U, U])
    if model == "unicycle":
        lateral = v * u[:, 0]
    else:
        wheelbase = float((agent_doc.get("params") or {}).get("wheelbase", 2.5))
        lateral = v * v * np.tan(u[:, 0]) / wheelbase
    return np.abs(u[:, 1]), np.abs(lateral)


def goal_error(agent_doc, state):
    """The distance to the goal over the position entries its Q or Qf weighs (none weighed: 0)."""
    nx = len(agent_doc["x0"])
    dims = 3 if agent_doc["dynamics"] == "quadrotor6d" else 2

    def diagonal(m):
        m = np.asarray(m, dtype=float)
        return m if m.ndim == 1 else np.diag(m)

    Q = diagonal(agent_doc["Q"])
    Qf = diagonal(agent_doc.get("Qf", agent_doc["Q"]))
    assert len(Q) == nx
    weighed = [d for d in range(dims) if Q[d] > 0 or Qf[d] > 0]
    goal = np.asarray(agent_doc["goal"], dtype=float)
    return float(np.linalg.norm([state[d] - goal[d] for d in weighed])) if weighed else 0.0


def examine(doc, run):
    """Figures of an executed run: per agent and for the whole run."""
    lanes = [lane_polygon(lane) for lane in (doc.get("map") or {}).get("lanes", [])]
    sizes = footprints(doc)
    agents = {a["name"]: a for a in doc["agents"]}
    report = {"agents": {}, "overlaps": 0, "off_road_knots": 0}
    poses = {}
    for agent in run["agents"]:
        name, spec = agent["name"], agents[agent["name"]]
        X = np.asarray(agent["states"])
        figures = {"goal_error": goal_error(spec, X[-1])}
        acc = accelerations(spec, agent["states"], agent["controls"])
        if acc is not None:
            figures["longitudinal"], figures["lateral"] = float(acc[0].max()), float(acc[1].max())
            figures["min_speed"] = float(X[:, 3].min())
        if lanes and spec["dynamics"] in ("unicycle", "bicycle") and name in sizes:
            off = 0
            for x in X:
                pts = corners(x, sizes[name])
                on = np.zeros(len(pts), dtype=bool)
                for poly in lanes:
                    on |= inside(poly, pts)
                off += int(not on.all())
            figures["off_road_knots"] = off
            report["off_road_knots"] += off
        if name in sizes and spec["dynamics"] in ("unicycle", "bicycle"):
            poses[name] = X
        report["agents"][name] = figures
    names = list(poses)
    for i in range(len(names)):
        for j in range(i + 1, len(names)):
            A, B = poses[names[i]], poses[names[j]]
            for k in range(min(len(A), len(B))):
                if rectangles_overlap(corners(A[k], sizes[names[i]]), corners(B[k], sizes[names[j]])):
                    report["overlaps"] += 1
    return report


if __name__ == "__main__":
    with open(sys.argv[1]) as f:
        scenario_doc = yaml.safe_load(f)
    with open(sys.argv[2]) as f:
        run_doc = json.load(f)
    print(json.dumps(examine(scenario_doc, run_doc), indent=1))
