# SPDX-License-Identifier: BSD-3-Clause
"""Games from scenario files, from Python objects and from dicts.

A game built in Python is written out as a scenario document and read by the
C++ scenario loader, so it gets every check and message of the YAML format
(docs/scenario-format.md); only the line numbers are left out, since they
would point into generated text. Agents whose dynamics is a model object
(a :class:`pilqr.PythonDynamics`, or a built-in from :func:`make_dynamics`)
enter the loader as a built-in stand-in, and their vectors and weights are
checked here with the loader's messages before the model replaces the
stand-in.
"""
from __future__ import annotations

import dataclasses
import json
import math
import numbers
import os
from collections.abc import Mapping, Sequence
from typing import Any, Optional, Union

import numpy as np

from . import _pilqr
from ._pilqr import Dynamics, Game, InputError

__all__ = [
    "Agent",
    "Proximity",
    "load_scenario",
    "loads_scenario",
    "make_game",
    "game_from_dict",
    "game_to_dict",
]

ArrayLike = Any


@dataclasses.dataclass(kw_only=True)
class Agent:
    """One agent, as in a scenario's ``agents`` list.

    ``dynamics`` is a model name (``"unicycle"``, ...; ``params`` as in the
    YAML) or a model object (:class:`pilqr.PythonDynamics`, or
    :func:`pilqr.make_dynamics`). ``Q``, ``R``, ``Qf``: a diagonal (list of
    n) or a full n x n matrix; ``Qf`` defaults to ``Q``, ``u_ref`` to zeros.
    ``costs``: more terms of the agent's own cost, as the scenario's ``costs:``
    list (dicts with a ``type``, docs/scenario-format.md "Cost term types").
    """

    name: str
    dynamics: Union[str, Dynamics]
    x0: ArrayLike
    goal: ArrayLike
    Q: ArrayLike
    R: ArrayLike
    Qf: Optional[ArrayLike] = None
    u_ref: Optional[ArrayLike] = None
    params: Optional[Mapping[str, float]] = None
    costs: Optional[Sequence[Mapping]] = None

    def to_dict(self) -> dict:
        d = {"name": self.name, "dynamics": self.dynamics}
        if self.params:
            d["params"] = dict(self.params)
        d["x0"] = self.x0
        d["goal"] = self.goal
        if self.u_ref is not None:
            d["u_ref"] = self.u_ref
        d["Q"] = self.Q
        d["R"] = self.R
        if self.Qf is not None:
            d["Qf"] = self.Qf
        if self.costs:
            d["costs"] = [dict(c) for c in self.costs]
        return d


@dataclasses.dataclass(kw_only=True)
class Proximity:
    """A proximity coupling: ``agents`` is ``"all"`` or a list of names (every
    unordered pair among them); ``weight`` one number for every agent, or a
    dict of each agent's own weight (an asymmetric, non-potential game when
    they differ)."""

    d_prox: float
    weight: Union[float, Mapping[str, float]]
    agents: Union[str, Sequence[str]] = "all"

    def to_dict(self) -> dict:
        weight = dict(self.weight) if isinstance(self.weight, Mapping) else self.weight
        agents = self.agents if isinstance(self.agents, str) else list(self.agents)
        return {"type": "proximity", "agents": agents, "d_prox": self.d_prox, "weight": weight}


def load_scenario(path: Union[str, os.PathLike]) -> Game:
    """The game of a scenario YAML file (raises :class:`pilqr.InputError`, a
    ValueError, with the CLI's message naming the field and line)."""
    return _pilqr.load_scenario_file(os.fspath(path))


def loads_scenario(text: str, source: str = "<string>") -> Game:
    """The game of scenario YAML text; ``source`` names it in error messages."""
    return _pilqr.load_scenario_string(text, source)


def make_game(
    agents: Sequence[Union[Agent, Mapping]],
    couplings: Sequence[Union[Proximity, Mapping]] = (),
    *,
    dt: float,
    horizon: int,
    integrator: str = "rk4",
    name: str = "scenario",
    constraints: Sequence[Mapping] = (),
    solver: Optional[Mapping] = None,
    mpc: Optional[Mapping] = None,
) -> Game:
    """A game from Python objects (:class:`Agent`, :class:`Proximity`, or dicts
    with the scenario format's fields). ``constraints``: the scenario's
    ``constraints:`` list, one dict per entry by its ``type`` (any type of
    :func:`pilqr.constraint_types`), e.g. ``{"type": "obstacle", "agents":
    "all", "center": [0, 0], "radius": 1}``."""
    doc: dict = {"name": name, "dt": dt, "horizon": horizon, "integrator": integrator, "agents": list(agents)}
    if couplings:
        doc["couplings"] = list(couplings)
    if constraints:
        doc["constraints"] = [dict(c) for c in constraints]
    if solver is not None:
        doc["solver"] = dict(solver)
    if mpc is not None:
        doc["mpc"] = dict(mpc)
    return game_from_dict(doc)


# --- the scenario document -------------------------------------------------

# Validated against the model itself (not the stand-in), bounds included.
_MODEL_KEYS = ("dynamics", "params", "x0", "goal", "u_ref", "Q", "R", "Qf", "u_min", "u_max", "x_min", "x_max",
               "costs", "noise_scale")
# The built-in stand-in an agent with a model object enters the loader as.
_STAND_IN = {"dynamics": "double_integrator", "x0": [0.0] * 4, "goal": [0.0] * 4, "Q": [1.0] * 4, "R": [1.0] * 2}


def _plain(value: Any) -> Any:
    """Dataclasses to dicts and NumPy values to Python ones; other values as they are."""
    if isinstance(value, (Agent, Proximity)):
        return _plain(value.to_dict())
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def _yaml(value: Any, path: str) -> str:
    """Flow-style YAML (JSON plus .nan/.inf), so the loader sees exactly the values given."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        f = float(value)
        if math.isnan(f):
            return ".nan"
        if math.isinf(f):
            return ".inf" if f > 0 else "-.inf"
        return repr(f)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, Mapping):
        items = ", ".join(f"{json.dumps(str(k))}: {_yaml(v, _join(path, str(k)))}" for k, v in value.items())
        return "{" + items + "}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_yaml(v, f"{path}[{i}]") for i, v in enumerate(value)) + "]"
    raise _input_error("<game>", path, f"cannot be given as a {type(value).__name__}")


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def _strip_line(error: InputError, source: str) -> InputError:
    """The loader's error without the line number (which points into generated text)."""
    text = str(error)
    field = getattr(error, "field", "")
    message = text
    marker = (field + ": ") if field else None
    if marker and marker in text:
        message = text[text.index(marker) + len(marker):]
    elif text.startswith(source):
        rest = text[len(source):]
        if rest.startswith(":"):
            rest = rest[1:]
            digits = len(rest) - len(rest.lstrip("0123456789"))
            rest = rest[digits:]
        message = rest[2:] if rest.startswith(": ") else rest.lstrip(": ")
    return _input_error(source, field, message)


def _input_error(source: str, field: str, message: str) -> InputError:
    prefix = source + ": " if source else ""
    error = InputError(prefix + (field + ": " if field else "") + message)
    error.source, error.line, error.field = source, 0, field
    return error


def game_from_dict(doc: Mapping, source: str = "<game>") -> Game:
    """A game from a dict in the scenario format (what ``yaml.safe_load`` of a
    scenario file gives); agents' ``dynamics`` may also be model objects."""
    if not isinstance(doc, Mapping):
        raise _input_error(source, "", "a scenario must be a YAML mapping with dt, horizon and agents")
    doc = dict(doc)
    models: list[tuple[int, Dynamics, dict]] = []
    agents = doc.get("agents")
    if isinstance(agents, (list, tuple)):
        agents = [_plain(a) if isinstance(a, (Agent, Proximity)) else a for a in agents]
        plain_agents = []
        for i, agent in enumerate(agents):
            if isinstance(agent, Mapping) and isinstance(agent.get("dynamics"), Dynamics):
                models.append((i, agent["dynamics"], dict(agent)))
                stand_in = {k: v for k, v in agent.items() if k not in _MODEL_KEYS}
                stand_in.update(_STAND_IN)
                plain_agents.append(stand_in)
            else:
                plain_agents.append(agent)
        doc["agents"] = plain_agents
    text = _yaml(_plain(doc), "")
    try:
        game = _pilqr.load_scenario_string(text, source)
    except InputError as e:
        raise _strip_line(e, source) from None
    for i, model, agent in models:
        game = _with_model(game, i, model, agent, source)
    return game


def _with_model(game: Game, i: int, model: Dynamics, agent: Mapping, source: str) -> Game:
    path = f"agents[{i}]"
    nx, nu = model.state_dim, model.control_dim
    state = f"dynamics '{model.name}' state"
    control = f"dynamics '{model.name}' control"

    def fail(field: str, message: str):
        raise _input_error(source, field, message)

    if agent.get("params"):
        fail(f"{path}.params", f"a model object takes no params (dynamics '{model.name}')")
    if agent.get("costs"):
        # The terms are built for the agent's sizes by the loader, which sees only the stand-in.
        fail(f"{path}.costs", f"not supported with a model object yet (dynamics '{model.name}'); "
                              "use a built-in dynamics name")
    if agent.get("noise_scale"):
        fail(f"{path}.noise_scale", f"not supported with a model object yet (dynamics '{model.name}'); "
                                    "use a built-in dynamics name")
    for key in ("x0", "goal", "Q", "R"):
        if key not in agent:
            fail(path, f"missing required field '{key}'")
    x0 = _sized_vector(agent["x0"], f"{path}.x0", nx, state, fail)
    goal = _sized_vector(agent["goal"], f"{path}.goal", nx, state, fail)
    u_ref = _sized_vector(agent["u_ref"], f"{path}.u_ref", nu, control, fail) if "u_ref" in agent else np.zeros(nu)
    Q = _weight_matrix(agent["Q"], f"{path}.Q", nx, False, fail)
    R = _weight_matrix(agent["R"], f"{path}.R", nu, True, fail)
    Qf = _weight_matrix(agent["Qf"], f"{path}.Qf", nx, False, fail) if "Qf" in agent else Q
    u_min, u_max = _bounds(agent, path, "u_min", "u_max", nu, control, fail)
    x_min, x_max = _bounds(agent, path, "x_min", "x_max", nx, state, fail)
    try:
        return _pilqr.with_agent_model(game, i, model, model.name, x0, goal, u_ref, Q, R, Qf, u_min, u_max, x_min,
                                       x_max)
    except InputError as e:
        raise _strip_line(e, source) from None


def _kind(value: Any) -> str:
    if isinstance(value, Mapping):
        return "a mapping"
    if isinstance(value, (list, tuple)):
        return "a list"
    if value is None:
        return "empty"
    return f"'{_scalar_text(value)}'"


def _scalar_text(value: Any) -> str:
    text = _yaml(value, "")
    return text[1:-1] if isinstance(value, str) else text


def _number(value: Any, field: str, fail) -> float:
    value = _plain(value)
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        if isinstance(value, (Mapping, list, tuple)) or value is None:
            fail(field, f"expected a number, got {_kind(value)}")
        fail(field, f"expected a number, got '{_scalar_text(value)}'")
    f = float(value)
    if not math.isfinite(f):
        fail(field, f"must be a finite number, got '{_scalar_text(value)}'")
    return f


def _vector(value: Any, field: str, fail) -> np.ndarray:
    value = _plain(value)
    if not isinstance(value, (list, tuple)):
        fail(field, f"expected a list, got {_kind(value)}")
    return np.array([_number(v, f"{field}[{k}]", fail) for k, v in enumerate(value)], dtype=float)


def _bounds(agent: Mapping, path: str, lo_key: str, hi_key: str, dim: int, what: str, fail):
    """A Python model's bounds, by the loader's rules (docs/constraints.md):
    empty arrays when neither is given, else both of length dim."""
    if lo_key not in agent and hi_key not in agent:
        return np.zeros(0), np.zeros(0)
    out = []
    for key, lower in ((lo_key, True), (hi_key, False)):
        field = f"{path}.{key}"
        if key not in agent:
            out.append(np.full(dim, -math.inf if lower else math.inf))
            continue
        value = _plain(agent[key])
        if not isinstance(value, (list, tuple)):
            fail(field, f"expected a list, got {_kind(value)}")
        v = []
        for k, e in enumerate(value):
            x = float(e) if isinstance(e, numbers.Real) and not isinstance(e, bool) and math.isinf(e) else _number(
                e, f"{field}[{k}]", fail)
            if x == (math.inf if lower else -math.inf):
                fail(f"{field}[{k}]", f"a {'lower' if lower else 'upper'} bound of {'.inf' if lower else '-.inf'} "
                     f"admits no value (use {'-.inf' if lower else '.inf'} for none)")
            v.append(x)
        if len(v) != dim:
            fail(field, f"has {len(v)} entries, but {what} has {dim}")
        out.append(np.array(v, dtype=float))
    for e in range(dim):
        if out[0][e] > out[1][e]:
            fail(f"{path}.{lo_key if lo_key in agent else hi_key}[{e}]",
                 f"{lo_key}[{e}] = {_g(out[0][e])} is above {hi_key}[{e}] = {_g(out[1][e])}")
    return out[0], out[1]


def _sized_vector(value: Any, field: str, dim: int, what: str, fail) -> np.ndarray:
    v = _vector(value, field, fail)
    if v.size != dim:
        fail(field, f"has {v.size} entries, but {what} has {dim}")
    return v


def _g(x: float) -> str:
    """C++ iostream's default formatting of a double (6 significant digits)."""
    return f"{x:g}"


def _weight_matrix(value: Any, field: str, dim: int, definite: bool, fail) -> np.ndarray:
    value = _plain(value)
    if not isinstance(value, (list, tuple)):
        fail(field, f"expected a list, got {_kind(value)}")
    if len(value) != dim:
        fail(field, f"expected {dim} diagonal entries or {dim} rows of {dim}, got {len(value)} entries")
    if dim > 0 and isinstance(value[0], (list, tuple)):
        rows = []
        for r, row in enumerate(value):
            v = _vector(row, f"{field}[{r}]", fail)
            if v.size != dim:
                fail(f"{field}[{r}]", f"row has {v.size} entries, expected {dim}")
            rows.append(v)
        M = np.array(rows)
    else:
        M = np.diag(_vector(value, field, fail))
    scale = max(1.0, float(np.abs(M).max())) if M.size else 1.0
    for r in range(dim):
        for c in range(r + 1, dim):
            if abs(M[r, c] - M[c, r]) > 1e-9 * scale:
                fail(field, f"must be symmetric, but entry [{r}][{c}] = {_g(M[r, c])} and [{c}][{r}] = {_g(M[c, r])}")
    sym = 0.5 * (M + M.T)
    min_eig = float(np.linalg.eigvalsh(sym).min()) if dim else 0.0
    if definite and not min_eig > 1e-12 * scale:
        fail(field, f"must be positive definite (smallest eigenvalue {_g(min_eig)})")
    if not definite and min_eig < -1e-12 * scale:
        fail(field, f"must be positive semidefinite (smallest eigenvalue {_g(min_eig)})")
    return sym


def game_to_dict(game: Game) -> dict:
    """The game as a scenario-format dict (round-trips through
    :func:`game_from_dict`; Python models appear as their model objects)."""
    agents = []
    for i in range(game.agent_count):
        a = game.agent(i)
        if a["costs"]:
            # Better an error than a scenario that silently lost terms.
            raise ValueError(f"agents[{i}].costs: game_to_dict cannot write cost terms back yet "
                             f"({', '.join(a['costs'])}); keep the scenario dict the game was built from")
        model = a["model"]
        d: dict = {"name": a["name"], "dynamics": model if model.is_python else a["dynamics"]}
        if a["params"]:
            d["params"] = dict(a["params"])
        d.update(
            x0=a["x0"].tolist(),
            goal=a["goal"].tolist(),
            u_ref=a["u_ref"].tolist(),
            Q=a["Q"].tolist(),
            R=a["R"].tolist(),
            Qf=a["Qf"].tolist(),
        )
        for key in ("u_min", "u_max", "x_min", "x_max"):
            if a.get(key) is not None:
                d[key] = a[key].tolist()
        noise_scale = {model_name: a[f"{model_name}_noise_scale"].tolist() for model_name in ("state", "input")
                       if a.get(f"{model_name}_noise_scale") is not None}
        if noise_scale:
            d["noise_scale"] = noise_scale
        agents.append(d)
    couplings = []
    for c in game.couplings:
        first, second = c["agents"]
        weight: Any = c["weight_first"] if c["symmetric"] else {first: c["weight_first"], second: c["weight_second"]}
        couplings.append({"type": "proximity", "agents": [first, second], "d_prox": c["d_prox"], "weight": weight})
    doc: dict = {"name": game.name, "dt": game.dt, "horizon": game.horizon, "integrator": game.integrator,
                 "agents": agents}
    if couplings:
        doc["couplings"] = couplings
    constraints = []
    for c in game.constraints:
        # Its scenario fields: what the loader reads back (not the indices, units or geometry it derives).
        entry = {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in c.items()
                 if k not in ("agent_indices", "units", "geometry")}
        constraints.append(entry)
    if constraints:
        doc["constraints"] = constraints
    solver = {k: v for k, v in game.solver_defaults.items() if v is not None}
    if solver:
        doc["solver"] = solver
    mpc = {k: v for k, v in game.mpc_defaults.items() if v is not None}
    if mpc:
        doc["mpc"] = mpc
    return doc


def as_game(game: Any) -> Game:
    """A Game from a Game, a scenario path, or a scenario dict."""
    if isinstance(game, Game):
        return game
    if isinstance(game, (str, os.PathLike)):
        return load_scenario(game)
    if isinstance(game, Mapping):
        return game_from_dict(game)
    raise TypeError(f"expected a pilqr.Game, a scenario path or a scenario dict, got {type(game).__name__}")
