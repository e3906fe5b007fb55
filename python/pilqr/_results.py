# SPDX-License-Identifier: BSD-3-Clause
"""Result objects mirroring the result JSON (docs/result-format.md) and the
closed-loop RUN.json (docs/mpc.md), built from a solve in this process or
read from a file."""
from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from typing import Any, Optional, Union

import numpy as np

from . import _pilqr
from ._paths import check_outputs

__all__ = [
    "AgentResult",
    "Equilibrium",
    "Result",
    "AgentCertificate",
    "NashCertificate",
    "Certificate",
    "MpcAgent",
    "MpcPlan",
    "MpcResult",
    "load_result",
    "load_run",
]


def _write(path: Union[str, os.PathLike], text: str) -> None:
    """Through a temporary file and a rename, as the CLI writes its files."""
    check_outputs([("path", path)])
    path = os.fspath(path)
    temporary = f"{path}.tmp{os.getpid()}"
    try:
        with open(temporary, "w") as out:
            out.write(text)
        os.replace(temporary, path)
    except OSError as e:
        try:
            os.remove(temporary)
        except OSError:
            pass
        raise OSError(f"cannot write '{path}'") from e


def _rows(value: Any, width: Optional[int] = None) -> np.ndarray:
    """A list of rows as a float array (null entries as NaN), shape (rows, width)."""
    a = np.array([[np.nan if v is None else v for v in row] for row in value], dtype=float)
    if a.size == 0:
        a = a.reshape(0, width or 0)
    return a


def _position_dim(dynamics: str) -> int:
    """Position entries of a model named in a file: xyz for quadrotor6d, xy otherwise."""
    return 3 if dynamics == "quadrotor6d" else 2


def _float(value: Any) -> Optional[float]:
    return None if value is None else float(value)


@dataclass
class AgentResult:
    """One agent of a result: its own cost J_i, states (K+1, nx), controls (K, nu)
    and feedback gains (K, nu, n): u = u_k + K_k (x - x_k) over the joint state."""

    name: str
    dynamics: str
    cost: Optional[float]
    states: np.ndarray
    controls: np.ndarray
    gains: Optional[np.ndarray] = None
    position_dim: int = 2

    @property
    def positions(self) -> np.ndarray:
        """The position columns of the states (xy, or xyz for quadrotor6d)."""
        return self.states[:, : self.position_dim]


@dataclass
class AgentCertificate:
    """One agent's part: ``gap`` is None when its best response is no
    evidence (``best_response_ok`` False: it stopped abnormally)."""

    name: str
    cost: float
    best_response_cost: float
    gap: Optional[float]
    gradient_norm: float
    best_response_status: str
    best_response_ok: bool = True
    ok: Optional[bool] = None


@dataclass
class NashCertificate:
    """Each agent's best-response gap and own-cost gradient norm (the ``nash``
    block of the result JSON: ``gap``, ``grad``, ``max_gap`` (None when a
    best response failed: no evidence); ``generalized`` when the game has
    bounds or constraints, docs/constraints.md; ``holds`` and ``verdict`` at
    ``tolerance``, the verdict of ``pilqr verify``)."""

    gap: list
    grad: list
    max_gap: Optional[float]
    agents: list = field(default_factory=list)
    generalized: bool = False
    holds: Optional[bool] = None
    tolerance: float = 1e-6
    verdict: str = ""

    def __bool__(self) -> bool:
        # The verdict, as for Certificate: a failing (or unknown) certificate is false, whatever its gaps' list.
        return bool(self.holds)

    @classmethod
    def _from(cls, d: dict) -> "NashCertificate":
        agents = [AgentCertificate(**a) for a in d.get("agents", [])]
        return cls(gap=list(d["gap"]), grad=list(d["grad"]), max_gap=d["max_gap"], agents=agents,
                   generalized=bool(d.get("generalized", False)), holds=d.get("holds"),
                   tolerance=float(d.get("tolerance", 1e-6)), verdict=d.get("verdict", ""))


@dataclass
class Certificate(NashCertificate):
    """The verdict of :func:`pilqr.verify` (as ``pilqr verify``): ``is_nash``
    when every gap <= tolerance; ``bool(certificate)`` is the verdict.
    ``states``/``controls`` are the certified trajectory (the rollout of the
    reported controls), one array per agent."""

    is_nash: bool = False
    tolerance: float = 1e-6
    failing: list = field(default_factory=list)
    warnings: list = field(default_factory=list)
    verdict: str = ""
    diverged_at: Optional[int] = None
    states: list = field(default_factory=list)
    controls: list = field(default_factory=list)

    def __bool__(self) -> bool:
        return bool(self.is_nash)

    def __repr__(self) -> str:
        # Short: the per-agent arrays are attributes, not part of the picture.
        verdict = "Nash equilibrium" if self.is_nash else "not a Nash equilibrium"
        gap = "nan" if self.max_gap is None else f"{self.max_gap:.2e}"
        failing = f", failing: {', '.join(self.failing)}" if self.failing else ""
        return (
            f"<pilqr.Certificate: {verdict}, max gap {gap} (tolerance {self.tolerance:.0e}), "
            f"{len(self.agents)} agents{failing}>"
        )

    @classmethod
    def _from_native(cls, d: dict) -> "Certificate":
        agents = [AgentCertificate(**a) for a in d["agents"]]

        def finite(v):
            return v if v is not None and math.isfinite(v) else None

        return cls(
            gap=[finite(a.gap) for a in agents],
            grad=[finite(a.gradient_norm) for a in agents],
            max_gap=d["max_gap"],
            agents=agents,
            generalized=bool(d.get("generalized", False)),
            holds=bool(d["is_nash"]),
            is_nash=bool(d["is_nash"]),
            tolerance=float(d["tolerance"]),
            failing=list(d["failing"]),
            warnings=list(d["warnings"]),
            verdict=d["verdict"],
            diverged_at=d["diverged_at"],
            states=list(d["states"]),
            controls=list(d["controls"]),
        )


def _agents_from_doc(agents: list) -> list:
    out = []
    for a in agents:
        gains = a.get("gains")
        out.append(
            AgentResult(
                name=a["name"],
                dynamics=a.get("dynamics", ""),
                cost=_float(a.get("cost")),
                states=_rows(a["states"]),
                controls=_rows(a["controls"]),
                gains=np.array(gains, dtype=float) if gains is not None else None,
                position_dim=_position_dim(a.get("dynamics", "")),
            )
        )
    return out


@dataclass
class Equilibrium:
    """One of the equilibria of ``pilqr solve --equilibria`` (an entry of the
    result JSON's ``equilibria``, docs/equilibria.md): its ``potential``,
    ``status``, ``agents`` (states, controls, cost), ``topology`` (one dict
    per close pair: ``agents``, ``winding``, ``turn``, ``first``, ``side``,
    ``says``, ...), whether its Nash certificate held (``certified``,
    ``max_gap``) and the start it came from (``origin``)."""

    index: int
    potential: Optional[float]
    status: str
    agents: list
    topology: list
    certified: bool
    max_gap: Optional[float]
    origin: str
    duplicates: int = 0
    min_distance: Optional[float] = None
    _doc: dict = field(default_factory=dict, repr=False)
    _header: dict = field(default_factory=dict, repr=False)

    @classmethod
    def _from(cls, d: dict, header: dict) -> "Equilibrium":
        return cls(index=int(d["index"]), potential=_float(d.get("potential")), status=d.get("status", ""),
                   agents=_agents_from_doc(d["agents"]), topology=list(d.get("topology", [])),
                   certified=bool(d.get("certified", False)), max_gap=_float(d.get("max_gap")),
                   origin=d.get("origin", ""), duplicates=int(d.get("duplicates", 0)),
                   min_distance=_float(d.get("min_distance")), _doc=d, _header=header)

    def agent(self, name: str) -> AgentResult:
        for a in self.agents:
            if a.name == name:
                return a
        raise KeyError(f"no agent '{name}' (agents: {', '.join(a.name for a in self.agents)})")

    def as_result(self) -> "Result":
        """This equilibrium as an ordinary result (for :func:`pilqr.verify`, plots, ``to_json``)."""
        doc = dict(self._header)
        doc.update({k: v for k, v in self._doc.items() if k != "index"})
        return Result(doc=doc)


def _equilibria_from_doc(doc: dict):
    """(equilibria, selected, selection, enumeration, topology) of a result document."""
    listed = doc.get("equilibria")
    if listed is None:
        return [], None, None, None, None
    header = {k: doc[k] for k in ("scenario", "solver", "dt", "horizon", "integrator") if k in doc}
    selection = doc.get("selection") or {}
    return ([Equilibrium._from(e, header) for e in listed], selection.get("selected"), selection,
            doc.get("enumeration"), doc.get("topology"))


class Result:
    """A solve's result, with the result JSON's fields as attributes:
    ``status``, ``iterations``, ``stationarity`` (the solver's first-order measure,
    None for a diverged start), ``solve_time_ms``, ``potential`` (None for a
    non-potential game), ``min_distance`` (None without couplings),
    ``solver``, ``agents`` (list of :class:`AgentResult`), ``nash`` (with
    ``verify=True``), ``log``, and ``equilibrium``/``symmetrized``/
    ``warm_start`` as the JSON has them, and ``constraints`` (the result
    JSON's constraints block as a dict, docs/constraints.md; None for an
    unconstrained game). ``game`` is the game solved (the
    symmetrized copy with ``symmetrize=True``; None for a result read from a
    file). With ``equilibria=N`` (``pilqr solve --equilibria``):
    ``equilibria`` (list of :class:`Equilibrium` by potential), ``selected``
    (the index of this result among them), ``selection``, ``enumeration`` and
    ``topology`` as the JSON has them (empty / None otherwise). Iteration counters of a solve (None for a result read from a
    file): ``backward_passes``, ``forward_passes`` and ``separable_steps``
    (Potential iLQR's backward-pass steps taken group by group, the
    ``separable_tail`` option)."""

    def __init__(self, native: Optional["_pilqr.Solution"] = None, doc: Optional[dict] = None):
        self._native = native
        self._doc = doc
        if native is not None:
            self.game = native.game
            self.scenario = self.game.name
            self.status = native.status
            self.iterations = native.iterations
            self.stationarity = native.stationarity
            self.solve_time_ms = native.solve_time_ms
            self.potential = native.potential
            self.min_distance = native.min_distance
            self.solver = native.solver
            self.equilibrium = native.equilibrium
            self.symmetrized = native.symmetrized
            self.warm_start = native.warm_start
            self.warm_start_time_ms = native.warm_start_time_ms
            self.backward_passes = native.backward_passes
            self.forward_passes = native.forward_passes
            self.separable_steps = native.separable_steps
            self.dt = self.game.dt
            self.horizon = self.game.horizon
            self.integrator = self.game.integrator
            costs = native.agent_costs
            self.agents = []
            for i in range(self.game.agent_count):
                a = self.game.agent(i)
                self.agents.append(
                    AgentResult(
                        name=a["name"],
                        dynamics=a["dynamics"],
                        cost=costs[i],
                        states=native.states(i),
                        controls=native.controls(i),
                        gains=native.gains(i),
                        position_dim=a["position_dim"],
                    )
                )
            self.nash = NashCertificate._from(native.nash) if native.nash is not None else None
            self.log = native.log
            doc = json.loads(native.to_json(False, False)) if self.game.constrained or native.has_equilibria else {}
            # The blocks exactly as the result JSON writes them (one writer, src/io/result_json.cpp).
            self.constraints = doc.get("constraints") if self.game.constrained else None
            (self.equilibria, self.selected, self.selection, self.enumeration,
             self.topology) = _equilibria_from_doc(doc)
        elif doc is not None:
            self.game = None
            self.scenario = doc.get("scenario")
            self.status = doc.get("status")
            self.iterations = doc.get("iterations")
            self.stationarity = _float(doc.get("stationarity"))
            self.solve_time_ms = doc.get("solve_time_ms")
            self.potential = _float(doc.get("potential"))
            self.min_distance = _float(doc.get("min_distance"))
            self.solver = doc.get("solver")
            self.equilibrium = doc.get("equilibrium")
            self.symmetrized = bool(doc.get("symmetrized", False))
            self.warm_start = doc.get("warm_start")
            self.warm_start_time_ms = None
            self.backward_passes = self.forward_passes = self.separable_steps = None
            self.dt = doc.get("dt")
            self.horizon = doc.get("horizon")
            self.integrator = doc.get("integrator")
            self.agents = []
            for a in doc["agents"]:
                gains = a.get("gains")
                self.agents.append(
                    AgentResult(
                        name=a["name"],
                        dynamics=a.get("dynamics", ""),
                        cost=_float(a.get("cost")),
                        states=_rows(a["states"]),
                        controls=_rows(a["controls"]),
                        gains=np.array(gains, dtype=float) if gains is not None else None,
                        position_dim=_position_dim(a.get("dynamics", "")),
                    )
                )
            nash = doc.get("nash")
            self.nash = (
                NashCertificate(gap=nash["gap"], grad=nash["grad"], max_gap=nash["max_gap"],
                                generalized=bool(nash.get("generalized", False)), holds=nash.get("holds"),
                                tolerance=float(nash.get("tolerance", 1e-6)), verdict=nash.get("verdict", ""))
                if nash
                else None
            )
            self.log = doc.get("log", [])
            self.constraints = doc.get("constraints")
            (self.equilibria, self.selected, self.selection, self.enumeration,
             self.topology) = _equilibria_from_doc(doc)
        else:
            raise TypeError("Result needs a native solution or a result document")

    @property
    def converged(self) -> bool:
        return self.status == "converged"

    def agent(self, name: str) -> AgentResult:
        for a in self.agents:
            if a.name == name:
                return a
        raise KeyError(f"no agent '{name}' (agents: {', '.join(a.name for a in self.agents)})")

    def to_json(self, path: Union[str, os.PathLike, None] = None, gains: bool = False, log: bool = True) -> str:
        """The result JSON, byte for byte what ``pilqr solve -o`` writes for the
        same solve (``gains``: as ``--gains``); written to ``path`` when given."""
        if self._native is not None:
            text = self._native.to_json(gains, log)
        else:
            doc = dict(self._doc)
            if not log:
                doc.pop("log", None)
            if not gains:
                doc["agents"] = [{k: v for k, v in a.items() if k != "gains"} for a in doc["agents"]]
            text = json.dumps(doc, indent=1) + "\n"
        if path is not None:
            _write(path, text)
        return text

    def summary(self) -> str:
        """The summary ``pilqr solve`` prints."""
        label = self.solver or ""
        if self.equilibrium:
            label += f", {self.equilibrium} Nash"
        if self.warm_start == "potential":
            label += ", warm-started from the potential"
        if self.symmetrized:
            label += ", symmetrized game"
        lines = [f"{self.scenario}: {self.status} after {self.iterations} iterations in {self.solve_time_ms:.3f} ms ({label})"]
        if self.potential is not None:
            lines.append(f"potential {self.potential:.8g}")
        else:
            lines.append("not a potential game (pilqr check names the asymmetric pairs)")
        for a in self.agents:
            lines.append(f"  {a.name:<12} cost {a.cost:.8g}")
        if self.min_distance is not None:
            lines.append(f"min distance {self.min_distance:.4g} m")
        if self.nash is not None and self.nash.verdict:
            lines.append(f"verify: {self.nash.verdict} (pilqr verify for the table)")
        return "\n".join(lines)

    def __repr__(self) -> str:
        # A status of converged beside a failing certificate must not read as a certified answer.
        verify = f"; verify: {self.nash.verdict}" if self.nash is not None and self.nash.verdict else ""
        return (
            f"<pilqr.Result {self.scenario!r}: {self.status} after {self.iterations} iterations, "
            f"{self.solve_time_ms:.3f} ms ({self.solver}){verify}>"
        )


def _input_error(path, message: str, line: int = 0) -> Exception:
    where = os.fspath(path) + (f":{line}" if line else "")
    error = _pilqr.InputError(f"{where}: {message}")
    error.source, error.line, error.field = os.fspath(path), line, ""
    return error


# Keys only one of the two documents has: a result JSON (pilqr solve -o) and a
# RUN.json (pilqr mpc -o).
_RESULT_KEYS = ("status", "iterations")
_RUN_KEYS = ("steps", "plant_dt")


def _read_document(path: Union[str, os.PathLike], want: str) -> dict:
    """The JSON document at ``path``, which must be a ``want`` ("result" or
    "run"); pilqr.InputError naming the file otherwise."""
    with open(path) as f:
        text = f.read()
    if not text.strip():
        raise _input_error(path, "the file is empty")
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as e:
        raise _input_error(path, f"not valid JSON: {e.msg} (column {e.colno})", e.lineno) from None
    if not isinstance(doc, dict) or "agents" not in doc:
        raise _input_error(path, f"not a pilqr {want} file (no 'agents')")
    is_result = all(k in doc for k in _RESULT_KEYS)
    is_run = all(k in doc for k in _RUN_KEYS)
    if want == "result" and not is_result:
        hint = " it is a RUN.json (pilqr mpc -o): use pilqr.load_run" if is_run else ""
        raise _input_error(path, "not a pilqr result file (no 'status' and 'iterations');" + hint)
    if want == "run" and not is_run:
        hint = " it is a result JSON (pilqr solve -o): use pilqr.load_result" if is_result else ""
        raise _input_error(path, "not a pilqr RUN.json (no 'steps' and 'plant_dt');" + hint)
    return doc


def load_result(path: Union[str, os.PathLike]) -> Result:
    """A result JSON file (``pilqr solve -o``) as a :class:`Result` (no game
    attached). Raises pilqr.InputError naming the file for anything else (a
    RUN.json, invalid JSON)."""
    return Result(doc=_read_document(path, "result"))


# --- closed loop -----------------------------------------------------------


@dataclass
class MpcAgent:
    """One agent of a closed-loop run: executed states (steps+1, nx) and controls (steps, nu)."""

    name: str
    dynamics: str
    states: np.ndarray
    controls: np.ndarray
    position_dim: int = 2

    @property
    def positions(self) -> np.ndarray:
        return self.states[:, : self.position_dim]


@dataclass
class MpcPlan:
    """One replan: when, how the solve went, and the plan's states per agent
    (plan_horizon+1 rows each; ``states[name]``)."""

    step: int
    time: float
    status: str
    iterations: int
    solve_time_ms: float
    states: dict


class MpcResult:
    """A closed-loop run with RUN.json's fields as attributes: ``scenario``,
    ``dt`` (the planner's step), ``plant_dt`` (1/rate), ``plan_horizon``,
    ``steps``, ``agents`` (list of :class:`MpcAgent`), ``plans`` (list of
    :class:`MpcPlan`), ``solve_time_ms`` ({median, p99, max}),
    ``failed_steps``, ``infeasible_steps`` (constrained games, else None), ``min_distance``, ``reached_goal`` ({name: bool}),
    ``topology_switches`` (plans that flipped a close pair's passing order or side,
    docs/equilibria.md; None when not tracked), ``initial_plan`` (the plan solved
    at rest before the first step: {status, iterations, solve_time_ms, fallback},
    None without one), ``constraint_backoff`` (m), ``noise`` ({std, model}: the
    plant's noise per step and where it entered, "state" or "input"); from
    a run in this process also ``solve_times_ms`` and ``iterations`` per replan."""

    def __init__(self, native: Optional["_pilqr.ClosedLoopRun"] = None, doc: Optional[dict] = None):
        self._native = native
        self._doc = doc
        if native is not None:
            game = native.game
            self.game = game
            self.scenario = game.name
            self.dt = native.dt
            self.plant_dt = native.plant_dt
            self.plan_horizon = native.plan_horizon
            self.steps = native.steps
            names = game.agent_names
            self.agents = [
                MpcAgent(name=names[i], dynamics=game.agent(i)["dynamics"], states=native.states(i),
                         controls=native.controls(i), position_dim=game.agent(i)["position_dim"])
                for i in range(game.agent_count)
            ]
            self.plans = [
                MpcPlan(step=p["step"], time=p["time"], status=p["status"], iterations=p["iterations"],
                        solve_time_ms=p["solve_time_ms"], states=dict(zip(names, p["states"])))
                for p in native.plans
            ]
            self.solve_time_ms = dict(native.solve_time_summary)
            self.solve_times_ms = np.array(native.solve_times_ms, dtype=float)
            self.iterations = np.array(native.iterations, dtype=int)
            self.failed_steps = native.failed_steps
            self.infeasible_steps = native.infeasible_steps if game.constrained else None
            self.min_distance = native.min_distance
            self.reached_goal = dict(zip(names, native.reached_goal))
            self.topology_switches = native.topology_switches if native.topology_switches >= 0 else None
            self.initial_plan = native.initial_plan
            self.constraint_backoff = native.constraint_backoff
            self.noise = {"std": native.noise, "model": native.noise_model}
        elif doc is not None:
            self.game = None
            self.scenario = doc.get("scenario")
            self.dt = float(doc["dt"])
            self.plant_dt = float(doc.get("plant_dt", doc["dt"]))
            self.plan_horizon = doc.get("plan_horizon")
            self.steps = doc.get("steps")
            self.agents = [
                MpcAgent(name=a["name"], dynamics=a.get("dynamics", ""), states=_rows(a["states"]),
                         controls=_rows(a.get("controls", [])), position_dim=_position_dim(a.get("dynamics", "")))
                for a in doc["agents"]
            ]
            self.plans = [
                MpcPlan(step=p["step"], time=float(p.get("time", p["step"] * self.plant_dt)), status=p.get("status"),
                        iterations=p.get("iterations"), solve_time_ms=p.get("solve_time_ms"),
                        states={a["name"]: _rows(a["states"]) for a in p["agents"]})
                for p in doc.get("plans", [])
            ]
            self.solve_time_ms = doc.get("solve_time_ms")
            self.solve_times_ms = np.array([p.solve_time_ms for p in self.plans], dtype=float) if self.plans else None
            self.iterations = np.array([p.iterations for p in self.plans], dtype=int) if self.plans else None
            self.failed_steps = doc.get("failed_steps")
            self.infeasible_steps = doc.get("infeasible_steps")
            self.min_distance = _float(doc.get("min_distance"))
            self.reached_goal = dict(doc.get("reached_goal", {}))
            self.topology_switches = (doc.get("topology") or {}).get("switches")
            initial = doc.get("initial_plan")
            self.initial_plan = ({k: initial.get(k) for k in ("status", "iterations", "solve_time_ms", "fallback")}
                                 if initial else None)
            self.constraint_backoff = doc.get("constraint_backoff")
            self.noise = doc.get("noise")
        else:
            raise TypeError("MpcResult needs a native run or a RUN.json document")

    @property
    def times(self) -> np.ndarray:
        """The time of each executed state (steps+1 values)."""
        n = len(self.agents[0].states) if self.agents else 0
        return np.arange(n) * self.plant_dt

    def agent(self, name: str) -> MpcAgent:
        for a in self.agents:
            if a.name == name:
                return a
        raise KeyError(f"no agent '{name}'")

    def to_json(self, path: Union[str, os.PathLike, None] = None) -> str:
        """RUN.json, as ``pilqr mpc -o`` writes it; written to ``path`` when given."""
        text = self._native.to_json() if self._native is not None else json.dumps(self._doc, indent=1) + "\n"
        if path is not None:
            _write(path, text)
        return text

    def __repr__(self) -> str:
        reached = sum(bool(v) for v in self.reached_goal.values())
        return (
            f"<pilqr.MpcResult {self.scenario!r}: {self.steps} steps, {reached}/{len(self.agents)} at their goals, "
            f"{self.failed_steps} failed solves>"
        )


def load_run(path: Union[str, os.PathLike]) -> MpcResult:
    """A RUN.json file (``pilqr mpc -o``) as an :class:`MpcResult`. Raises
    pilqr.InputError naming the file for anything else (a result JSON,
    invalid JSON)."""
    return MpcResult(doc=_read_document(path, "run"))
