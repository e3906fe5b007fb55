# SPDX-License-Identifier: BSD-3-Clause
"""Inverse games (docs/inverse.md): an equilibrium's derivatives by the
scenario's parameter paths, and fitting parameters to observed states."""
import os
from typing import Any, Mapping, Optional, Sequence, Union

import numpy as np

from . import _pilqr
from ._api import _check_keywords
from ._game import as_game
from ._pilqr import Game
from ._results import Result

__all__ = ["sensitivity", "fit"]

_SENSITIVITY_KEYWORDS = ("controls", "open_loop_game", "options")
_FIT_KEYWORDS = ("noise", "open_loop_game", "inverse_kkt_start", "max_iterations", "options", "prior", "prior_width",
                 "time_budget")


def _paths(params: Union[str, Sequence[str]]) -> list:
    paths = [params] if isinstance(params, str) else list(params)
    if not paths or not all(isinstance(p, str) for p in paths):
        raise ValueError("params must be a parameter path or a list of them, e.g. 'agents[car2].goal'")
    return paths


def sensitivity(
    game: Union[Game, str, os.PathLike, Mapping],
    params: Union[str, Sequence[str]],
    controls: Optional[np.ndarray] = None,
    open_loop_game: bool = False,
    options: Optional[Mapping[str, Any]] = None,
    **solver_options: Any,
):
    """The derivatives of the game's equilibrium by the parameters ``params``
    (scenario paths such as ``"agents[car2].goal[0,1]"``,
    ``"couplings[0].weight"``; docs/inverse.md).

    The equilibrium is the one from the joint ``controls`` (K, m) when given,
    else the solver's (Potential iLQR, the constrained one, or open-loop
    iLQGames for a game that is not a potential game or with
    ``open_loop_game=True``); it is polished by Newton's method first.
    Returns a ``pilqr.Sensitivity``: ``status`` (``"ok"``, ``"weakly_active"``,
    ``"degenerate"``, ``"not_stationary"``) and ``message``, ``labels`` (one
    per entry of theta), ``values``, ``joint_states``, ``jacobian()`` ->
    (dx (K+1, n, p), du (K, m, p)) and ``loss_gradient(dL_dx, dL_du=None)``
    -> (p,). Solver options as :func:`pilqr.solve`.
    """
    _check_keywords("sensitivity", solver_options, _SENSITIVITY_KEYWORDS)
    merged = dict(options) if options is not None else {}
    merged.update(solver_options)
    c = None if controls is None else np.asarray(controls, dtype=float)
    return _pilqr.sensitivity(as_game(game), _paths(params), controls=c, open_loop_game=bool(open_loop_game),
                              options=merged or None)


def fit(
    game: Union[Game, str, os.PathLike, Mapping],
    observed: np.ndarray,
    params: Union[str, Sequence[str]],
    noise: float = 0.0,
    open_loop_game: bool = False,
    inverse_kkt_start: bool = True,
    max_iterations: int = 30,
    options: Optional[Mapping[str, Any]] = None,
    prior: bool = False,
    prior_width: Optional[Sequence[float]] = None,
    time_budget: float = 0.0,
    **solver_options: Any,
):
    """Fit the parameters ``params`` so that the game's equilibrium matches
    ``observed``: joint states (K+1, n), NaN where an entry is not observed
    (partial observations: some agents, some knots, positions only), or a
    :class:`Result` (every agent's states), as
    ``pilqr fit`` does (docs/inverse.md).

    ``noise``: the observations' standard deviation for the covariance (0:
    from the residual). Returns a ``pilqr.FitResult``: ``status``,
    ``values`` (label -> value), ``theta``, ``standard_deviation``,
    ``covariance``, ``rms_initial`` / ``rms_start`` / ``rms`` (the
    observation residual at the game's values, the start, the fit),
    ``solves``, ``time_ms``, ``game`` (a Game with the fitted values) and
    ``joint_states`` (its equilibrium). The GIL is released during the fit.

    ``prior=True`` (``pilqr fit --prior``) adds a Gaussian prior on every
    fitted entry, centred on the game's value, weighed against ``noise``
    (0.1 when ``noise`` is 0): the maximum a posteriori fit, which keeps
    entries the observations cannot determine near the game's values.
    ``prior_width`` (one per entry of theta, ``inf``: no prior on it; implies
    ``prior``) replaces the default widths (docs/inverse.md, "A prior"); the
    result's ``has_prior``, ``prior_mean``, ``prior_width``, ``prior_cost``
    and ``observation_cost`` report it.

    ``time_budget`` (seconds, 0: none; ``pilqr fit --time-budget``) bounds
    the whole fit, its solves included: on expiry it returns the lowest
    objective evaluated by then with status ``"time_budget"`` (a solver
    option ``time_budget`` for each solve goes in ``options``).
    """
    _check_keywords("fit", solver_options, _FIT_KEYWORDS)
    merged = dict(options) if options is not None else {}
    merged.update(solver_options)
    if isinstance(observed, Result):
        observed = np.concatenate([a.states for a in observed.agents], axis=1)
    y = np.asarray(observed, dtype=float)
    return _pilqr.fit(as_game(game), y, _paths(params), noise=float(noise), open_loop_game=bool(open_loop_game),
                      inverse_kkt_start=bool(inverse_kkt_start), max_iterations=int(max_iterations),
                      options=merged or None, prior=bool(prior), time_budget=float(time_budget),
                      prior_width=None if prior_width is None else np.asarray(prior_width, dtype=float).ravel())
