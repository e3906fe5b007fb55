"""Drawing a scenario's hard constraints on an xy plot (docs/constraints.md):
obstacles as filled circles (a cylinder's footprint; a sphere's xy circle),
walls (halfplanes) as a line with the forbidden side shaded, and the
min_distance circles (radius distance/2, so two circles touch exactly at the
separation) around the agents at a few knots.

Every artist carries a gid ("pilqr-obstacle", "pilqr-wall",
"pilqr-min-distance") so a figure can be inspected for what it shows."""
from __future__ import annotations

from typing import Optional, Sequence

import numpy as np
from matplotlib.patches import Circle, Polygon

OBSTACLE_GID = "pilqr-obstacle"
WALL_GID = "pilqr-wall"
MIN_DISTANCE_GID = "pilqr-min-distance"


def constraint_points(constraints: Sequence[dict]) -> list:
    """xy points the view should include: each obstacle's extent."""
    pts = []
    for c in constraints:
        if c["type"] == "obstacle":
            x, y, r = float(c["center"][0]), float(c["center"][1]), float(c["radius"])
            pts += [(x - r, y - r), (x + r, y + r)]
    return pts


def draw_obstacles(ax, constraints: Sequence[dict]) -> list:
    """Obstacles as grey discs; returns the patches."""
    out = []
    for c in constraints:
        if c["type"] != "obstacle":
            continue
        center = (float(c["center"][0]), float(c["center"][1]))
        patch = Circle(center, float(c["radius"]), facecolor="0.55", edgecolor="0.25", alpha=0.45, lw=1.5,
                       hatch="//", zorder=1, gid=OBSTACLE_GID)
        ax.add_patch(patch)
        out.append(patch)
    return out


def draw_walls(ax, constraints: Sequence[dict], box) -> list:
    """Each halfplane n . p >= offset (its xy part) as a line across `box`
    ((xmin, xmax, ymin, ymax)) with the forbidden side n . p < offset shaded."""
    out = []
    xmin, xmax, ymin, ymax = box
    center = np.array([0.5 * (xmin + xmax), 0.5 * (ymin + ymax)])
    reach = 2.0 * max(xmax - xmin, ymax - ymin, 1e-6)
    for c in constraints:
        if c["type"] != "halfplane":
            continue
        n = np.asarray(c["normal"], dtype=float)[:2]
        length = np.linalg.norm(n)
        if length == 0.0:
            continue  # a vertical normal: no wall in the xy plane
        n, offset = n / length, float(c["offset"]) / length
        tangent = np.array([-n[1], n[0]])
        foot = center - (n @ center - offset) * n  # the wall point nearest the view's center
        a, b = foot + reach * tangent, foot - reach * tangent
        (line,) = ax.plot([a[0], b[0]], [a[1], b[1]], "-", color="0.2", lw=2.5, zorder=2, gid=WALL_GID)
        shade = Polygon([a, b, b - reach * n, a - reach * n], closed=True, facecolor="0.6", alpha=0.3,
                        edgecolor="none", hatch="\\\\", zorder=1, gid=WALL_GID)
        ax.add_patch(shade)
        out += [line, shade]
    return out


def draw_min_distance(ax, constraints: Sequence[dict], positions: Sequence[np.ndarray], colors,
                      knots: Optional[Sequence[int]] = None, count: int = 4) -> list:
    """Circles of radius distance/2 around each agent of a min_distance at
    `knots` (default: `count` knots spread over k = 1..K)."""
    out = []
    for c in constraints:
        if c["type"] != "min_distance":
            continue
        radius = 0.5 * float(c["distance"])
        for i in c["members"]:
            p = positions[i]
            last = len(p) - 1
            ks = knots if knots is not None else sorted(set(np.linspace(1, max(last, 1), count).round().astype(int)))
            for k in ks:
                k = min(max(int(k), 0), last)
                patch = Circle((p[k, 0], p[k, 1]), radius, fill=False, ls="--", lw=1, color=colors[i], alpha=0.7,
                               zorder=3, gid=MIN_DISTANCE_GID)
                ax.add_patch(patch)
                out.append(patch)
    return out


def view_box(positions: Sequence[np.ndarray], extra: Sequence, margin: float = 0.08):
    """(xmin, xmax, ymin, ymax) around every position and extra point, padded."""
    pts = [np.asarray(p, dtype=float)[:, :2] for p in positions if len(p)]
    xy = [np.asarray(e, dtype=float).reshape(-1)[:2] for e in extra] if len(extra) else []
    if xy:
        pts.append(np.vstack(xy))
    allpts = np.vstack(pts)
    lo, hi = np.nanmin(allpts, axis=0), np.nanmax(allpts, axis=0)
    pad = margin * max(float(np.max(hi - lo)), 1e-6)
    return lo[0] - pad, hi[0] + pad, lo[1] - pad, hi[1] + pad


def draw_constraints(ax, constraints: Sequence[dict], positions: Sequence[np.ndarray], colors, extra=(),
                     knots: Optional[Sequence[int]] = None, circles: bool = True) -> list:
    """Obstacles, walls and (with `circles`) the min_distance circles; fixes
    the view to the paths, `extra` points and the obstacles, so the shaded
    sides of the walls do not stretch it. Returns the artists."""
    if not constraints:
        return []
    box = view_box(positions, list(extra) + constraint_points(constraints))
    artists = draw_obstacles(ax, constraints) + draw_walls(ax, constraints, box)
    if circles:
        artists += draw_min_distance(ax, constraints, positions, colors, knots)
    ax.set_xlim(box[0], box[1])
    ax.set_ylim(box[2], box[3])
    return artists
