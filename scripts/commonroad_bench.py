#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""How fast recorded scenes are imported and solved, against the issue's
targets (a 12-vehicle, 3 s scene in <= 20 ms; 24 vehicles in <= 50 ms, 10 Hz
replanning; docs/commonroad.md, "Speed"):

    scripts/commonroad_bench.py [--cli build/pilqr] [--repeat 7] [--horizon-s 3] [--callgrind] [--out DIR]

Scenes: US-101 (12 recorded cars and the ego), US-101 tiled (the scene and a
copy 300 m beside it: 24 cars and the ego, scripts/commonroad_derive.py) and
FRA Anglet (8 road users and the ego), each `--others interactive`. Per
scene: `pilqr import commonroad` (wall time of the command), `pilqr solve`
`--repeat` times (the result's solve_time_ms: median and fastest), the
iterations, and with `--callgrind` the instructions inside the solve
(valgrind's callgrind, a count that does not vary with the machine's load).

The second table checks from outside what `pilqr solve` does with these
scenes: their hard road rows each bind one agent, so the solve decomposes
the game without them and keeps that answer where the rows hold
(docs/scaling.md, "When it runs"). The scenario is solved once more with its
`constraints:` block left out (soft road terms only, one thread), and that
result is checked against the full scenario: `pilqr solve S.yaml --init
SOFT.json --max-iterations 0` reports whether it converged (a stationary
point) and the hard rows' largest violation there; `same` is the largest
difference of its states from the first table's.

Prints Markdown tables and the load average; the figures are the
machine's, so run it on a quiet one."""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import commonroad_derive as derive  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data" / "commonroad"


def run(command) -> subprocess.CompletedProcess:
    done = subprocess.run([str(c) for c in command], capture_output=True, text=True)
    if done.returncode not in (0, 1):
        sys.stderr.write(f"failed ({done.returncode}): {' '.join(map(str, command))}\n{done.stderr}")
        raise SystemExit(1)
    return done


def without_constraints(yaml: str) -> str:
    """The scenario text without its top-level `constraints:` block."""
    lines, out, skipping = yaml.split("\n"), [], False
    for line in lines:
        if line.startswith("constraints:"):
            skipping = True
            continue
        if skipping and line and not line.startswith((" ", "#")):
            skipping = False
        if not skipping:
            out.append(line)
    return "\n".join(out)


def instructions_command(cli, scenario, out, threads: int = 1) -> list:
    """valgrind's callgrind around one `pilqr solve`, counting inside solveGame only (not the loading)."""
    # One thread: callgrind counts a thread's instructions only below solveGame, which pool threads are not.
    return ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out / 'callgrind.out'}",
            "--toggle-collect=pilqr::solveGame(*", cli, "solve", scenario, "-o", out / "callgrind.json", "-q",
            "--threads", str(threads)]


def instructions(cli: str, scenario: pathlib.Path, out: pathlib.Path, threads: int = 1) -> int:
    run(instructions_command(cli, scenario, out, threads))
    text = run(["callgrind_annotate", out / "callgrind.out"]).stdout
    return int(re.search(r"([\d,]+) \(100.0%\)\s+PROGRAM TOTALS", text).group(1).replace(",", ""))


def tiled_us101(out: pathlib.Path) -> pathlib.Path:
    """US-101 and a copy 300 m beside it (24 recorded cars and the ego), written into `out`."""
    tiled = out / "USA_US101-3_3_T-1_tiled.xml"
    derive.write(derive.tile(ET.parse(DATA / "USA_US101-3_3_T-1.xml").getroot(), 0.0, 300.0), str(tiled))
    return tiled


def speed_scenes(out: pathlib.Path):
    """(label, XML, the issue's solve-time target in ms) of the scenes measured for speed; the tiled one is
    written into `out`."""
    return [("US-101", DATA / "USA_US101-3_3_T-1.xml", 20.0), ("US-101 tiled", tiled_us101(out), 50.0),
            ("FRA Anglet", DATA / "FRA_Anglet-1_1_T-1.xml", 20.0)]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--cli", default=str(ROOT / "build" / "pilqr"))
    p.add_argument("--repeat", type=int, default=7)
    p.add_argument("--horizon-s", type=float, default=3.0)
    p.add_argument("--callgrind", action="store_true", help="also count the solve's instructions (valgrind)")
    p.add_argument("--out", help="folder for the scenes, scenarios and results (default: a temporary one)")
    a = p.parse_args(argv)
    if a.repeat < 1:
        p.error("--repeat must be at least 1")
    if a.callgrind and not shutil.which("valgrind"):
        p.error("--callgrind needs valgrind (apt-get install valgrind)")
    with tempfile.TemporaryDirectory() as scratch:
        out = pathlib.Path(a.out or scratch)
        out.mkdir(parents=True, exist_ok=True)
        scenes = speed_scenes(out)
        print("| scene | agents | couplings | import | solve: median / fastest | target | iterations |"
              + (" instructions |" if a.callgrind else ""))
        print("|---|---|---|---|---|---|---|" + ("---|" if a.callgrind else ""))
        rows = []
        for label, xml, target in scenes:
            yaml = out / f"{xml.stem}.yaml"
            began = time.perf_counter()
            run([a.cli, "import", "commonroad", xml, "-o", yaml, "--horizon-s", a.horizon_s, "-q"])
            import_ms = 1000.0 * (time.perf_counter() - began)
            times, result = [], None
            for i in range(a.repeat):
                target_json = out / f"{xml.stem}.{i}.json"
                run([a.cli, "solve", yaml, "-o", target_json, "-q"])
                result = json.loads(target_json.read_text())
                times.append(result["solve_time_ms"])
            couplings = yaml.read_text().count("type: footprint_proximity")
            median = statistics.median(times)
            line = (f"| {label} | {len(result['agents'])} | {couplings} | {import_ms:.0f} ms "
                    f"| {median:.1f} / {min(times):.1f} ms | {'<=' if median <= target else '>'} {target:g} ms "
                    f"| {result['iterations']} ({result['status']}) |")
            if a.callgrind:
                line += f" {instructions(a.cli, yaml, out) / 1e6:.0f} M |"
            print(line, flush=True)
            rows.append((label, yaml, result))
        print("\nDecomposed (the hard road rows left out, then checked at its solution):\n")
        print("| scene | groups (largest) | solve: median / fastest | target | iterations "
              "| imported game at it | road violation | same |" + (" instructions |" if a.callgrind else ""))
        print("|---|---|---|---|---|---|---|---|" + ("---|" if a.callgrind else ""))
        for (label, yaml, joint), (_, _, target) in zip(rows, scenes):
            soft = out / f"{yaml.stem}.soft.yaml"
            soft.write_text(without_constraints(yaml.read_text()))
            times, result = [], None
            for i in range(a.repeat):
                soft_json = out / f"{yaml.stem}.soft.{i}.json"
                run([a.cli, "solve", soft, "-o", soft_json, "-q", "--threads", "1"])
                result = json.loads(soft_json.read_text())
                times.append(result["solve_time_ms"])
            check = out / f"{yaml.stem}.check.json"
            run([a.cli, "solve", yaml, "--init", soft_json, "--max-iterations", "0", "-o", check, "-q"])
            checked = json.loads(check.read_text())
            d = result.get("decomposition") or {}
            same = max(abs(x - y) for p, q in zip(joint["agents"], result["agents"])
                       for r1, r2 in zip(p["states"], q["states"]) for x, y in zip(r1, r2))
            median = statistics.median(times)
            line = (f"| {label} | {d.get('components', 1)} ({d.get('largest_component', len(result['agents']))}) "
                    f"| {median:.1f} / {min(times):.1f} ms | {'<=' if median <= target else '>'} {target:g} ms "
                    f"| {result['iterations']} ({result['status']}) | {checked['status']} "
                    f"| {checked['constraints']['max_violation']:.1e} | {same:.0e} m |")
            if a.callgrind:
                line += f" {instructions(a.cli, soft, out, threads=1) / 1e6:.0f} M |"
            print(line, flush=True)
    print(f"\n(load average {os.getloadavg()[0]:.1f}, {os.cpu_count()} cores; solve: {a.repeat} solves each)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
