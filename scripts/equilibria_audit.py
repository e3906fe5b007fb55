#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""A randomized outside audit of `pilqr solve --equilibria` on crossings it has never seen.

docs/equilibria.md, "An outside audit". For each game, drawn from a fixed
seed (3-5 unicycles and bicycles entering a disc from its rim and crossing
it, some with control and speed bounds, an obstacle in the middle or a hard
minimum distance):

  pilqr solve S.yaml --equilibria 8 -o R.json

then every entry of R.json's `equilibria` is written back as an ordinary
result and checked from outside:

  - `pilqr verify S.yaml E.json` (exit 0), and an independent best response
    per agent (tests/python/independent_constraints.py: SLSQP on the agent's
    controls under its bounds and the constraints it shares, the others
    fixed): the relative gap at most --gap;
  - duplicates that escaped the merge: two entries whose potentials agree to
    1e-6 relative and whose positions agree within --same-position m at
    every knot;
  - the top level against --restarts restarts `pilqr solve --init` from
    random controls: a converged (and feasible) restart whose potential is
    lower than the top level's by more than 1e-6 relative.

  scripts/equilibria_audit.py [--pilqr build/pilqr] [--games 12] [--seed 2027] [--restarts 40] [--keep DIR]

Prints one line per game and a summary; exit 1 when any check failed.
"""
import argparse
import json
import math
import pathlib
import subprocess
import sys
import tempfile

import numpy as np
import yaml

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "python"))
from independent_constraints import ConstrainedScenario, best_response_gap  # noqa: E402

SAME_POTENTIAL = 1e-6  # relative
LOWER_POTENTIAL = 1e-6  # relative: the issue's 1e-6 against the restarts' best


def random_crossing(rng, index):
    """One game: n agents on a circle, each heading across it to the far side (with some jitter)."""
    n = int(rng.integers(3, 6))
    radius = float(rng.uniform(5.0, 7.0))
    angles = np.sort(rng.uniform(0.0, 2.0 * math.pi, n))
    # Keep the starts apart (at least 0.5 rad) so that no two agents begin inside each other's reach.
    for k in range(1, n):
        angles[k] = max(angles[k], angles[k - 1] + 0.5)
    kinds = ["unicycle" if rng.random() < 0.5 else "bicycle" for _ in range(n)]
    bounded = rng.random() < 0.4
    obstacle = rng.random() < 0.3
    min_distance = rng.random() < 0.3
    d_prox = float(rng.uniform(1.6, 2.4))
    agents = []
    for k, (angle, kind) in enumerate(zip(angles, kinds)):
        target = angle + math.pi + rng.uniform(-0.4, 0.4)
        start = radius * np.array([math.cos(angle), math.sin(angle)])
        goal = radius * np.array([math.cos(target), math.sin(target)])
        heading = math.atan2(*(goal - start)[::-1])
        speed = float(rng.uniform(1.8, 2.6))
        agent = {"name": f"a{k}", "dynamics": kind,
                 "x0": [round(float(start[0]), 3), round(float(start[1]), 3), round(heading, 4), round(speed, 3)],
                 "goal": [round(float(goal[0]), 3), round(float(goal[1]), 3), round(heading, 4), 0.0],
                 "Q": [1.0, 1.0, 0.0, 0.5], "R": [1.0, 1.0], "Qf": [10.0, 10.0, 0.0, 10.0]}
        if kind == "bicycle":
            agent["params"] = {"wheelbase": 1.5}
            agent["R"] = [4.0, 1.0]  # steering angle (rad) against acceleration
        if bounded:
            agent["u_min"] = [-0.6, -3.0] if kind == "bicycle" else [-1.5, -3.0]
            agent["u_max"] = [0.6, 3.0] if kind == "bicycle" else [1.5, 3.0]
            agent["x_min"] = [-math.inf, -math.inf, -math.inf, 0.0]
            agent["x_max"] = [math.inf, math.inf, math.inf, 4.0]
        agents.append(agent)
    doc = {"name": f"audit{index}", "dt": 0.1, "horizon": 40, "integrator": "rk4", "agents": agents,
           "couplings": [{"type": "proximity", "agents": "all", "d_prox": round(d_prox, 3),
                          "weight": round(float(rng.uniform(40.0, 100.0)), 1)}]}
    constraints = []
    if obstacle:
        center = rng.uniform(-1.5, 1.5, 2)
        constraints.append({"type": "obstacle", "center": [round(float(c), 3) for c in center],
                            "radius": round(float(rng.uniform(0.4, 0.9)), 3), "agents": "all"})
    if min_distance:
        constraints.append({"type": "min_distance", "agents": "all", "distance": 0.8})
    if constraints:
        doc["constraints"] = constraints
    features = [f for f, on in (("bounds", bounded), ("obstacle", obstacle), ("min_distance", min_distance)) if on]
    return doc, f"{n} agents ({'/'.join(sorted(set(kinds)))}){', ' + ', '.join(features) if features else ''}"


def cli(pilqr, *args):
    return subprocess.run([pilqr, *map(str, args)], capture_output=True, text=True)


def positions_apart(sc, a, b):
    """The largest distance between one agent's positions at one knot of two results."""
    largest = 0.0
    for agent, ea, eb in zip(sc.agents, a["agents"], b["agents"]):
        xa, xb = np.array(ea["states"])[:, : agent.pos_dim], np.array(eb["states"])[:, : agent.pos_dim]
        largest = max(largest, float(np.linalg.norm(xa - xb, axis=1).max()))
    return largest


def random_start(sc, rng, path):
    """A result JSON with random controls (within the bounds) for `pilqr solve --init`."""
    agents = []
    for a in sc.agents:
        U = rng.normal(0.0, 0.6, (sc.K, a.nu))
        U = np.clip(U, getattr(a, "u_min", -np.inf), getattr(a, "u_max", np.inf))
        agents.append({"name": a.name, "states": sc.rollout(a, U[None])[0].tolist(), "controls": U.tolist()})
    path.write_text(json.dumps({"scenario": "restart", "dt": sc.dt, "horizon": sc.K, "integrator": sc.integrator,
                                "agents": agents}))


def audit_game(args, rng, index, work):
    doc, label = random_crossing(rng, index)
    scenario = work / f"audit{index}.yaml"
    scenario.write_text(yaml.safe_dump(doc, sort_keys=False))
    sc = ConstrainedScenario(scenario)
    out = work / f"audit{index}.json"
    proc = cli(args.pilqr, "solve", scenario, "--equilibria", args.equilibria, "-o", out, "-q")
    report = {"game": index, "label": label, "failures": [], "entries": 0, "potentials": 0}
    if proc.returncode not in (0, 1):
        report["failures"].append(f"solve exit {proc.returncode}: {proc.stderr.strip()}")
        return report
    result = json.loads(out.read_text())
    entries = result.get("equilibria", [])
    report["entries"] = len(entries)
    report["top"] = result["potential"]
    for e, entry in enumerate(entries):
        path = work / f"audit{index}_entry{e}.json"
        path.write_text(json.dumps(entry))
        verify = cli(args.pilqr, "verify", scenario, path, "-q")
        if verify.returncode != 0:
            report["failures"].append(f"entry {e}: pilqr verify exit {verify.returncode}")
        Us = [np.array(a["controls"], dtype=float) for a in entry["agents"]]
        for i, agent in enumerate(sc.agents):
            gap, details = best_response_gap(sc, i, Us, maxiter=args.br_iterations)
            if gap > args.gap:
                report["failures"].append(f"entry {e}: {agent.name}'s best response gains {gap:.2e} "
                                          f"({details['J']:.6f} -> {details['J_br']:.6f})")
    potentials = []
    for p in sorted(e["potential"] for e in entries):
        if not potentials or abs(p - potentials[-1]) > SAME_POTENTIAL * max(1.0, abs(p)):
            potentials.append(p)
    report["potentials"] = len(potentials)
    for a in range(len(entries)):
        for b in range(a + 1, len(entries)):
            pa, pb = entries[a]["potential"], entries[b]["potential"]
            if abs(pa - pb) <= SAME_POTENTIAL * max(1.0, abs(pa)) and \
                    positions_apart(sc, entries[a], entries[b]) <= args.same_position:
                report["failures"].append(f"entries {a} and {b}: one equilibrium listed twice (P {pa:.6f})")
    best = math.inf
    start, restart = work / "start.json", work / "restart.json"
    for _ in range(args.restarts):
        random_start(sc, rng, start)
        r = cli(args.pilqr, "solve", scenario, "--init", start, "-o", restart, "-q")
        if r.returncode == 0:
            best = min(best, json.loads(restart.read_text())["potential"])
    report["restarts_best"] = best
    if best < result["potential"] - LOWER_POTENTIAL * max(1.0, abs(best)):
        report["failures"].append(f"restarts reach P {best:.6f} below the top level's {result['potential']:.6f}")
    return report


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pilqr", default=str(ROOT / "build" / "pilqr"))
    parser.add_argument("--games", type=int, default=12)
    parser.add_argument("--seed", type=int, default=2027)
    parser.add_argument("--restarts", type=int, default=40)
    parser.add_argument("--equilibria", type=int, default=8)
    parser.add_argument("--gap", type=float, default=1e-5, help="largest relative best-response gain accepted")
    parser.add_argument("--br-iterations", type=int, default=100, help="SLSQP iterations of each best response")
    parser.add_argument("--same-position", type=float, default=0.05, help="m: entries closer are one equilibrium")
    parser.add_argument("--only", type=int, help="audit only this game (its index)")
    parser.add_argument("--keep", type=pathlib.Path, help="keep the scenarios and results in this folder")
    args = parser.parse_args()
    reports = []
    with tempfile.TemporaryDirectory() as tmp:
        work = args.keep or pathlib.Path(tmp)
        work.mkdir(parents=True, exist_ok=True)
        for index in range(args.games):
            game_rng = np.random.default_rng([args.seed, index])  # each game its own stream: --only reproduces it
            if args.only is not None and index != args.only:
                continue
            r = audit_game(args, game_rng, index, work)
            reports.append(r)
            verdict = "ok" if not r["failures"] else f"{len(r['failures'])} failed"
            print(f"game {index}: {r['label']}: {r['entries']} entries, {r['potentials']} distinct potentials, "
                  f"top {r.get('top', math.nan):.6f}, restarts' best {r.get('restarts_best', math.nan):.6f}: "
                  f"{verdict}", flush=True)
            for f in r["failures"]:
                print(f"  - {f}", flush=True)
    failed = [r for r in reports if r["failures"]]
    kinds = {"best response": 0, "verify": 0, "listed twice": 0, "restarts": 0, "solve": 0}
    for r in reports:
        for f in r["failures"]:
            for key, word in (("best response", "best response"), ("verify", "verify"),
                              ("listed twice", "listed twice"), ("restarts", "restarts reach"), ("solve", "solve exit")):
                if word in f:
                    kinds[key] += 1
    entries = sum(r["entries"] for r in reports)
    print(f"\n{len(reports)} games, {entries} entries: {kinds['verify']} failed pilqr verify, "
          f"{kinds['best response']} independent best responses gained, {kinds['listed twice']} duplicates "
          f"listed, {kinds['restarts']} games with a restart below the top level, {kinds['solve']} solves failed; "
          f"{len(failed)} games with a failure")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
