#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Topology switches and closest approach with noise: today's planner against the consistent one.

The table of docs/equilibria.md, "Measured with noise". For each scenario and
seed it runs

  pilqr mpc SCENARIO --noise 0.1 --seed S --goal-tolerance 0.5 --threads 1 --time-budget 0 -o RUN.json
  pilqr mpc SCENARIO ... --equilibria 3

and prints one row per scenario: switches summed over the seeds (in brackets
the plans after the first replan with a switch), the worst seed's closest
approach and each seed's (plain -> consistent), and the seeds on which every
agent reached its goal. Then each run whose consistent closest approach is
below the plain one, whose goals were missed, or that switched after its
first replan.

  scripts/equilibria_noise_table.py [--pilqr build/pilqr] [--seeds 1,2,3,4] [--equilibria 3] [--budget]
                                    [--noise 0.1] [--noise-model state|input] [--jobs 1] [SCENARIO ...]

Without scenarios: every shipped one. The "first replan" is the first update
that solves from a measured state: the update at step 0 reuses a converged
initial plan (made from the same state), so it is step 1 then, else step 0.
Runs go one at a time (--threads 1) and without a replan budget
(--time-budget 0), so that every figure but the seconds is load-independent
(--jobs N runs N of them side by side, each on one thread; a line on stderr
says when each ends, and each row is printed when its scenario is done):
under the default budget (the period) a replan's solve, and the alternatives,
stop at the wall clock, and on a loaded machine the runs of the constrained
scenarios differ from one try to the next. --budget keeps the default.
"""
import argparse
import concurrent.futures
import json
import pathlib
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]


def run(pilqr, scenario, seed, equilibria, noise, tolerance, budget, out, noise_model="state"):
    cmd = [pilqr, "mpc", str(scenario), "--noise", str(noise), "--noise-model", noise_model, "--seed", str(seed),
           "--goal-tolerance", str(tolerance), "--threads", "1", "-o", str(out), "-q"]
    if not budget:
        cmd += ["--time-budget", "0"]
    if equilibria > 0:
        cmd += ["--equilibria", str(equilibria)]
    start = time.monotonic()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    seconds = time.monotonic() - start
    if proc.returncode not in (0, 1):
        raise SystemExit(f"{' '.join(cmd)}: exit {proc.returncode}\n{proc.stderr}")
    doc = json.loads(out.read_text())
    initial = doc.get("initial_plan")
    # Step 0 reuses a converged initial plan (docs/mpc.md): the first replan is then step 1.
    first_replan = 1 if initial and initial.get("status") == "converged" else 0
    steps = doc["topology"]["switch_steps"]
    return {
        "switches": doc["topology"]["switches"],
        "switch_steps": steps,
        "late": sum(1 for s in steps if s > first_replan),
        "closest": doc["min_distance"],
        "goals": sum(1 for r in doc["reached_goal"].values() if r),
        "agents": len(doc["reached_goal"]),
        "failed": doc["failed_steps"],
        "exit": proc.returncode,
        "seconds": seconds,
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenarios", nargs="*", type=pathlib.Path)
    parser.add_argument("--pilqr", default=str(ROOT / "build" / "pilqr"))
    parser.add_argument("--seeds", default="1,2,3,4")
    parser.add_argument("--equilibria", type=int, default=3)
    parser.add_argument("--noise", type=float, default=0.1)
    parser.add_argument("--noise-model", choices=("state", "input"), default="state",
                        help="where the noise enters (pilqr mpc --noise-model)")
    parser.add_argument("--goal-tolerance", type=float, default=0.5)
    parser.add_argument("--budget", action="store_true", help="keep pilqr mpc's replan budget (the period)")
    parser.add_argument("--jobs", type=int, default=1, help="runs side by side (each on one thread)")
    args = parser.parse_args()
    seeds = [int(s) for s in args.seeds.split(",")]
    scenarios = args.scenarios or sorted((ROOT / "scenarios").glob("*.yaml"))
    notes = []
    slowest = 0.0
    print("| scenario | plain switches | consistent switches | closest approach plain → consistent (m) "
          "| per seed | seeds at the goals |")
    print("|---|---|---|---|---|---|", flush=True)
    with tempfile.TemporaryDirectory() as tmp, concurrent.futures.ThreadPoolExecutor(max(1, args.jobs)) as pool:
        tasks = [(scenario, equilibria, seed) for scenario in scenarios for equilibria in (0, args.equilibria)
                 for seed in seeds]

        def one(task, index):
            scenario, equilibria, seed = task
            result = run(args.pilqr, scenario, seed, equilibria, args.noise, args.goal_tolerance, args.budget,
                         pathlib.Path(tmp) / f"RUN{index}.json", args.noise_model)
            label = "consistent" if equilibria else "plain"
            print(f"[{index + 1}/{len(tasks)}] {scenario.stem} {label} seed {seed}: {result['seconds']:.1f} s",
                  file=sys.stderr, flush=True)
            return result

        futures = [pool.submit(one, task, k) for k, task in enumerate(tasks)]
        per_scenario = 2 * len(seeds)
        for n, scenario in enumerate(scenarios):
            results = [f.result() for f in futures[n * per_scenario:(n + 1) * per_scenario]]
            plain, kept = results[:len(seeds)], results[len(seeds):]
            slowest = max([slowest] + [r["seconds"] for r in results])

            def switches(runs):
                return f"{sum(r['switches'] for r in runs)} ({sum(r['late'] for r in runs)})"

            def goals(runs):
                return f"{sum(1 for r in runs if r['goals'] == r['agents'])}/{len(runs)}"

            per_seed = ", ".join(f"{p['closest']:.2f}→{k['closest']:.2f}" for p, k in zip(plain, kept))
            worst = f"{min(r['closest'] for r in plain):.3f} → {min(r['closest'] for r in kept):.3f}"
            print(f"| {scenario.stem} | {switches(plain)} | {switches(kept)} | {worst} | {per_seed} | "
                  f"{goals(plain)} → {goals(kept)} |", flush=True)
            for seed, p, k in zip(seeds, plain, kept):
                name = f"{scenario.stem} seed {seed}"
                if k["closest"] < p["closest"] - 5e-4:
                    notes.append(f"{name}: closest approach {p['closest']:.3f} → {k['closest']:.3f} m")
                if k["goals"] < k["agents"]:
                    notes.append(f"{name}: consistent planner, {k['agents'] - k['goals']} of {k['agents']} agents "
                                 f"short of their goals (plain: {p['agents'] - p['goals']})")
                for label, r in (("plain", p), ("consistent", k)):
                    if r["switch_steps"]:
                        notes.append(f"{name}: {label} switches at steps {r['switch_steps']}"
                                     f" ({r['failed']} failed solves)")
    print()
    for note in notes:
        print(f"- {note}")
    print(f"\nslowest run {slowest:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
