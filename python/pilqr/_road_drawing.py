# SPDX-License-Identifier: BSD-3-Clause
"""Drawing roads on an xy plot: a scenario's ``map:`` lanes (docs/scenario-format.md,
"Maps and routes") and the vehicles' footprints.

- each lane's left and right bounds as solid grey lines, its centre line
  dashed (a lane given by a centre and a width gets the bounds the loader
  computes: each vertex moved along the mean of its segments' normals);
- each agent with a footprint (a rectangle: the result's ``commonroad``
  block, a ``road`` constraint or ``road`` cost term, a
  ``footprint_proximity`` coupling) as its rectangle at a few knots, at the
  planned position and heading;
- a long road keeps a readable panel: when the view is much longer than the
  panel allows at equal scales, the short axis is stretched (and the
  caller says so on the figure).

Artists carry gids ("pilqr-lane-bound", "pilqr-lane-centre",
"pilqr-footprint") so that a figure can be inspected for what it shows."""
from __future__ import annotations

import math
import os
from typing import Mapping, Optional, Sequence

import numpy as np
from matplotlib.patches import Polygon

LANE_BOUND_GID = "pilqr-lane-bound"
LANE_CENTRE_GID = "pilqr-lane-centre"
FOOTPRINT_GID = "pilqr-footprint"

# A panel's short side shows the road's width at least this fraction of the panel (else it is stretched).
MIN_SHORT_FRACTION = 0.25


def scenario_document(scenario) -> Optional[dict]:
    """The scenario as a dict (YAML of a path, or the dict itself); None for a Game object or nothing."""
    if scenario is None:
        return None
    if isinstance(scenario, Mapping):
        return dict(scenario)
    if isinstance(scenario, (str, os.PathLike)):
        import yaml

        with open(scenario) as f:
            doc = yaml.safe_load(f)
        return doc if isinstance(doc, dict) else None
    return None


def _points(value) -> np.ndarray:
    return np.asarray(value, dtype=float).reshape(-1, 2)


def offset_polyline(c: np.ndarray, offset: float) -> np.ndarray:
    """`c` moved sideways by `offset` (left positive), as the scenario loader moves a lane's centre by its width."""
    n = len(c)
    out = np.empty_like(c)
    for i in range(n):
        t = np.zeros(2)
        before = after = None
        if i > 0:
            before = (c[i] - c[i - 1]) / np.linalg.norm(c[i] - c[i - 1])
            t += before
        if i + 1 < n:
            after = (c[i + 1] - c[i]) / np.linalg.norm(c[i + 1] - c[i])
            t += after
        t /= np.linalg.norm(t)
        normal = np.array([-t[1], t[0]])
        scale = 1.0
        if before is not None and after is not None:  # keep the width at a bend
            scale = 1.0 / max(0.2, float(normal @ np.array([-before[1], before[0]])))
        out[i] = c[i] + offset * scale * normal
    return out


def map_lanes(doc: Optional[dict]) -> list:
    """The lanes of a scenario dict's ``map:``: dicts with ``id``, ``centre``, ``left`` and ``right`` ((n, 2))."""
    lanes = []
    for lane in ((doc or {}).get("map") or {}).get("lanes") or ():
        if "left" in lane and "right" in lane:
            left, right = _points(lane["left"]), _points(lane["right"])
            centre = _points(lane["centre"]) if "centre" in lane else 0.5 * (left + right)
        elif "centre" in lane and "width" in lane:
            centre = _points(lane["centre"])
            width = float(lane["width"])
            left, right = offset_polyline(centre, 0.5 * width), offset_polyline(centre, -0.5 * width)
        else:
            continue
        lanes.append({"id": str(lane.get("id")), "centre": centre, "left": left, "right": right})
    return lanes


def draw_lanes(ax, lanes: Sequence[dict]) -> list:
    """Bounds solid, centre lines dashed, under everything else; returns the lines."""
    out = []
    for lane in lanes:
        for side in ("left", "right"):
            p = lane[side]
            (line,) = ax.plot(p[:, 0], p[:, 1], "-", color="0.45", lw=1.2, zorder=0.6, gid=LANE_BOUND_GID)
            out.append(line)
        c = lane["centre"]
        (line,) = ax.plot(c[:, 0], c[:, 1], "--", color="0.65", lw=0.9, zorder=0.5, gid=LANE_CENTRE_GID)
        out.append(line)
    return out


def footprint_sizes(names: Sequence[str], doc: Optional[dict], result_doc: Optional[dict],
                    constraints: Sequence[dict] = ()) -> dict:
    """name -> (length, width) of every agent with a rectangle: the result's commonroad block first, then the
    scenario's road constraints and cost terms and footprint_proximity couplings."""
    sizes = {}

    def put(name, length, width):
        if name in names and name not in sizes and length and width:
            sizes[name] = (float(length), float(width))

    for name, entry in (((result_doc or {}).get("commonroad") or {}).get("agents") or {}).items():
        if isinstance(entry, Mapping):
            put(name, entry.get("length"), entry.get("width"))
    for c in constraints:
        if c.get("type") == "road" and "length" in c and "width" in c:
            for name in c.get("agents") or ():
                put(name, c["length"], c["width"])
    doc = doc or {}
    for c in doc.get("constraints") or ():
        if isinstance(c, Mapping) and c.get("type") == "road" and "length" in c and "width" in c:
            agents = c.get("agents") or ()
            for name in (names if agents == "all" else agents):
                put(name, c["length"], c["width"])
    for agent in doc.get("agents") or ():
        for term in agent.get("costs") or ():
            if isinstance(term, Mapping) and term.get("type") == "road" and "length" in term and "width" in term:
                put(agent.get("name"), term["length"], term["width"])
    for c in doc.get("couplings") or ():
        if isinstance(c, Mapping) and c.get("type") == "footprint_proximity" and isinstance(c.get("agents"), list):
            lengths, widths = c.get("length"), c.get("width")
            for k, name in enumerate(c["agents"]):
                length = lengths[k] if isinstance(lengths, list) else lengths
                width = widths[k] if isinstance(widths, list) else widths
                put(name, length, width)
    return sizes


def headings(states: np.ndarray, dynamics: str) -> np.ndarray:
    """The heading at each knot: the state's θ for unicycles and bicycles, else the direction of motion."""
    if dynamics in ("unicycle", "bicycle") and states.shape[1] >= 3:
        return np.asarray(states[:, 2], dtype=float)
    p = np.asarray(states[:, :2], dtype=float)
    d = np.diff(p, axis=0)
    h = np.zeros(len(p))
    last = 0.0
    for k in range(len(p)):
        step = d[min(k, len(d) - 1)] if len(d) else np.zeros(2)
        if np.hypot(*step) > 1e-9:
            last = math.atan2(step[1], step[0])
        h[k] = last
    return h


def rectangle(center, heading: float, length: float, width: float) -> np.ndarray:
    """The four corners of a vehicle's rectangle (front left first, counter-clockwise)."""
    c, s = math.cos(heading), math.sin(heading)
    ax, ay = np.array([c, s]) * 0.5 * length, np.array([-s, c]) * 0.5 * width
    p = np.asarray(center, dtype=float)[:2]
    return np.array([p + ax + ay, p - ax + ay, p - ax - ay, p + ax - ay])


def footprint_knots(count: int, last: int, n: int = 4) -> list:
    """`n` knots spread over 0..last (fewer when there are fewer knots)."""
    return sorted(set(int(k) for k in np.linspace(0, max(last, 0), min(n, max(count, 1))).round()))


def draw_footprints(ax, agents: Sequence, sizes: dict, colors, n: int = 4,
                    knots: Optional[Sequence[int]] = None) -> list:
    """Each sized agent's rectangle at `knots` (default: `n` knots from start to end; later knots more opaque);
    returns the patches. `agents` are (name, states, dynamics) triples."""
    out = []
    for i, (name, states, dynamics) in enumerate(agents):
        if name not in sizes or len(states) == 0:
            continue
        length, width = sizes[name]
        h = headings(states, dynamics)
        last = len(states) - 1
        ks = footprint_knots(len(states), last, n) if knots is None else [min(max(int(k), 0), last) for k in knots]
        for j, k in enumerate(ks):
            alpha = 0.25 + 0.5 * (j + 1) / len(ks)
            patch = Polygon(rectangle(states[k, :2], h[k], length, width), closed=True, fill=True,
                            facecolor=colors[i], edgecolor=colors[i], alpha=alpha * 0.5, lw=1.2, zorder=2.5,
                            gid=FOOTPRINT_GID)
            ax.add_patch(patch)
            out.append(patch)
    return out


def lane_points(lanes: Sequence[dict]) -> list:
    """Every bound point: the view should take the road in."""
    return [tuple(p) for lane in lanes for side in ("left", "right") for p in lane[side]]


def readable_aspect(ax, box, panel_w: float, panel_h: float) -> float:
    """Equal scales, unless the view `box` ((xmin, xmax, ymin, ymax)) would then leave its short side less than
    MIN_SHORT_FRACTION of the panel: the short axis is then stretched just enough. Sets the limits and the aspect;
    returns the stretch of y against x (1: equal, > 1: y drawn larger, < 1: x drawn larger)."""
    w, h = max(box[1] - box[0], 1e-9), max(box[3] - box[2], 1e-9)
    ax.set_xlim(box[0], box[1])
    ax.set_ylim(box[2], box[3])
    # At equal scales the data fill the panel along one side; the other shows this fraction of its side.
    scale = min(panel_w / w, panel_h / h)
    short = min(w * scale / panel_w, h * scale / panel_h)
    stretch = 1.0
    if short < MIN_SHORT_FRACTION:
        if w * scale / panel_w < h * scale / panel_h:  # tall and thin: widen x
            stretch = (w * (panel_h / h) / panel_w) / MIN_SHORT_FRACTION
        else:  # long and flat: heighten y
            stretch = MIN_SHORT_FRACTION / (h * (panel_w / w) / panel_h)
    ax.set_aspect(stretch, adjustable="box")
    return stretch


def stretch_note(stretch: float) -> Optional[str]:
    """What the figure says of a stretched axis, None at equal scales."""
    if stretch == 1.0:
        return None
    if stretch > 1.0:
        return f"(y drawn {stretch:.1f}x larger than x, so that the road stays readable)"
    return f"(x drawn {1.0 / stretch:.1f}x larger than y, so that the road stays readable)"
