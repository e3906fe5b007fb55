# SPDX-License-Identifier: BSD-3-Clause
"""Figures of pilqr results in the paper's styles (matplotlib, headless Agg).

Every function takes results as objects (:class:`pilqr.Result`,
:class:`pilqr.MpcResult`) or file paths, returns the matplotlib Figure (or
Animation), and never shows a window. ``size`` is (width, height) in pixels
at ``dpi``; :func:`save` writes a figure at exactly that size.

- :func:`trajectories`: every agent's path, start circles, goal crosses and
  the closest approach marked (the paper's Fig. 3 style).
- :func:`mpc_snapshots`: a closed-loop run at several times: executed paths
  solid, the plan at that time dashed.
- :func:`quad`: 3D paths and altitude over time (the paper's Fig. 4).
- :func:`histogram`: solve-time histograms per solver (Fig. 2 style, log axis).
- :func:`scaling`: per-solve and per-iteration time against the number of
  agents, log-log, with fitted exponents.
- :func:`animate_trajectories`, :func:`animate_mpc`: GIF animations.
"""
from __future__ import annotations

import csv
import json
import math
import os
import warnings
import dataclasses
from dataclasses import dataclass
from typing import Any, Optional, Sequence, Union

import matplotlib

matplotlib.use("Agg")  # headless; before pyplot
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib import animation  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402

from ._constraint_drawing import constraint_points, draw_constraints, shapes, view_box  # noqa: E402
from . import _road_drawing as road  # noqa: E402
from ._results import MpcResult, Result, _input_error, load_result, load_run  # noqa: E402

__all__ = [
    "DPI",
    "HISTOGRAM_COLUMNS",
    "SCALING_COLUMNS",
    "SCALING_DECOMPOSITION_COLUMNS",
    "Scene",
    "animate_mpc",
    "animate_trajectories",
    "histogram",
    "load_any",
    "mpc_snapshots",
    "quad",
    "read_csv",
    "save",
    "save_animation",
    "scaling",
    "trajectories",
]

DPI = 100
#: Columns of a Monte Carlo benchmark CSV (one row per instance and solver).
HISTOGRAM_COLUMNS = ("instance", "solver", "time_ms", "iterations", "status", "potential", "min_distance")
#: Columns of a scaling benchmark CSV (one row per agent count, solver and variant).
SCALING_COLUMNS = ("agents", "solver", "variant", "per_iteration_ms", "per_solve_ms", "iterations", "status")
#: Further columns `bench scaling` writes, filled for the field and crowd layouts
#: (the decomposed solve) and empty for circle and spread.
SCALING_DECOMPOSITION_COLUMNS = ("components", "largest_component", "memory_mb", "certificate_gap")

Size = Sequence[int]


def _figure(size: Size, dpi: int = DPI, **kwargs) -> plt.Figure:
    # A quarter pixel more than asked: Agg truncates width * dpi, and the
    # division by dpi may round below the integer.
    w, h = size
    return plt.figure(figsize=((w + 0.25) / dpi, (h + 0.25) / dpi), dpi=dpi, **kwargs)


def save(fig: plt.Figure, path: Union[str, os.PathLike], dpi: int = DPI) -> None:
    """Writes the figure (PNG, SVG, PDF by the suffix) at its own pixel size."""
    fig.savefig(os.fspath(path), dpi=dpi)


def _plain_log_ticks(axis) -> None:
    """Log-axis tick labels as plain numbers (0.5, 2, 30) rather than 5x10^-1."""
    from matplotlib.ticker import FuncFormatter

    fmt = FuncFormatter(lambda v, _: f"{v:g}")
    axis.set_major_formatter(fmt)
    axis.set_minor_formatter(FuncFormatter(lambda v, _: f"{v:g}" if f"{v:g}"[0] in "25" else ""))


def _colors(n: int) -> list:
    cmap = plt.get_cmap("tab10" if n <= 10 else "tab20")
    return [cmap(i % cmap.N) for i in range(n)]


# --- inputs ----------------------------------------------------------------


def load_any(source: Union[str, os.PathLike, Result, MpcResult]) -> Union[Result, MpcResult]:
    """A result or a closed-loop run, from an object or a JSON path (a RUN.json
    has ``"mode": "mpc"``)."""
    if isinstance(source, (Result, MpcResult)):
        return source
    with open(source) as f:
        text = f.read()
    try:
        doc = json.loads(text) if text.strip() else None
    except json.JSONDecodeError as e:
        raise _input_error(source, f"not valid JSON: {e.msg} (column {e.colno})", e.lineno) from None
    if isinstance(doc, dict) and doc.get("mode") == "mpc":
        return load_run(source)
    return load_result(source)


@dataclass
class Scene:
    """What a path plot needs of a result: per agent its name, positions over
    time, goal position, and the pairs to watch with their d_prox."""

    names: list
    positions: list  # per agent, (T, 2 or 3)
    goals: list      # per agent, position
    times: np.ndarray
    pairs: list      # (i, j, d_prox or None, dim)
    goals_from_scenario: bool
    title: str
    # The hard constraints (game.constraints' dicts, or a result's or run's
    # constraints entries), each with "members" and each shape of its
    # geometry with "members": the scene's indices of its agents.
    constraints: list = dataclasses.field(default_factory=list)
    # The scenario's map lanes (_road_drawing.map_lanes), the agents with a
    # rectangle (name -> (length, width)) and (name, states, dynamics) per agent.
    lanes: list = dataclasses.field(default_factory=list)
    footprints: dict = dataclasses.field(default_factory=dict)
    vehicles: list = dataclasses.field(default_factory=list)

    def closest_approach(self, last: Optional[int] = None):
        """(distance, i, j, k) of the closest pair over steps < last (all by default)."""
        best = (math.inf, -1, -1, -1)
        for i, j, _, dim in self.pairs:
            a, b = self.positions[i][:last, :dim], self.positions[j][:last, :dim]
            n = min(len(a), len(b))
            if n == 0:
                continue
            d = np.linalg.norm(a[:n] - b[:n], axis=1)
            k = int(np.nanargmin(d))
            if d[k] < best[0]:
                best = (float(d[k]), i, j, k)
        return best

    def d_prox(self, i: int, j: int) -> Optional[float]:
        for a, b, d, _ in self.pairs:
            if {a, b} == {i, j}:
                return d
        return None


def _scene(source, scenario=None, title: Optional[str] = None) -> Scene:
    """The Scene of a result or run; goals and pairs from the scenario when given."""
    from ._game import as_game  # the compiled module only when a scenario is given

    res = load_any(source)
    names = [a.name for a in res.agents]
    positions = [np.asarray(a.positions, dtype=float) for a in res.agents]
    if isinstance(res, MpcResult):
        times = np.arange(len(positions[0])) * res.plant_dt if positions else np.zeros(0)
    else:
        dt = res.dt if res.dt is not None else 1.0
        times = np.arange(len(positions[0])) * dt if positions else np.zeros(0)
    game = None
    if scenario is not None:
        game = as_game(scenario)
    elif getattr(res, "game", None) is not None:
        game = res.game
    pairs = []
    if game is not None:
        index = {n: k for k, n in enumerate(names)}
        goals = []
        for n in names:
            if n not in index or n not in game.agent_names:
                raise ValueError(f"agent '{n}' of the result is not in the scenario '{game.name}'")
            a = game.agent(game.agent_names.index(n))
            goals.append(np.asarray(a["goal"][: a["position_dim"]], dtype=float))
        for c in game.couplings:
            first, second = c["agents"]
            pairs.append((index[first], index[second], c["d_prox"], c["dim"]))
        constraints = _with_members(game.constraints, index)
        from_scenario = True
    else:
        goals = [p[-1] for p in positions]
        for i in range(len(names)):
            for j in range(i + 1, len(names)):
                dim = min(positions[i].shape[1], positions[j].shape[1])
                pairs.append((i, j, None, dim))
        # A result or run file carries its constraints (their geometry) itself.
        doc = getattr(res, "_doc", None) or {}
        constraints = _with_members((doc.get("constraints") or {}).get("entries") or [], {n: k for k, n in enumerate(names)})
        from_scenario = False
    doc = road.scenario_document(scenario)
    vehicles = [(a.name, np.asarray(a.states, dtype=float), a.dynamics) for a in res.agents]
    sizes = road.footprint_sizes(names, doc, getattr(res, "_doc", None), constraints)
    return Scene(names, positions, goals, times, pairs, from_scenario, title or (res.scenario or ""), constraints,
                 road.map_lanes(doc), sizes, vehicles)


def _draw_road(ax, scene: Scene, colors, knots: Optional[Sequence[int]] = None) -> list:
    """The scenario's lanes and the agents' footprints (at `knots`, default a few from start to end)."""
    return road.draw_lanes(ax, scene.lanes) + road.draw_footprints(ax, scene.vehicles, scene.footprints, colors,
                                                                    knots=knots)


def _road_view(ax, scene: Scene, panel: Size, extra=()) -> Optional[float]:
    """A scene on lanes: the view takes in the paths, the lanes and the constraints, with a readable aspect
    (_road_drawing.readable_aspect); returns the stretch of y against x, None without lanes (the caller's view)."""
    if not scene.lanes:
        return None
    points = list(extra) + road.lane_points(scene.lanes) + constraint_points(scene.constraints)
    # Each axis padded by its own extent: a long road's short side is not all padding.
    x0, x1, y0, y1 = view_box([p[:, :2] for p in scene.positions], points, margin=0.0)
    px, py = 0.04 * (x1 - x0) + 0.5, 0.04 * (y1 - y0) + 0.5
    return road.readable_aspect(ax, (x0 - px, x1 + px, y0 - py, y1 + py), float(panel[0]), float(panel[1]))


def _with_members(constraints, index: dict) -> list:
    """The constraints' dicts, each shape of their geometry with "members": the scene's indices of its agents."""
    out = []
    for c in constraints:
        geometry = [dict(g, members=[index[n] for n in g.get("agents", ()) if n in index])
                    for g in c.get("geometry") or ()]
        out.append(dict(c, members=[index[n] for n in c["agents"] if n in index], geometry=geometry))
    return out


def _last_for_min(res) -> Optional[int]:
    """A result's min_distance is over k < K (not the terminal state); a run's over all states."""
    return -1 if isinstance(res, Result) else None


# --- paths -----------------------------------------------------------------


def _draw_paths(ax, scene: Scene, colors, upto: Optional[int] = None, alpha: float = 1.0, label: bool = True,
                linestyle: str = "-"):
    for i, p in enumerate(scene.positions):
        q = p if upto is None else p[: upto + 1]
        ax.plot(q[:, 0], q[:, 1], linestyle, color=colors[i], lw=2, alpha=alpha,
                label=scene.names[i] if label else None)


def _draw_endpoints(ax, scene: Scene, colors):
    """Start circles; goal crosses only when the goals are known (a scenario):
    a path's last point is not its goal."""
    for i, p in enumerate(scene.positions):
        ax.plot(p[0, 0], p[0, 1], "o", ms=11, mfc="none", mec=colors[i], mew=2)
        if scene.goals_from_scenario:
            g = scene.goals[i]
            ax.plot(g[0], g[1], "x", ms=11, color=colors[i], mew=2.5)


def _warn_if_3d(scene: Scene, view: str) -> Optional[str]:
    """Quadrotor paths drawn from above hide altitude, so two agents crossing
    at different heights look like a collision: say so (and on the figure)."""
    if not any(p.shape[1] > 2 for p in scene.positions):
        return None
    note = f"3D positions drawn as their x-y projection; `{view}` hides altitude (the quad view draws it in 3D)"
    warnings.warn(f"{scene.title or 'run'}: {note}", stacklevel=3)
    return "(x-y projection of 3D paths; altitude: pilqr.plot quad)"


def _mark_closest(ax, scene: Scene, last: Optional[int], colors, times: Optional[np.ndarray] = None):
    d, i, j, k = scene.closest_approach(last)
    if i < 0:
        return None
    a, b = scene.positions[i][k], scene.positions[j][k]
    ax.plot([a[0], b[0]], [a[1], b[1]], "k--", lw=1.2)
    ax.plot([a[0]], [a[1]], "o", color=colors[i], ms=7, mec="k")
    ax.plot([b[0]], [b[1]], "o", color=colors[j], ms=7, mec="k")
    d_prox = scene.d_prox(i, j)
    if d_prox is not None:
        for p, c in ((a, colors[i]), (b, colors[j])):
            ax.add_patch(Circle((p[0], p[1]), d_prox / 2, fill=False, ls=":", color=c, lw=1))
    t = (times if times is not None else scene.times)[k]
    mid = 0.5 * (a + b)
    ax.annotate(
        f"closest {d:.2f} m\n{scene.names[i]}–{scene.names[j]}, t = {t:.1f} s",
        xy=(mid[0], mid[1]), xytext=(12, -28), textcoords="offset points", fontsize=9,
        bbox=dict(boxstyle="round,pad=0.3", fc="white", ec="0.6", alpha=0.9),
        arrowprops=dict(arrowstyle="-", color="0.4", lw=0.8),
    )
    return d, i, j, k


def _legend_handles(ax, goals: bool = True):
    from matplotlib.lines import Line2D

    extra = [Line2D([], [], marker="o", ls="none", mfc="none", mec="0.3", mew=2, ms=9, label="start")]
    if goals:
        extra.append(Line2D([], [], marker="x", ls="none", color="0.3", mew=2.5, ms=9, label="goal"))
    extra.append(Line2D([], [], ls="--", color="k", lw=1.2, label="closest approach"))
    handles, labels = ax.get_legend_handles_labels()
    return handles + extra


def trajectories(source, scenario=None, size: Size = (1000, 800), dpi: int = DPI, title: Optional[str] = None):
    """Every agent's path (positions xy; 3D paths warn and are projected),
    start circles, goal crosses (only when the scenario is given or attached),
    and the closest
    approach between watched pairs (coupled pairs with a scenario, all pairs
    without) marked with its distance and time."""
    res = load_any(source)
    scene = _scene(res, scenario, title)
    colors = _colors(len(scene.names))
    fig = _figure(size, dpi, layout="constrained")
    ax = fig.add_subplot(1, 1, 1)
    _draw_road(ax, scene, colors)
    _draw_paths(ax, scene, colors)
    _draw_endpoints(ax, scene, colors)
    _mark_closest(ax, scene, _last_for_min(res), colors)
    draw_constraints(ax, scene.constraints, scene.positions, colors, extra=scene.goals)
    stretch = _road_view(ax, scene, (0.85 * size[0], 0.8 * size[1]), extra=scene.goals)
    if stretch is None:
        ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, alpha=0.3)
    sub = []
    if isinstance(res, Result):
        if res.status:
            sub.append(f"{res.solver}, {res.status} after {res.iterations} iterations")
        if res.potential is not None:
            sub.append(f"potential {res.potential:.2f}")
        if res.nash is not None and res.nash.holds is not None:
            sub.append("Nash certificate " + ("holds" if res.nash.holds else "FAILS"))
    lines = [scene.title]
    if sub:
        lines.append("; ".join(sub))
    if not scene.goals_from_scenario:
        lines.append("(no scenario given: goals not shown)")
    projected = _warn_if_3d(scene, "plot trajectories")
    if projected:
        lines.append(projected)
    if stretch is not None and road.stretch_note(stretch):
        lines.append(road.stretch_note(stretch))
    ax.set_title("\n".join(lines), fontsize=11)
    ax.legend(handles=_legend_handles(ax, scene.goals_from_scenario), loc="best", fontsize=9)
    return fig


def _pair_line(pair: dict) -> str:
    """One close pair of a listed equilibrium's topology, short: who crosses first, or on which side."""
    a, b = pair["agents"]
    turn = pair.get("turn")
    if turn in ("above", "below"):
        return f"{b} {turn} {a}"
    if pair.get("first"):
        second = b if pair["first"] == a else a
        return f"{pair['first']} before {second}"
    side = pair.get("side")
    return f"{b} passes {a} on the {side}" if side else f"{a}/{b} {turn}"


def equilibria(source, scenario=None, size: Optional[Size] = None, dpi: int = DPI, title: Optional[str] = None,
               max_panels: int = 8):
    """The equilibria of ``pilqr solve --equilibria`` side by side: one panel per
    listed equilibrium (by potential, at most ``max_panels``), each with the
    paths, starts, goals and closest approach as :func:`trajectories` draws
    them, its potential and who passes whom first. The selected one (the
    result's top level) is marked."""
    res = load_any(source)
    if not isinstance(res, Result) or not res.equilibria:
        raise _input_error(getattr(res, "scenario", None) or str(source),
                           "the result lists no equilibria (pilqr solve --equilibria N)")
    listed = res.equilibria[: max(1, int(max_panels))]
    columns = min(4, len(listed))
    rows = math.ceil(len(listed) / columns)
    size = size or (min(4, len(listed)) * 430, rows * 430 + 60)
    fig = _figure(size, dpi, layout="constrained")
    for panel, eq in enumerate(listed):
        ax = fig.add_subplot(rows, columns, panel + 1)
        one = eq.as_result()
        one.game = res.game
        scene = _scene(one, scenario)
        colors = _colors(len(scene.names))
        _draw_road(ax, scene, colors)
        _draw_paths(ax, scene, colors)
        _draw_endpoints(ax, scene, colors)
        _mark_closest(ax, scene, -1, colors)
        draw_constraints(ax, scene.constraints, scene.positions, colors, extra=scene.goals)
        if _road_view(ax, scene, (0.9 * size[0] / columns, 0.8 * (size[1] - 60) / rows), extra=scene.goals) is None:
            ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, alpha=0.3)
        ax.tick_params(labelsize=8)
        mark = " (selected)" if eq.index == res.selected else ""
        certified = "" if eq.certified else ", not certified"
        pairs = [_pair_line(p) for p in eq.topology if p.get("turn") != "undecided"]
        lines = [f"#{eq.index}: potential {eq.potential:.6g}{mark}{certified}"]
        lines += [", ".join(pairs[k:k + 2]) for k in range(0, len(pairs), 2)] or ["no close pair"]
        ax.set_title("\n".join(lines), fontsize=9)
        if panel == 0:
            ax.legend(fontsize=8, loc="best")
    head = title or res.scenario or ""
    shown = f"{len(listed)} of {len(res.equilibria)}" if len(listed) < len(res.equilibria) else f"{len(listed)}"
    fig.suptitle(f"{head}: {shown} equilibria by potential", fontsize=12)
    return fig


def _frames(total: int, max_frames: int) -> list:
    if total <= max_frames:
        return list(range(total))
    return sorted(set(np.linspace(0, total - 1, max_frames).round().astype(int).tolist()))


def _limits(ax, arrays, margin: float = 0.08):
    pts = np.vstack([a[:, :2] for a in arrays if len(a)])
    lo, hi = np.nanmin(pts, axis=0), np.nanmax(pts, axis=0)
    span = np.maximum(hi - lo, 1e-6)
    pad = margin * span.max()
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)


def animate_trajectories(source, scenario=None, size: Size = (800, 700), dpi: int = DPI, fps: int = 10,
                         max_frames: int = 120, title: Optional[str] = None):
    """An animation of the agents moving along their paths (trails, current
    positions with d_prox/2 circles when the scenario is known, the time)."""
    res = load_any(source)
    scene = _scene(res, scenario, title)
    _warn_if_3d(scene, "plot trajectories --animate")
    colors = _colors(len(scene.names))
    fig = _figure(size, dpi, layout="constrained")
    ax = fig.add_subplot(1, 1, 1)
    for i, p in enumerate(scene.positions):
        ax.plot(p[:, 0], p[:, 1], "-", color=colors[i], lw=1, alpha=0.2)
    _draw_endpoints(ax, scene, colors)
    _limits(ax, scene.positions + [np.array(scene.goals)])
    draw_constraints(ax, scene.constraints, scene.positions, colors, extra=scene.goals, circles=False)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, alpha=0.3)
    ax.set_title(scene.title, fontsize=11)
    radius = {}
    for i, j, d, _ in scene.pairs:
        if d is not None:
            radius[i] = max(radius.get(i, 0.0), d / 2)
            radius[j] = max(radius.get(j, 0.0), d / 2)
    trails = [ax.plot([], [], "-", color=colors[i], lw=2, label=n)[0] for i, n in enumerate(scene.names)]
    dots = [ax.plot([], [], "o", color=colors[i], ms=8, mec="k")[0] for i in range(len(scene.names))]
    circles = {}
    for i, r in radius.items():
        circles[i] = ax.add_patch(Circle((0, 0), r, fill=False, ls=":", color=colors[i]))
    clock = ax.text(0.02, 0.97, "", transform=ax.transAxes, va="top", fontsize=10,
                    bbox=dict(boxstyle="round", fc="white", ec="0.7"))
    ax.legend(loc="upper right", fontsize=9)
    frames = _frames(len(scene.times), max_frames)

    def update(k):
        artists = []
        for i, p in enumerate(scene.positions):
            kk = min(k, len(p) - 1)
            trails[i].set_data(p[: kk + 1, 0], p[: kk + 1, 1])
            dots[i].set_data([p[kk, 0]], [p[kk, 1]])
            artists += [trails[i], dots[i]]
            if i in circles:
                circles[i].center = (p[kk, 0], p[kk, 1])
                artists.append(circles[i])
        clock.set_text(f"t = {scene.times[k]:.1f} s")
        artists.append(clock)
        return artists

    anim = animation.FuncAnimation(fig, update, frames=frames, interval=1000 / fps, blit=False)
    anim._pilqr_fps = fps
    return anim


def save_animation(anim, path: Union[str, os.PathLike], dpi: int = DPI, fps: Optional[int] = None) -> None:
    """Writes an animation as a GIF (matplotlib's PillowWriter)."""
    fps = fps or getattr(anim, "_pilqr_fps", 10)
    anim.save(os.fspath(path), writer=animation.PillowWriter(fps=fps), dpi=dpi)
    plt.close(anim._fig)


# --- closed loop -----------------------------------------------------------


def _run(source) -> MpcResult:
    res = load_any(source)
    if not isinstance(res, MpcResult):
        raise ValueError("expected a closed-loop run (RUN.json of pilqr mpc, \"mode\": \"mpc\")")
    return res


def _plan_at(run: MpcResult, step: int):
    """The plan recorded at the replan closest to `step` (None without plans)."""
    if not run.plans:
        return None
    return min(run.plans, key=lambda p: abs(p.step - step))


def mpc_snapshots(source, scenario=None, snapshots: int = 4, size: Size = (1600, 520), dpi: int = DPI,
                  title: Optional[str] = None):
    """A closed-loop run at `snapshots` evenly spaced times: executed paths up
    to that time solid (the whole run faint), the plan made then dashed, the
    agents' positions, starts and goals; the run's closest approach marked on
    the last panel."""
    run = _run(source)
    scene = _scene(run, scenario, title)
    projected = _warn_if_3d(scene, "plot mpc")
    colors = _colors(len(scene.names))
    steps = len(scene.times) - 1
    n = max(1, int(snapshots))
    at = sorted(set(np.linspace(0, max(steps - 1, 0), n).round().astype(int).tolist()))
    fig = _figure(size, dpi, layout="constrained")
    axes = fig.subplots(1, len(at), squeeze=False)[0]
    everything = list(scene.positions) + [np.array(scene.goals)]
    for p in run.plans:
        everything += [np.asarray(s)[:, :2] for s in p.states.values()]
    stretch = None
    for ax, k in zip(axes, at):
        _draw_road(ax, scene, colors, knots=[k])
        for i, p in enumerate(scene.positions):
            ax.plot(p[:, 0], p[:, 1], "-", color=colors[i], lw=1, alpha=0.18)
        _draw_paths(ax, scene, colors, upto=k, label=ax is axes[0])
        plan = _plan_at(run, k)
        if plan is not None:
            for i, name in enumerate(scene.names):
                s = np.asarray(plan.states.get(name, np.zeros((0, 2))))
                if len(s):
                    ax.plot(s[:, 0], s[:, 1], "--", color=colors[i], lw=1.8)
        for i, p in enumerate(scene.positions):
            ax.plot(p[k, 0], p[k, 1], "o", color=colors[i], ms=8, mec="k")
        _draw_endpoints(ax, scene, colors)
        if ax is axes[-1]:
            _mark_closest(ax, scene, None, colors)
        _limits(ax, everything)
        if scene.constraints:  # the rings (a min_distance's) around the agents as they are at this snapshot
            draw_constraints(ax, scene.constraints, scene.positions, colors,
                             extra=np.vstack([e[:, :2] for e in everything if len(e)]), knots=[k])
        panel = (0.9 * size[0] / len(at), 0.75 * size[1])
        stretch = _road_view(ax, scene, panel, extra=[q for e in everything for q in np.asarray(e)[:, :2]])
        if stretch is None:
            ax.set_aspect("equal", adjustable="box")
        ax.set_title(f"t = {scene.times[k]:.1f} s", fontsize=10)
        ax.set_xlabel("x [m]")
        ax.grid(True, alpha=0.3)
    axes[0].set_ylabel("y [m]")
    from matplotlib.lines import Line2D

    handles, _ = axes[0].get_legend_handles_labels()
    handles += [Line2D([], [], ls="-", color="0.3", lw=2, label="executed"),
                Line2D([], [], ls="--", color="0.3", lw=1.8, label="plan")]
    axes[0].legend(handles=handles, fontsize=8, loc="best")
    reached = sum(bool(v) for v in run.reached_goal.values())
    info = [f"{run.steps} steps of {run.plant_dt:g} s, plan {run.plan_horizon} x {run.dt:g} s"]
    if run.min_distance is not None:
        info.append(f"min distance {run.min_distance:.2f} m")
    info.append(f"{reached}/{len(run.agents)} reached their goals")
    if run.solve_time_ms:
        info.append(f"solve median {run.solve_time_ms['median']:.2f} ms")
    notes = [n for n in (projected, None if scene.goals_from_scenario else "(no scenario given: goals not shown)",
                         road.stretch_note(stretch) if stretch is not None else None) if n]
    fig.suptitle(f"{scene.title} (receding horizon): " + ", ".join(info) + "".join("\n" + n for n in notes),
                 fontsize=11)
    return fig


def animate_mpc(source, scenario=None, size: Size = (800, 700), dpi: int = DPI, fps: int = 10,
                max_frames: int = 120, title: Optional[str] = None):
    """An animation of a closed-loop run: executed trails solid, each replan's plan dashed."""
    run = _run(source)
    scene = _scene(run, scenario, title)
    _warn_if_3d(scene, "plot mpc --animate")
    colors = _colors(len(scene.names))
    fig = _figure(size, dpi, layout="constrained")
    ax = fig.add_subplot(1, 1, 1)
    everything = list(scene.positions) + [np.array(scene.goals)]
    for p in run.plans:
        everything += [np.asarray(s)[:, :2] for s in p.states.values()]
    _draw_endpoints(ax, scene, colors)
    _limits(ax, everything)
    if scene.constraints:
        draw_constraints(ax, scene.constraints, scene.positions, colors,
                         extra=np.vstack([e[:, :2] for e in everything if len(e)]), circles=False)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, alpha=0.3)
    ax.set_title(f"{scene.title} (receding horizon)", fontsize=11)
    trails = [ax.plot([], [], "-", color=colors[i], lw=2, label=n)[0] for i, n in enumerate(scene.names)]
    plans = [ax.plot([], [], "--", color=colors[i], lw=1.5)[0] for i in range(len(scene.names))]
    dots = [ax.plot([], [], "o", color=colors[i], ms=8, mec="k")[0] for i in range(len(scene.names))]
    clock = ax.text(0.02, 0.97, "", transform=ax.transAxes, va="top", fontsize=10,
                    bbox=dict(boxstyle="round", fc="white", ec="0.7"))
    ax.legend(loc="upper right", fontsize=9)
    frames = _frames(len(scene.times), max_frames)

    def update(k):
        plan = _plan_at(run, k)
        for i, p in enumerate(scene.positions):
            trails[i].set_data(p[: k + 1, 0], p[: k + 1, 1])
            dots[i].set_data([p[k, 0]], [p[k, 1]])
            s = np.asarray(plan.states.get(scene.names[i])) if plan is not None else None
            plans[i].set_data((s[:, 0], s[:, 1]) if s is not None and len(s) else ([], []))
        clock.set_text(f"t = {scene.times[k]:.2f} s")
        return trails + plans + dots + [clock]

    anim = animation.FuncAnimation(fig, update, frames=frames, interval=1000 / fps, blit=False)
    anim._pilqr_fps = fps
    return anim


# --- quadcopters -------------------------------------------------------------


def _draw_regions_3d(ax3, scene: Scene) -> None:
    """Regions in the 3D view, from the constraints' geometry: a circle (a
    vertical cylinder) as its outline over the paths' altitude range, a
    sphere as three great circles."""
    z = np.concatenate([p[:, 2] for p in scene.positions])
    t = np.linspace(0.0, 2.0 * math.pi, 60)
    for s in shapes(scene.constraints, "circle", "sphere"):
        ctr, r = np.asarray(s["center"], dtype=float), float(s["radius"])
        if s["shape"] == "circle":
            for h in (float(z.min()), float(z.max())):
                ax3.plot(ctr[0] + r * np.cos(t), ctr[1] + r * np.sin(t), np.full_like(t, h), "-", color="0.35",
                         lw=1.2, gid="pilqr-obstacle")
            for a in np.linspace(0.0, 2.0 * math.pi, 8, endpoint=False):
                ax3.plot([ctr[0] + r * math.cos(a)] * 2, [ctr[1] + r * math.sin(a)] * 2,
                         [float(z.min()), float(z.max())], "-", color="0.35", lw=0.8, gid="pilqr-obstacle")
        else:
            zeros = np.zeros_like(t)
            for u, v, w in ((np.cos(t), np.sin(t), zeros), (np.cos(t), zeros, np.sin(t)), (zeros, np.cos(t), np.sin(t))):
                ax3.plot(ctr[0] + r * u, ctr[1] + r * v, ctr[2] + r * w, "-", color="0.35", lw=1.0,
                         gid="pilqr-obstacle")


def quad(source, scenario=None, size: Size = (1400, 600), dpi: int = DPI, title: Optional[str] = None):
    """3D paths (start circles, goal crosses) and altitude over time, the
    closest approach marked in both (the paper's Fig. 4). Takes a closed-loop
    run or a result of 3D agents."""
    res = load_any(source)
    scene = _scene(res, scenario, title)
    if any(p.shape[1] < 3 for p in scene.positions):
        raise ValueError("quad plots need 3D positions (quadrotor6d agents)")
    colors = _colors(len(scene.names))
    fig = _figure(size, dpi, layout="constrained")
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    axz = fig.add_subplot(1, 2, 2)
    d, ci, cj, ck = scene.closest_approach(_last_for_min(res))
    for i, p in enumerate(scene.positions):
        ax3.plot(p[:, 0], p[:, 1], p[:, 2], "-", color=colors[i], lw=2, label=scene.names[i])
        ax3.scatter([p[0, 0]], [p[0, 1]], [p[0, 2]], s=70, facecolors="none", edgecolors=[colors[i]], linewidths=2)
        if scene.goals_from_scenario:  # a path's last point is not its goal
            g = scene.goals[i]
            gz = g[2] if len(g) > 2 else p[-1, 2]
            ax3.scatter([g[0]], [g[1]], [gz], marker="x", s=70, color=[colors[i]], linewidths=2.5)
        axz.plot(scene.times[: len(p)], p[:, 2], "-", color=colors[i], lw=2, label=scene.names[i])
    if ci >= 0:
        a, b = scene.positions[ci][ck], scene.positions[cj][ck]
        ax3.plot([a[0], b[0]], [a[1], b[1]], [a[2], b[2]], "k--", lw=1.2)
        t = scene.times[ck]
        axz.axvline(t, color="k", ls="--", lw=1)
        axz.annotate(f"closest {d:.2f} m at t = {t:.2f} s\naltitude gap {abs(a[2] - b[2]):.2f} m",
                     xy=(t, 0.5 * (a[2] + b[2])), xytext=(10, 10), textcoords="offset points", fontsize=9,
                     bbox=dict(boxstyle="round,pad=0.3", fc="white", ec="0.6", alpha=0.9))
    _draw_regions_3d(ax3, scene)
    ax3.set_xlabel("x [m]")
    ax3.set_ylabel("y [m]")
    ax3.set_zlabel("z [m]")
    ax3.legend(fontsize=9, loc="upper left")
    axz.set_xlabel("t [s]")
    axz.set_ylabel("altitude z [m]")
    axz.grid(True, alpha=0.3)
    axz.legend(fontsize=9)
    kind = "receding horizon" if isinstance(res, MpcResult) else (res.solver or "result")
    note = "" if scene.goals_from_scenario else "\n(no scenario given: goals not shown)"
    fig.suptitle(f"{scene.title} ({kind}){note}", fontsize=11)
    return fig


# --- benchmarks --------------------------------------------------------------


def read_csv(path: Union[str, os.PathLike], columns: Sequence[str], what: str) -> list:
    """Rows of a CSV as dicts, checking that `columns` are present."""
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        header = reader.fieldnames or []
        missing = [c for c in columns if c not in header]
        if missing:
            raise ValueError(
                f"{os.fspath(path)}: missing column(s) {', '.join(missing)} "
                f"(a {what} CSV has {','.join(columns)})"
            )
        return list(reader)


def _num(value: Any) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def histogram(path, size: Size = (1000, 600), dpi: int = DPI, bins: int = 40, title: Optional[str] = None):
    """Solve-time histograms, one per solver, on common log-spaced bins (the
    paper's Fig. 2 style). Converged rows are binned; the legend gives each
    solver's mean, sd and median over them and its failure count.
    CSV columns: instance,solver,time_ms,iterations,status,potential,min_distance."""
    rows = read_csv(path, HISTOGRAM_COLUMNS, "histogram")
    solvers: dict = {}
    for r in rows:
        solvers.setdefault(r["solver"], []).append(r)
    times_all = [_num(r["time_ms"]) for r in rows if r["status"] == "converged"]
    times_all = [t for t in times_all if t > 0 and math.isfinite(t)]
    if not times_all:
        raise ValueError(f"{os.fspath(path)}: no converged rows with a positive time_ms")
    lo, hi = min(times_all), max(times_all)
    if hi <= lo:
        lo, hi = lo / 1.5, hi * 1.5
    edges = np.logspace(math.log10(lo) - 0.02, math.log10(hi) + 0.02, bins + 1)
    fig = _figure(size, dpi, layout="constrained")
    ax = fig.add_subplot(1, 1, 1)
    colors = _colors(len(solvers))
    for (name, rs), color in zip(solvers.items(), colors):
        ok = [r for r in rs if r["status"] == "converged"]
        t = np.array([_num(r["time_ms"]) for r in ok])
        t = t[np.isfinite(t) & (t > 0)]
        failed = len(rs) - len(ok)
        label = (f"{name}: mean (converged) {t.mean():.3g} ms (sd {t.std(ddof=1) if len(t) > 1 else 0:.2g}), "
                 f"median {np.median(t):.3g} ms, n = {len(t)}" + (f", {failed} failed" if failed else "")) \
            if len(t) else f"{name}: no converged solves ({failed} failed)"
        ax.hist(t, bins=edges, color=color, alpha=0.6, label=label, edgecolor=color)
        if len(t):
            ax.axvline(t.mean(), color=color, ls="--", lw=1.5)
    ax.set_xscale("log")
    _plain_log_ticks(ax.xaxis)
    ax.set_xlabel("solve time [ms] (log scale)")
    ax.set_ylabel("instances")
    ax.grid(True, which="both", alpha=0.25)
    ax.legend(fontsize=9, loc="best")
    n = len({r["instance"] for r in rows})
    ax.set_title(title or f"solve time over {n} instances ({os.path.basename(os.fspath(path))})", fontsize=11)
    return fig


def _fit_exponent(x: np.ndarray, y: np.ndarray) -> Optional[float]:
    ok = np.isfinite(x) & np.isfinite(y) & (x > 0) & (y > 0)
    if ok.sum() < 2 or len(set(x[ok])) < 2:
        return None
    slope, _ = np.polyfit(np.log(x[ok]), np.log(y[ok]), 1)
    return float(slope)


def scaling(path, size: Size = (1300, 560), dpi: int = DPI, title: Optional[str] = None):
    """Per-solve and per-iteration time against the number of agents, log-log,
    one line per solver and variant (median over repeated rows), with the
    fitted exponent in the legend; non-converged points hollow. Field and
    crowd rows (the decomposed solve) add the largest component to the label.
    CSV columns: agents,solver,variant,per_iteration_ms,per_solve_ms,iterations,status
    (and optionally components,largest_component,memory_mb,certificate_gap)."""
    rows = read_csv(path, SCALING_COLUMNS, "scaling")
    groups: dict = {}
    for r in rows:
        groups.setdefault((r["solver"], r["variant"]), []).append(r)
    fig = _figure(size, dpi, layout="constrained")
    axes = fig.subplots(1, 2)
    colors = _colors(len(groups))
    markers = "osD^v<>p*h"
    for g, ((solver, variant), rs) in enumerate(groups.items()):
        by_n: dict = {}
        for r in rs:
            by_n.setdefault(int(_num(r["agents"])), []).append(r)
        ns = np.array(sorted(by_n), dtype=float)
        for ax, column in zip(axes, ("per_solve_ms", "per_iteration_ms")):
            y = np.array([np.median([_num(r[column]) for r in by_n[int(n)]]) for n in ns])
            ok = np.array([all(r["status"] == "converged" for r in by_n[int(n)]) for n in ns])
            # Per iteration: every point, as `bench scaling` fits it (a cost per
            # iteration means the same converged or not); per solve: converged ones.
            fit = np.ones_like(ok) if column == "per_iteration_ms" else ok
            slope = _fit_exponent(ns[fit], y[fit]) if fit.any() else None
            label = f"{solver} ({variant})" + (f", exponent {slope:.2f}" if slope is not None else "")
            largest = [_num(r.get("largest_component")) for r in rs]
            largest = [v for v in largest if not math.isnan(v)]
            if largest and column == "per_solve_ms":
                label += f", largest component {int(max(largest))}"
            ax.plot(ns, y, "-", color=colors[g], lw=1.5, label=label)
            m = markers[g % len(markers)]
            ax.plot(ns[ok], y[ok], m, color=colors[g], ms=7, ls="none")
            ax.plot(ns[~ok], y[~ok], m, mfc="none", mec=colors[g], ms=7, ls="none")
    counts = sorted({int(_num(r["agents"])) for r in rows if _num(r["agents"]) > 0})
    for ax, what in zip(axes, ("time per solve [ms]", "time per iteration [ms]")):
        ax.set_xscale("log")
        ax.set_yscale("log")
        _plain_log_ticks(ax.yaxis)
        ax.set_xticks(counts, [str(n) for n in counts])
        ax.xaxis.set_minor_formatter(plt.NullFormatter())
        ax.set_xlabel("agents N (log)")
        ax.set_ylabel(what + " (log)")
        ax.grid(True, which="both", alpha=0.25)
        ax.legend(fontsize=8, loc="upper left")
    fig.suptitle(title or f"scaling in the number of agents ({os.path.basename(os.fspath(path))}; "
                 "hollow: not converged)", fontsize=11)
    return fig
