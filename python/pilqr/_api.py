# SPDX-License-Identifier: BSD-3-Clause
"""solve, verify and mpc: the CLI's commands as functions."""
from __future__ import annotations

import difflib
import json
import math
import numbers
import os

import numpy as np
from collections.abc import Callable, Mapping
from typing import Any, Optional, Union

from . import _pilqr
from ._game import as_game
from ._paths import check_outputs
from ._pilqr import Game
from ._results import Certificate, MpcResult, Result

__all__ = ["solve", "verify", "mpc", "solver_options"]


def _check_keywords(function: str, given: Mapping[str, Any], own: tuple) -> None:
    """A keyword that is neither the function's own nor a solver option is a
    TypeError, with the closest name of either kind (a misspelt keyword would
    otherwise read as an unknown solver option)."""
    options = {o["name"] for o in _pilqr.solver_option_table()}
    for key in given:
        if key in options:
            continue
        close = difflib.get_close_matches(key, sorted(options | set(own)), n=1, cutoff=0.6)
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        raise TypeError(f"{function}() got an unexpected keyword argument '{key}'{hint}; solver options: "
                        "pilqr.solver_options()")


def _optional_int(name: str, value: Any) -> Optional[int]:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    return int(value)


def _optional_float(name: str, value: Any) -> Optional[float]:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a number, got {value!r}")
    return float(value)


def solve(
    game: Union[Game, str, os.PathLike, Mapping],
    solver: str = "auto",
    equilibrium: str = "open_loop",
    warm_start: Union[str, Result, Any, None] = None,
    verify: bool = False,
    symmetrize: bool = False,
    max_iterations: Optional[int] = None,
    tolerance: Optional[float] = None,
    options: Optional[Mapping[str, Any]] = None,
    mode: str = "centralized",
    joint_step: bool = False,
    equilibria: Optional[int] = None,
    select: str = "lowest_potential",
    previous: Union[Result, str, os.PathLike, Any, None] = None,
    **solver_options: Any,
) -> Result:
    """Solve a game, as ``pilqr solve`` does.

    ``solver``: ``"auto"`` (Potential iLQR for potential games, iLQGames
    otherwise), ``"potential_ilqr"`` or ``"ilqgames"``; ``equilibrium`` (for
    iLQGames): ``"open_loop"`` or ``"feedback"``; ``warm_start`` (for
    iLQGames): ``"potential"`` (the default: from the symmetrized game's
    Potential iLQR solution) or ``"none"``, or the controls to start from
    (either solver): a :class:`Result` (agents matched by name), a (K, m)
    array of joint controls, or one (K, m_i) array per agent, like
    ``pilqr solve --init``; ``symmetrize``: average each pair's two weights
    and solve that potential game; ``verify``: add the Nash certificate
    (``result.nash``); ``mode``: ``"centralized"`` (one joint solve) or
    ``"decentralized"`` (each agent best-responds to its neighbours' plans in
    Gauss-Seidel sweeps, ``pilqr solve --mode decentralized``,
    docs/decentralized.md; ``result.log`` then has the potential after each
    sweep); ``joint_step``: when the game splits into independent groups of
    agents, one regularization and step size for all of them, so the iterates
    are those of the joint solve (``pilqr solve --joint-step``,
    docs/scaling.md); ``equilibria``: enumerate up to that many distinct
    certified equilibria (``pilqr solve --equilibria N``, docs/equilibria.md):
    ``result.equilibria`` lists them by potential, the result itself is the
    one ``select`` picks: ``"lowest_potential"`` (the default),
    ``"total_cost"``, ``"agent:NAME"`` (that agent's lowest own cost) or
    ``"closest"`` (nearest to ``previous``: a :class:`Result`, a result JSON
    path, or a (K+1, n) joint state array; ``"closest:PATH"`` also works).
    Every solver option (:func:`pilqr.solver_options`,
    docs/solver-options.md) is a keyword, e.g. ``dynamics_curvature=False``,
    or an entry of the ``options`` dict; unset ones default to the
    scenario's ``solver:`` block, else the built-in defaults.

    The GIL is released while the C++ solver runs, unless an agent has a
    Python model. Ctrl-C stops the solve within a few milliseconds and raises
    :class:`pilqr.Interrupted` (a KeyboardInterrupt) with the best iterate on
    ``e.result``; ``time_budget=SECONDS`` stops it at a deadline instead
    (status ``time_budget``, docs/algorithm.md). Raises ValueError with the CLI's message on bad input
    (e.g. Potential iLQR requested for a non-potential game).
    """
    _check_keywords("solve", solver_options, _SOLVE_KEYWORDS)
    g = as_game(game)
    if not isinstance(joint_step, bool):
        raise ValueError(f"joint_step must be True or False, got {joint_step!r}")
    merged = dict(options) if options is not None else {}
    merged.update(solver_options)
    initial = None
    if warm_start is not None and not isinstance(warm_start, str):
        initial, warm_start = _initial_controls(g, warm_start), None
    count = _optional_int("equilibria", equilibria) or 0
    if count < 0:
        raise ValueError(f"equilibria must be a positive count, got {equilibria!r}")
    rule, agent, previous_states = _selection(g, select, previous)
    if rule != "lowest_potential" and count == 0:
        raise ValueError("select chooses among equilibria: give equilibria=N as well")
    native = _pilqr.solve(
        g,
        solver=solver,
        equilibrium=equilibrium,
        warm_start=warm_start,
        symmetrize=bool(symmetrize),
        verify=bool(verify),
        max_iterations=_optional_int("max_iterations", max_iterations),
        tolerance=_optional_float("tolerance", tolerance),
        options=merged or None,
        initial_controls=initial,
        mode=mode,
        joint_step=joint_step,
        equilibria=count,
        select=rule,
        select_agent=agent,
        previous_states=previous_states,
    )
    if native.interrupted:
        raise Interrupted(Result(native))
    return Result(native)


class Interrupted(KeyboardInterrupt):
    """Ctrl-C (SIGINT) during :func:`solve`: the C++ solve stopped within a
    few milliseconds; ``result`` is its best iterate (status ``interrupted``).
    A KeyboardInterrupt, so a plain ``except KeyboardInterrupt`` catches it."""

    def __init__(self, result: "Result"):
        super().__init__("solve interrupted; its best iterate is on .result")
        self.result = result


_SOLVE_KEYWORDS = ("game", "solver", "equilibrium", "warm_start", "verify", "symmetrize", "max_iterations",
                   "tolerance", "options", "mode", "joint_step", "equilibria",
                   "select", "previous")
_MPC_KEYWORDS = ("game", "horizon_steps", "duration", "noise", "seed", "rate", "goal_tolerance", "record_plans",
                 "warm_start", "plant_time_scale", "max_iterations", "tolerance", "options", "on_waypoint",
                 "progress", "waypoints", "equilibria", "switch_margin", "initial_plan", "initial_time_budget",
                 "constraint_backoff", "noise_model")


def _selection(game: Game, select: Any, previous: Any):
    """``select=`` and ``previous=`` as (rule, agent index, previous joint states or None)."""
    if not isinstance(select, str):
        raise ValueError(f"select must be a string, got {select!r}")
    if select in ("lowest_potential", "total_cost"):
        return select, -1, None
    if select.startswith("agent:"):
        name = select[len("agent:"):]
        names = list(game.agent_names)
        if name not in names:
            raise ValueError(f"select: no agent {name!r} in the game (agents: {', '.join(names)})")
        return "agent", names.index(name), None
    if select == "closest" or select.startswith("closest:"):
        source = select[len("closest:"):] if select.startswith("closest:") else previous
        if source is None or source == "":
            raise ValueError("select='closest' needs previous= (a Result, a result path or joint states)")
        if isinstance(source, (str, os.PathLike)):
            from ._results import load_result

            source = load_result(source)
        if isinstance(source, Result):
            by_name = {a.name: a.states for a in source.agents}
            missing = [n for n in game.agent_names if n not in by_name]
            if missing:
                raise _pilqr.InputError(f"previous: the result has no agent {missing[0]!r}")
            states = np.hstack([np.asarray(by_name[n], dtype=float) for n in game.agent_names])
        else:
            states = np.asarray(source, dtype=float)
        if states.ndim != 2:
            raise _pilqr.InputError(f"previous: expected (rows, n) joint states, got shape {states.shape}")
        return "closest", -1, states
    raise ValueError(
        f"select must be lowest_potential, total_cost, agent:NAME or closest (with previous=), got {select!r}"
    )


def solver_options() -> list:
    """Every solver option, as the scenario's ``solver:`` block, the CLI
    (``--name-with-dashes``) and :func:`solve`'s keywords take them: a list of
    dicts with ``name``, ``description``, ``kind``, ``default`` and ``flag``."""
    return _pilqr.solver_option_table()


def _initial_controls(game: Game, start: Any) -> np.ndarray:
    """``warm_start=`` as a (K, m) array of joint controls."""
    if isinstance(start, Result):
        by_name = {a.name: a.controls for a in start.agents}
        names = game.agent_names
        missing = [n for n in names if n not in by_name]
        if missing:
            raise _pilqr.InputError(f"warm_start: the result has no agent {missing[0]!r} (agents: {', '.join(by_name)})")
        start = [by_name[n] for n in names]
    if isinstance(start, (list, tuple)) and len(start) == len(game.agent_names) and all(
        np.ndim(a) == 2 for a in start
    ):
        try:
            start = np.hstack([np.asarray(a, dtype=float) for a in start])
        except ValueError as e:
            raise _pilqr.InputError(f"warm_start: per-agent control arrays do not line up: {e}") from None
    try:
        controls = np.asarray(start, dtype=float)
    except (TypeError, ValueError):
        raise _pilqr.InputError(
            f"warm_start: expected 'potential', 'none', a Result or a (K, m) control array, got {type(start).__name__}"
        ) from None
    if controls.ndim != 2:
        raise _pilqr.InputError(f"warm_start: expected a (K, m) control array, got shape {controls.shape}")
    return controls


def verify(
    game: Union[Game, str, os.PathLike, Mapping],
    result_or_path: Union[Result, str, os.PathLike, Mapping],
    tolerance: float = 1e-6,
) -> Certificate:
    """Is a result an open-loop Nash equilibrium of the game? As ``pilqr verify``:
    each agent's best response to the others' reported controls, on the rollout
    of the reported controls from the game's x0 (reported states that differ
    from it give a warning). ``result_or_path``: a :class:`Result`, a result
    JSON path, or a result document (dict). The result is validated against the
    game with the CLI's messages (ValueError)."""
    g = as_game(game)
    tol = _optional_float("tolerance", tolerance)
    if tol is None or not tol >= 0.0:
        raise ValueError("tolerance must be non-negative")
    if isinstance(result_or_path, (str, os.PathLike)):
        d = _pilqr.verify_file(g, os.fspath(result_or_path), tol)
    elif isinstance(result_or_path, Result):
        d = _pilqr.verify_string(g, result_or_path.to_json(log=False), "<result>", tol)
    elif isinstance(result_or_path, Mapping):
        d = _pilqr.verify_string(g, json.dumps(result_or_path), "<result>", tol)
    else:
        raise TypeError(f"expected a pilqr.Result, a result path or a result dict, got {type(result_or_path).__name__}")
    return Certificate._from_native(d)


_WAYPOINT_HEADER = "t,agent,x,y,z,yaw"


def _nonnegative(name: str, value: Any) -> float:
    v = _optional_float(name, value)
    if v is None or not (v >= 0.0 and math.isfinite(v)):
        raise ValueError(f"{name} must be a non-negative number, got {value!r}")
    return v


def mpc(
    game: Union[Game, str, os.PathLike, Mapping],
    horizon_steps: Optional[int] = None,
    duration: Optional[float] = None,
    noise: Optional[float] = None,
    seed: Optional[int] = None,
    rate: Optional[float] = None,
    goal_tolerance: Optional[float] = None,
    record_plans: bool = True,
    warm_start: bool = True,
    plant_time_scale: float = 1.0,
    max_iterations: Optional[int] = None,
    tolerance: Optional[float] = None,
    options: Optional[Mapping[str, Any]] = None,
    on_waypoint: Optional[Callable[[dict], Any]] = None,
    progress: Optional[Callable[[float, float], Any]] = None,
    waypoints: Union[str, os.PathLike, None] = None,
    equilibria: Optional[int] = None,
    switch_margin: float = 0.05,
    initial_plan: bool = True,
    initial_time_budget: float = 0.0,
    constraint_backoff: Optional[float] = None,
    noise_model: Optional[str] = None,
    **solver_options: Any,
) -> MpcResult:
    """Receding-horizon planning in closed loop, as ``pilqr mpc``.

    Defaults as the CLI: ``horizon_steps`` the scenario's ``mpc.horizon_steps``,
    else its ``horizon``; ``duration`` (s) ``mpc.duration``, else three times
    the horizon time; ``noise`` (std. dev. per plant step) ``mpc.noise``, else
    0; ``noise_model`` (``"state"``: on every state entry after each step;
    ``"input"``: on every control entry, within its bounds, before the plant
    integrates it) ``mpc.noise_model``, else ``"state"``; ``seed`` ``mpc.seed``, else 1; ``rate`` (replans per second)
    ``mpc.rate``, else 1/dt; ``goal_tolerance`` (m) ``mpc.goal_tolerance``,
    else 0.1. ``record_plans=False`` is ``--no-plans``; ``warm_start=False``
    starts each replan from zero controls; ``plant_time_scale`` scales the
    plant's step (model mismatch). ``on_waypoint(w)`` receives each waypoint
    as a dict (time, agent, x, y, z, yaw) as soon as it is planned;
    ``progress(t, duration)`` after each replan; ``waypoints`` writes the
    waypoint CSV (``t,agent,x,y,z,yaw``) like ``--waypoints FILE``, checked
    before the run as the CLI checks it (never the scenario file; a folder
    that exists and can be written). ``equilibria=N`` keeps each close
    pair's passing order and side across replans (``pilqr mpc --equilibria``,
    docs/equilibria.md): N other classes solved per replan, a switch only to
    one better by ``switch_margin`` (relative potential); the run's
    ``topology_switches`` counts the plans that flipped a pair either way.
    ``initial_plan`` (default True, as the CLI; False is ``--no-initial-plan``)
    solves once at rest before the first step, within ``initial_time_budget``
    seconds (``--initial-time-budget``; 0: no limit but the iteration caps);
    the run's ``initial_plan`` says how it ended. ``constraint_backoff`` (m)
    plans hard constraints tighter for the noise (default: three standard
    deviations of one step's noise in position, 3 x ``noise`` for state noise;
    docs/mpc.md, "Noise"). Solver options: keywords or ``options``, as :func:`solve`.
    """
    _check_keywords("mpc", solver_options, _MPC_KEYWORDS)
    check_outputs([("waypoints", waypoints)], [game])
    g = as_game(game)
    merged = dict(options) if options is not None else {}
    merged.update(solver_options)
    d = g.mpc_defaults

    def positive(name, value, integer=False):
        v = _optional_int(name, value) if integer else _optional_float(name, value)
        if v is not None and not v > 0:
            raise ValueError(f"{name} must be positive")
        return v

    plan_horizon = positive("horizon_steps", horizon_steps, integer=True)
    plan_horizon = plan_horizon or d["horizon_steps"] or g.horizon
    dur = positive("duration", duration) or d["duration"] or 3.0 * g.horizon * g.dt
    n = _optional_float("noise", noise)
    if n is not None and n < 0:
        raise ValueError("noise must be non-negative")
    n = n if n is not None else (d["noise"] if d["noise"] is not None else 0.0)
    model = noise_model if noise_model is not None else (d["noise_model"] or "state")
    if model not in ("state", "input"):
        raise ValueError(f"noise_model must be 'state' or 'input', got {noise_model!r}")
    s = _optional_int("seed", seed)
    s = s if s is not None else (d["seed"] if d["seed"] is not None else 1)
    r = positive("rate", rate) or d["rate"]
    tol_goal = positive("goal_tolerance", goal_tolerance) or d["goal_tolerance"] or 0.1
    scale = _optional_float("plant_time_scale", plant_time_scale)
    if scale is None or not scale > 0:
        raise ValueError("plant_time_scale must be positive")

    if not isinstance(initial_plan, bool):
        raise ValueError(f"initial_plan must be True or False, got {initial_plan!r}")

    rows: list = []
    callback = on_waypoint
    if waypoints is not None:

        def callback(w, _user=on_waypoint):
            rows.append(f"{w['time']:.4f},{w['agent']},{w['x']:.6f},{w['y']:.6f},{w['z']:.6f},{w['yaw']:.6f}")
            if _user is not None:
                _user(w)
    native = _pilqr.run_closed_loop(
        g,
        plan_horizon=int(plan_horizon),
        duration=float(dur),
        rate=r,
        noise=float(n),
        noise_model=model,
        seed=int(s) & 0xFFFFFFFF,
        goal_tolerance=float(tol_goal),
        record_plans=bool(record_plans),
        warm_start=bool(warm_start),
        plant_time_scale=float(scale),
        max_iterations=_optional_int("max_iterations", max_iterations),
        tolerance=_optional_float("tolerance", tolerance),
        equilibria=_optional_int("equilibria", equilibria) or 0,
        switch_margin=float(switch_margin),
        initial_plan=bool(initial_plan),
        initial_time_budget=_nonnegative("initial_time_budget", initial_time_budget),
        constraint_backoff=None if constraint_backoff is None else _nonnegative("constraint_backoff",
                                                                                constraint_backoff),
        options=merged or None,
        on_waypoint=callback,
        progress=progress,
    )
    if waypoints is not None:
        with open(waypoints, "w") as out:
            out.write(_WAYPOINT_HEADER + "\n")
            for row in rows:
                out.write(row + "\n")
    return MpcResult(native)
