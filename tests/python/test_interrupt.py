# SPDX-License-Identifier: BSD-3-Clause
"""Ctrl-C during pilqr.solve: the C++ solve stops within a few milliseconds
and raises pilqr.Interrupted (a KeyboardInterrupt) carrying the best iterate.
A subprocess solves a game that takes far longer than the test waits; the
test sends it SIGINT once the solve has started."""
import os
import pathlib
import select
import signal
import subprocess
import sys
import textwrap
import time

ROOT = pathlib.Path(__file__).resolve().parents[2]

CHILD = textwrap.dedent(
    """
    import math, signal, sys, time
    import numpy as np
    import pilqr
    # Python's own Ctrl-C handler, whatever the test was started from: a shell starts a background job's
    # children with SIGINT ignored, and Python then installs no handler.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    # 24 unicycles swapping across a circle: one interacting group, long horizon,
    # and a tolerance no iterate meets, so the solve runs until stopped.
    n = 24
    agents = []
    for i in range(n):
        a = 2 * math.pi * i / n
        x0 = [12 * math.cos(a), 12 * math.sin(a), a + math.pi, 1.0]
        goal = [-x0[0], -x0[1], a + math.pi, 1.0]
        agents.append(pilqr.Agent(name=f"u{i}", dynamics="unicycle", x0=x0, goal=goal, Q=[1.0, 1.0, 0.0, 0.0],
                                  R=[1.0, 1.0], Qf=[10.0, 10.0, 1.0, 1.0]))
    game = pilqr.make_game(agents, [pilqr.Proximity(d_prox=2.0, weight=100.0)], dt=0.1, horizon=150)
    print("solving", flush=True)
    start = time.monotonic()
    try:
        r = pilqr.solve(game, max_iterations=1000000, tolerance=1e-300, stationarity_tolerance=1e-300,
                        max_saddle_escapes=1000000)
    except pilqr.Interrupted as e:
        r = e.result
        finite = all(np.isfinite(a.states).all() and np.isfinite(a.controls).all() for a in r.agents)
        print("interrupted", r.status, r.iterations, finite, isinstance(e, KeyboardInterrupt),
              round(time.monotonic() - start, 3), flush=True)
        sys.exit(0)
    # Not stopped: say how the solve ended, so that a failure tells what happened.
    print("finished", r.status, r.iterations, round(time.monotonic() - start, 3), flush=True)
    sys.exit(1)
    """
)


def test_sigint_stops_the_solve_and_keeps_its_best_iterate():
    env = dict(os.environ)
    env.setdefault("PYTHONPATH", str(ROOT / "build" / "python"))
    child = subprocess.Popen([sys.executable, "-c", CHILD], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, env=env)
    # The child imports pilqr and builds the game first (slow on a loaded machine): wait for it, bounded.
    ready, _, _ = select.select([child.stdout], [], [], 120)
    if not ready:
        child.kill()
        raise AssertionError("the child never started its solve")
    assert child.stdout.readline().strip() == "solving"
    time.sleep(1.5)  # well inside the solve, which runs until stopped
    assert child.poll() is None, "the solve ended before the signal"
    sent = time.monotonic()
    child.send_signal(signal.SIGINT)
    try:
        out, err = child.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        child.kill()
        raise AssertionError("SIGINT did not stop the solve within 60 s")
    waited = time.monotonic() - sent
    assert child.returncode == 0, (out, err)
    words = out.split()
    assert words[0] == "interrupted", out
    assert words[1] == "interrupted"      # the result's status
    assert int(words[2]) > 0              # iterations done before the signal
    assert words[3] == "True"             # the best iterate is finite
    assert words[4] == "True"             # a KeyboardInterrupt
    # Stopped promptly: the solvers poll the signal at least once a millisecond of work; the
    # bound leaves room for a loaded machine's scheduling, far below the unbounded solve.
    assert waited < 10.0, f"SIGINT took {waited:.1f} s to stop the solve"
    print(f"SIGINT to exit: {1000 * waited:.0f} ms")
