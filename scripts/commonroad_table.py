#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""The shipped CommonRoad scenes imported, solved and evaluated in both
`--others` modes, one Markdown table per mode (docs/commonroad.md, "How
well the equilibria predict the recordings"):

    scripts/commonroad_table.py [--cli build/pilqr] [--horizon-s 3] [--repeat 3] [--out DIR] [SCENE.xml ...]

Per scene: `pilqr import commonroad SCENE.xml --horizon-s H --others MODE`,
`pilqr solve` (`--repeat` times; the median solve time is reported, the
first result evaluated), `pilqr evaluate commonroad`. Columns: the mean
over the compared agents of ADE and FDE at 1, 2 and 3 s of the equilibrium
and of constant velocity (`-`: no compared agent, as with `--others
recorded`, where the ego alone plans and has no recording), the planned
overlaps that are not in the recording (collisions), the planned knots off
the lanelets, whether the solve converged, its iterations and solve time.
Exit code 0 when every command ran, 1 otherwise (the failing command's
output is printed)."""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]
SCENES = ["USA_US101-3_3_T-1.xml", "FRA_Anglet-1_1_T-1.xml", "ZAM_Tutorial-1_2_T-1.xml"]
MODES = ["interactive", "recorded"]


def run(command: list) -> subprocess.CompletedProcess:
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode not in (0, 1):  # 1: solved but not converged (the table says so)
        sys.stderr.write(f"failed ({done.returncode}): {' '.join(map(str, command))}\n{done.stdout}{done.stderr}")
        raise SystemExit(1)
    return done


def cell(value, digits: int = 2) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def measure(cli: str, scene: pathlib.Path, mode: str, horizon_s: float, repeat: int, out: pathlib.Path) -> dict:
    stem = f"{scene.stem}_{mode}"
    yaml, result, evaluation = out / f"{stem}.yaml", out / f"{stem}.json", out / f"{stem}.eval.json"
    run([cli, "import", "commonroad", str(scene), "-o", str(yaml), "--horizon-s", str(horizon_s), "--others", mode,
         "-q"])
    times = []
    for i in range(repeat):
        target = result if i == 0 else out / f"{stem}.{i}.json"
        run([cli, "solve", str(yaml), "-o", str(target), "-q"])
        times.append(json.loads(target.read_text())["solve_time_ms"])
    run([cli, "evaluate", "commonroad", str(scene), str(result), "-o", str(evaluation), "-q"])
    r, e = json.loads(result.read_text()), json.loads(evaluation.read_text())
    return {"scene": scene.stem, "agents": len(r["agents"]), "compared": e["mean"]["agents"],
            "plan": e["mean"]["plan"], "cv": e["mean"]["constant_velocity"],
            "collisions": e["overlaps"]["new"], "recorded_overlaps": len(e["overlaps"]["recorded"]),
            "off_road": e["off_road"]["planned_off_road"], "knots": e["off_road"]["planned_knots"],
            "converged": r["status"] == "converged", "status": r["status"], "iterations": r["iterations"],
            "solve_ms": statistics.median(times)}


def table(rows: list, mode: str, horizon_s: float) -> str:
    head = ("| scene | agents (compared) | ADE 1/2/3 s equilibrium | ADE 1/2/3 s const. velocity "
            "| FDE 1/2/3 s equilibrium | FDE 1/2/3 s const. velocity | collisions | off road | converged "
            "| solve |")
    lines = [f"`--others {mode}`, {horizon_s:g} s:", "", head, "|" + "---|" * (head.count("|") - 1)]
    for r in rows:
        def three(errors, key):
            return " / ".join(cell(v) for v in (errors[key] + [None] * 3)[:3])

        lines.append(
            f"| `{r['scene']}` | {r['agents']} ({r['compared']}) | {three(r['plan'], 'ade')} | {three(r['cv'], 'ade')} "
            f"| {three(r['plan'], 'fde')} | {three(r['cv'], 'fde')} | {r['collisions']} "
            f"| {r['off_road']} of {r['knots']} | {'yes' if r['converged'] else r['status']} "
            f"| {r['iterations']} iterations, {r['solve_ms']:.0f} ms |")
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("scenes", nargs="*", help="CommonRoad XML files (default: the three shipped scenes)")
    p.add_argument("--cli", default=str(ROOT / "build" / "pilqr"), help="the pilqr executable (default build/pilqr)")
    p.add_argument("--horizon-s", type=float, default=3.0, help="planning horizon in s (default 3)")
    p.add_argument("--repeat", type=int, default=3, help="solves per scene and mode; the median time (default 3)")
    p.add_argument("--out", help="folder for the scenarios, results and evaluations (default: a temporary one)")
    args = p.parse_args(argv)
    if args.repeat < 1:
        p.error("--repeat must be at least 1")
    scenes = [pathlib.Path(s) for s in args.scenes] or [ROOT / "tests" / "data" / "commonroad" / s for s in SCENES]
    with tempfile.TemporaryDirectory() as scratch:
        out = pathlib.Path(args.out or scratch)
        out.mkdir(parents=True, exist_ok=True)
        for mode in MODES:
            rows = [measure(args.cli, s, mode, args.horizon_s, args.repeat, out) for s in scenes]
            print(table(rows, mode, args.horizon_s))
            print()
    print(f"(load average {os.getloadavg()[0]:.1f}; solve: the median of {args.repeat} solves)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
