#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""How far replans overrun their time budget (docs/mpc.md, "Deadlines").

Runs `pilqr mpc SCENARIO --time-budget B -o RUN.json` on each scenario and
prints, per scenario, the replan times as a percentage of the budget (p50,
p99, max), the replans more than 10 % over, the p99 and max of the
replanning thread's CPU time (the replan without the time it sat
descheduled on a loaded machine), fallbacks, iterations per replan (a
load-independent measure of the work done), the plant verdict and the agents
at their goals.

  scripts/deadline_bench.py [--pilqr build/pilqr] [--budget S] [--noise S] [--noise-model state|input]
                            [--seeds N ...] [SCENARIO ...]

Without scenarios: every shipped scenario, tests/data/doorway6.yaml and the merge with a stalled car
(tests/data/onramp_merge_stalled.yaml: every car must stop behind a block in its lane).
Without --budget each replan's budget is the scenario's period (pilqr mpc's default).
Wall-clock figures depend on the machine's load; the iterations do not.
"""
import argparse
import json
import math
import pathlib
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]


def percentile(values, q):
    """Nearest-rank percentile (q in [0, 100]) of a non-empty list."""
    ordered = sorted(values)
    rank = max(1, math.ceil(q / 100.0 * len(ordered)))
    return ordered[rank - 1]


def run(pilqr, scenario, budget, noise, out, seed=None, noise_model=None):
    cmd = [pilqr, "mpc", str(scenario), "-o", str(out), "-q"]
    if seed is not None:
        cmd += ["--seed", str(seed)]
    if budget is not None:
        cmd += ["--time-budget", str(budget)]
    if noise is not None:
        cmd += ["--noise", str(noise)]
    if noise_model is not None:
        cmd += ["--noise-model", noise_model]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode not in (0, 1):
        raise SystemExit(f"{' '.join(cmd)}: exit {proc.returncode}\n{proc.stderr}")
    return json.loads(out.read_text()), proc.returncode


def violated(plant):
    """What the executed motion violated: intervals per constraint type, and the worst."""
    counts = ", ".join(f"{kind} {n}x" for kind, n in plant["violations"].items() if n)
    return f"({counts}; max {max(plant['max_violation'].values()):.3g})"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenarios", nargs="*", type=pathlib.Path)
    parser.add_argument("--pilqr", default=str(ROOT / "build" / "pilqr"))
    parser.add_argument("--budget", type=float, help="seconds per replan (default: the period)")
    parser.add_argument("--noise", type=float, help="process noise per plant step (pilqr mpc --noise)")
    parser.add_argument("--noise-model", choices=("state", "input"),
                        help="where the noise enters (pilqr mpc --noise-model; default: the scenario's, else state)")
    parser.add_argument("--seeds", type=int, nargs="+", metavar="N",
                        help="one run per noise seed (pilqr mpc --seed), a row each (default: the scenario's seed)")
    args = parser.parse_args()
    scenarios = args.scenarios or sorted((ROOT / "scenarios").glob("*.yaml")) + [
        ROOT / "tests/data/doorway6.yaml", ROOT / "tests/data/onramp_merge_stalled.yaml"]
    header = f"{'scenario':24} {'budget ms':>9} {'p50 %':>7} {'p99 %':>7} {'max %':>7} {'>110%':>6} " \
             f"{'cpu p99':>7} {'cpu max':>7} {'fallback':>8} {'it p50':>6} {'it p99':>6}  plant      goals"
    print(header)
    worst_p99 = 0.0
    with tempfile.TemporaryDirectory() as tmp:
        for scenario, seed in [(s, n) for s in scenarios for n in (args.seeds or [None])]:
            run_json, code = run(args.pilqr, scenario, args.budget, args.noise, pathlib.Path(tmp) / "RUN.json", seed,
                                 args.noise_model)
            plans = run_json["plans"]
            budget_ms = 1000.0 * (args.budget if args.budget is not None else run_json["plant_dt"])
            times = [100.0 * p["solve_time_ms"] / budget_ms for p in plans]
            cpu = [100.0 * p.get("cpu_time_ms", p["solve_time_ms"]) / budget_ms for p in plans]
            iterations = [p.get("iterations", 0) for p in plans]
            fallbacks = sum(1 for p in plans if p.get("fallback", "none") != "none")
            over = sum(1 for t in times if t > 110.0)
            plant = "violated" if run_json["plant"]["violated"] else "clean"
            goals = sum(1 for reached in run_json["reached_goal"].values() if reached)
            worst_p99 = max(worst_p99, percentile(times, 99))
            name = scenario.stem if seed is None else f"{scenario.stem} (seed {seed})"
            print(f"{name:24} {budget_ms:9.1f} {percentile(times, 50):7.1f} {percentile(times, 99):7.1f} "
                  f"{max(times):7.1f} {over:6d} {percentile(cpu, 99):7.1f} {max(cpu):7.1f} {fallbacks:8d} "
                  f"{percentile(iterations, 50):6d} "
                  f"{percentile(iterations, 99):6d}  {plant:10} {goals}/{len(run_json['reached_goal'])}"
                  f"{'' if plant == 'clean' else '  ' + violated(run_json['plant'])}")
    print(f"worst p99: {worst_p99:.1f} % of the budget")
    return 0


if __name__ == "__main__":
    sys.exit(main())
