# SPDX-License-Identifier: BSD-3-Clause
"""The benchmark report: one run of the headline benchmarks into one JSON, and docs/benchmarks.md's tables
generated from it (scripts/bench-report.sh runs this file).

    python3 scripts/bench_report.py run [--quick] [-o REPORT.json] [--doc DOC.md] [--build DIR]
    python3 scripts/bench_report.py render REPORT.json DOC.md [--check]

`run` measures: the matched Monte Carlo study against open-loop iLQGames (cold and warm-started from Potential
iLQR's solution, the warm start's time counted) and against feedback iLQGames; scaling in N (circle, spread,
field); the receding-horizon replan (pilqr mpc); instructions per solve (callgrind over a fixed set of Monte
Carlo instances, Potential iLQR alone, minus a run with none); recorded CommonRoad scenes imported and solved in
both `--others` modes at two start steps, checked by scripts/commonroad_audit.py's outside reader (ADE against
constant velocity, knots off the lanelets, new overlaps) and timed against the issue's targets. Its header
records the date, the commit, the CPU, the load average as /proc/loadavg gives it at the start and the end, and
the build level the binaries report.
`render` rewrites every block between `<!-- report:table NAME -->` and `<!-- /report -->` in DOC.md with table
NAME made from the JSON; with --check it changes nothing and exits 1 when a block differs (a hand edit).
"""
import argparse
import csv
import datetime
import json
import math
import os
import pathlib
import re
import shlex
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))
import commonroad_audit  # noqa: E402  (the outside checker of imported scenes)
import commonroad_bench  # noqa: E402  (the scenes with speed targets, the instruction count)

FORMAT = 1
GAPS = (1e-3, 1e-6)

# --------------------------------------------------------------------------
# What one run measures. Each step: the command line (relative to the repository, as docs/benchmarks.md shows
# it), in full and in --quick form.

MONTE_CARLO = {"full": 1000, "quick": 6}
MONTE_CARLO_FEEDBACK = {"full": 1000, "quick": 4}
MONTE_CARLO_ASYMMETRIC = {"full": 200, "quick": 4}
ASYMMETRIC_SCENARIO = "tests/data/asymmetric_merge3.yaml"
SCALING_AGENTS = {"full": "2,4,8,16,32", "quick": "2,4"}
SCALING_REPEAT = {"full": "3", "quick": "1"}
FIELD_AGENTS = {"full": "10,100,1000", "quick": "10"}
FIELD_ONE_THREAD = {"full": "100", "quick": "10"}
MPC_RUNS = {"full": 5, "quick": 1}
MPC_FIELD_AGENTS = {"full": 100, "quick": 10}
INSTRUCTION_INSTANCES = {"full": 50, "quick": 2}
COMMONROAD_DATA = ROOT / "tests" / "data" / "commonroad"
COMMONROAD_SCENES = {"full": ("USA_US101-3_3_T-1", "FRA_Anglet-1_1_T-1", "ZAM_Tutorial-1_2_T-1"),
                     "quick": ("USA_US101-3_3_T-1",)}
COMMONROAD_TILED = {"full": True, "quick": False}
COMMONROAD_T0 = (0, 10)
COMMONROAD_OTHERS = ("interactive", "recorded")
COMMONROAD_HORIZON_S = 3.0
COMMONROAD_REPEAT = {"full": 5, "quick": 1}


def commands(mode, out):
    """name -> argv of every measured command of one run, outputs under `out` (a folder)."""
    o = lambda name: str(out / name)  # noqa: E731
    return {
        "montecarlo_open_loop": ["build/pilqr", "bench", "montecarlo", "--n", str(MONTE_CARLO[mode]), "--seed", "1",
                                 "--warm-baseline", "--no-plot", "-q", "-o", o("mc-open-loop")],
        "montecarlo_feedback": ["build/pilqr", "bench", "montecarlo", "--n", str(MONTE_CARLO_FEEDBACK[mode]),
                                "--seed", "1", "--equilibrium", "feedback", "--no-plot", "-q", "-o", o("mc-feedback")],
        "montecarlo_asymmetric": ["build/pilqr", "bench", "montecarlo", "--scenario", ASYMMETRIC_SCENARIO, "--n",
                                  str(MONTE_CARLO_ASYMMETRIC[mode]), "--seed", "1", "--warm-baseline", "--no-plot",
                                  "-q", "-o", o("mc-asymmetric")],
        "scaling": ["build/pilqr", "bench", "scaling", "--agents", SCALING_AGENTS[mode], "--repeat",
                    SCALING_REPEAT[mode], "--no-plot", "-q", "-o", o("scaling")],
        "scaling_field": ["build/pilqr", "bench", "scaling", "--layout", "field", "--agents", FIELD_AGENTS[mode],
                          "--repeat", SCALING_REPEAT[mode], "--no-plot", "-q", "-o", o("field")],
        "scaling_field_one_thread": ["build/pilqr", "bench", "scaling", "--layout", "field", "--agents",
                                     FIELD_ONE_THREAD[mode], "--threads", "1", "--repeat", SCALING_REPEAT[mode],
                                     "--no-plot", "-q", "-o", o("field-1-thread")],
    }


def mpc_commands(mode, out):
    """(scenario label, argv to write the scenario or None, argv of one closed-loop run) per MPC case."""
    n = MPC_FIELD_AGENTS[mode]
    field = str(out / f"field{n}.yaml")
    return [
        ("intersection3", None,
         ["build/pilqr", "mpc", "scenarios/intersection3.yaml", "-q", "-o", str(out / "i3.run.json")]),
        ("quad_swap", None, ["build/pilqr", "mpc", "scenarios/quad_swap.yaml", "-q", "-o", str(out / "swap.run.json")]),
        (f"field, N = {n}",
         ["build/pilqr", "bench", "scaling", "--layout", "field", "--write-scenario", str(n), field, "-q"],
         ["build/pilqr", "mpc", field, "--rate", "10", "--horizon-steps", "25", "--threads", "2", "-q", "-o",
          str(out / "field.run.json")]),
    ]


# --------------------------------------------------------------------------
# Running.


def shown(argv, out):
    """The command as docs/benchmarks.md shows it: outputs under out/bench-report."""
    return " ".join(shlex.quote(a.replace(str(out), "out/bench-report")) for a in argv)


def run_command(argv, build, log):
    argv = [str(build / a[len("build/"):]) if a.startswith("build/") else a for a in argv]
    start = time.monotonic()
    p = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True)
    log.append(f"{time.monotonic() - start:7.1f} s  {' '.join(argv)}")
    if p.returncode not in (0, 1):
        sys.exit(f"bench-report: {' '.join(argv)} exited {p.returncode}:\n{p.stderr}")
    return p


def load_average():
    return [float(x) for x in pathlib.Path("/proc/loadavg").read_text().split()[:3]]


def cpu_model():
    for line in pathlib.Path("/proc/cpuinfo").read_text().splitlines():
        if line.startswith("model name"):
            return line.split(":", 1)[1].strip()
    return "unknown"


def git(*args):
    p = subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True)
    return p.stdout.strip() if p.returncode == 0 else ""


def nearest_rank(values, q):
    v = sorted(values)
    return v[min(max(math.ceil(q * len(v)), 1), len(v)) - 1]


def mpc_case(label, write, argv, runs, build, out, log):
    """Replan times of `runs` closed-loop runs: the first replan (cold, from zero controls) apart from the warm
    ones, pooled over the runs."""
    if write:
        run_command(write, build, log)
    first, warm, iterations, over, steps = [], [], [], 0, 0
    for _ in range(runs):
        run_command(argv, build, log)
        doc = json.loads(pathlib.Path(argv[argv.index("-o") + 1]).read_text())
        plans = doc["plans"]
        first.append(plans[0]["solve_time_ms"])
        warm += [p["solve_time_ms"] for p in plans[1:]]
        iterations += [p["iterations"] for p in plans[1:]]
        over += doc["over_budget_steps"]
        steps += len(plans)
        plan_dt, plant_dt, horizon = doc["dt"], doc["plant_dt"], doc["plan_horizon"]
    return {"scenario": label, "command": shown(argv, out), "scenario_command": shown(write, out) if write else None,
            "runs": runs, "replans": steps, "plan": f"{horizon} × {plan_dt:g} s", "rate_hz": round(1.0 / plant_dt, 6),
            "first_replan_ms_median": statistics.median(first),
            "warm_replans": len(warm),
            "warm_median_ms": statistics.median(warm) if warm else None,
            "warm_p95_ms": nearest_rank(warm, 0.95) if warm else None,
            "warm_max_ms": max(warm) if warm else None,
            "warm_iterations_median": statistics.median(iterations) if iterations else None,
            "over_budget_replans": over}


def callgrind_total(argv, build, out, name, log):
    target = out / f"callgrind.{name}.out"
    run_command(["valgrind", "--tool=callgrind", f"--callgrind-out-file={target}", *argv], build, log)
    for line in target.read_text().splitlines():
        if line.startswith("totals:") or line.startswith("summary:"):
            return int(line.split()[1])
    sys.exit(f"bench-report: no instruction total in {target}")


def instructions(mode, build, out, log, monte_carlo_csv):
    """Callgrind's count of N solves less that of none; the solves are checked against the Monte Carlo run's
    rows of the same instances (iterations and potentials summed)."""
    n = INSTRUCTION_INSTANCES[mode]
    argv = ["build/pilqr_solve_instances", "scenarios/intersection3.yaml", str(n), "--seed", "1"]
    empty = argv[:2] + ["0", "--seed", "1"]
    total = callgrind_total(argv, build, out, "n", log)
    load = callgrind_total(empty, build, out, "0", log)
    printed = run_command(argv, build, log).stdout.split()
    iterations = int(printed[printed.index("iterations") + 1])
    potentials = float(printed[printed.index("potentials") + 1])
    with open(monte_carlo_csv) as f:
        rows = [r for r in csv.DictReader(f) if r["solver"] == "potential_ilqr" and int(r["instance"]) < n]
    same = (len(rows) == n and sum(int(r["iterations"]) for r in rows) == iterations and
            math.isclose(sum(float(r["potential"]) for r in rows), potentials, rel_tol=1e-8))
    return {"command": "valgrind --tool=callgrind " + shown(argv, out),
            "baseline_command": "valgrind --tool=callgrind " + shown(empty, out),
            "scenario": "intersection3", "solver": "potential_ilqr", "instances": n, "total": total,
            "without_solves": load, "per_solve": (total - load) / n, "iterations_per_solve": iterations / n,
            "same_solves_as_monte_carlo": same}


def commonroad_import(xml, yaml, horizon_s, t0, others):
    return ["build/pilqr", "import", "commonroad", str(xml), "-o", str(yaml), "--horizon-s", str(horizon_s),
            "--t0", str(t0), "--others", others, "-q"]


def commonroad_solve(yaml, result):
    return ["build/pilqr", "solve", str(yaml), "-o", str(result), "-q"]


def commonroad_scenes(mode, out):
    """(label, XML, solve-time target in ms or None) of every scene measured: the shipped ones and US-101 tiled
    (commonroad_bench.py's scenes, whose targets these are; the tiled one written into `out`)."""
    targets = {xml.name: (label, target) for label, xml, target in commonroad_bench.speed_scenes(out)}
    scenes = [COMMONROAD_DATA / f"{stem}.xml" for stem in COMMONROAD_SCENES[mode]]
    if COMMONROAD_TILED[mode]:
        scenes.append(out / "USA_US101-3_3_T-1_tiled.xml")
    return [(xml.stem, xml, targets[xml.name][1] if xml.name in targets else None) for xml in scenes]


def commonroad_row(label, xml, target, t0, others, mode, build, out, log):
    """One imported scene, solved `repeat` times, its instructions counted, and the last result checked from
    outside (commonroad_audit.check: ADE against the recording and constant velocity, lanelet polygons,
    rectangle overlaps)."""
    scene = commonroad_audit.Scene(xml)
    horizon = scene.horizon_within(t0, COMMONROAD_HORIZON_S)
    stem = out / f"cr-{xml.stem}-{t0}-{others}"
    yaml, result_path = stem.with_suffix(".yaml"), stem.with_suffix(".json")
    imported = commonroad_import(xml.relative_to(ROOT) if xml.is_relative_to(ROOT) else xml, yaml, f"{horizon:g}",
                                 t0, others)
    if run_command(imported, build, log).returncode != 0:
        sys.exit(f"bench-report: {' '.join(imported)} failed")
    times = []
    for _ in range(COMMONROAD_REPEAT[mode]):
        run_command(commonroad_solve(yaml, result_path), build, log)
        result = json.loads(result_path.read_text())
        times.append(result["solve_time_ms"])
    started = time.monotonic()
    count = commonroad_bench.instructions(str(build / "pilqr"), yaml, out)
    log.append(f"{time.monotonic() - started:7.1f} s  callgrind: {yaml.name}")
    verdict = commonroad_audit.check(scene, result, t0, horizon)
    road_users = sum(1 for o in scene.obstacles.values() if not o["static"] and t0 in o["states"])
    planned = len(result["agents"])
    return {"scene": label, "version": scene.version, "t0": t0, "others": others, "horizon_s": horizon,
            "recording_ends_step": scene.last_step(), "vehicles": road_users + 1, "planned": planned,
            "status": result["status"], "iterations": result["iterations"], "repeats": len(times),
            "solve_ms_median": statistics.median(times), "solve_ms_fastest": min(times),
            "instructions": count, "target_ms": target if (others, t0) == ("interactive", 0) else None,
            "groups": (result.get("decomposition") or {}).get("components"),
            "compared": verdict["compared"], "ade_plan": verdict["ade_plan"], "ade_cv": verdict["ade_cv"],
            "ratio": verdict["ratio"], "knots": verdict["knots"], "off_road": verdict["off_road"],
            "new_overlaps": len(verdict["overlaps"]),
            "overlap_examples": [f"{a} - {b} at knot {k}" for a, b, k in verdict["overlaps"][:3]],
            "errors": verdict["errors"], "import_command": shown(imported, out)}


def commonroad(mode, build, out, log):
    started = time.monotonic()
    rows = [commonroad_row(label, xml, target, t0, others, mode, build, out, log)
            for label, xml, target in commonroad_scenes(mode, out)
            for t0 in COMMONROAD_T0 for others in COMMONROAD_OTHERS]
    template = out / "S"
    return {"horizon_s": COMMONROAD_HORIZON_S, "t0": list(COMMONROAD_T0), "repeats": COMMONROAD_REPEAT[mode],
            "tiled_command": shown(["scripts/commonroad_derive.py", "tests/data/commonroad/USA_US101-3_3_T-1.xml",
                                    "-o", str(out / "USA_US101-3_3_T-1_tiled.xml"), "--tile", "0,300"], out),
            "import_command": shown(commonroad_import("SCENE.xml", template.with_suffix(".yaml"), "H", "T0", "MODE"),
                                    out),
            "solve_command": shown(commonroad_solve(template.with_suffix(".yaml"), template.with_suffix(".json")),
                                   out),
            "instructions_command": shown([str(a) for a in commonroad_bench.instructions_command(
                "build/pilqr", template.with_suffix(".yaml"), out)], out),
            "rows": rows, "duration_s": round(time.monotonic() - started, 1)}


def run(args):
    mode = "quick" if args.quick else "full"
    build = pathlib.Path(args.build).resolve()
    for program in ("pilqr", "pilqr_solve_instances"):
        if not (build / program).exists():
            sys.exit(f"bench-report: {build / program} is missing; build it first "
                     f"(cmake --build {args.build} --target pilqr_cli pilqr_solve_instances)")
    started = time.monotonic()
    header = {"date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
              "commit": git("rev-parse", "--short=12", "HEAD") or "unknown",
              # The binaries' sources: edits to docs/ (the report itself) do not count.
              "uncommitted_changes": bool(git("status", "--porcelain", "--untracked-files=no", "--", ".",
                                              ":(exclude)docs")),
              "cpu": cpu_model(), "cores": os.cpu_count(), "load_average_start": load_average(), "mode": mode}
    report = {"format": FORMAT, "header": header}
    log = []
    with tempfile.TemporaryDirectory(prefix="pilqr-bench-report.") as tmp:
        out = pathlib.Path(tmp)
        for name, argv in commands(mode, out).items():
            run_command(argv, build, log)
            summary = json.loads((pathlib.Path(argv[argv.index("-o") + 1]) / "summary.json").read_text())
            report[name] = {"command": shown(argv, out), "summary": summary}
        report["mpc"] = [mpc_case(label, write, argv, MPC_RUNS[mode], build, out, log)
                         for label, write, argv in mpc_commands(mode, out)]
        report["instructions"] = instructions(mode, build, out, log, out / "mc-open-loop" / "results.csv")
        report["commonroad"] = commonroad(mode, build, out, log)
    levels = {report[k]["summary"]["cpu_level"] for k in commands(mode, pathlib.Path()).keys()}
    header["cpu_level"] = levels.pop() if len(levels) == 1 else "mixed"
    header["load_average_end"] = load_average()
    header["duration_s"] = round(time.monotonic() - started, 1)
    output = pathlib.Path(args.output)
    output.parent.mkdir(parents=True, exist_ok=True)
    output.write_text(json.dumps(report, indent=1, sort_keys=True) + "\n")
    print("\n".join(log))
    print(f"bench-report: wrote {output} ({header['duration_s']} s, load average {header['load_average_start']} "
          f"-> {header['load_average_end']})")
    if args.doc:
        changed = render_file(output, pathlib.Path(args.doc))
        print(f"bench-report: {'regenerated the tables of' if changed else 'tables unchanged in'} {args.doc}")


# --------------------------------------------------------------------------
# Tables.


def sig(x, digits=3):
    """x to `digits` significant digits, plainly written (0.812, 12.3, 245, 1250)."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "–"
    if x == 0:
        return "0"
    decimals = max(digits - 1 - math.floor(math.log10(abs(x))), 0)
    return f"{x:.{decimals}f}"


def gap_text(gap):
    return f"{gap:.0e}".replace("e-0", "e-")


def table(head, rows):
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return lines


def header_table(report):
    h = report["header"]
    load = lambda v: " / ".join(f"{x:.2f}" for x in v)  # noqa: E731
    return table(["run", "value"], [
        ["date", h["date"]],
        ["commit", f"`{h['commit']}`" + (" (with uncommitted changes outside docs/)" if h["uncommitted_changes"]
                                          else "")],
        ["CPU", f"{h['cpu']}, {h['cores']} cores"],
        ["load average (1 / 5 / 15 min), start", load(h["load_average_start"])],
        ["load average (1 / 5 / 15 min), end", load(h["load_average_end"])],
        ["build level", h["cpu_level"]],
        ["mode", h["mode"] + f", {h['duration_s']:.0f} s"],
    ])


def reached(entry, n):
    return f"{entry['reached']}/{n}, {sig(entry['median_ms'])}" if entry["reached"] else f"0/{n}"


def ratio(m):
    if not m["both_reached"]:
        return "–"
    lo, hi = m["ratio_ci95"]
    return f"{sig(m['ratio_median'])}× [{sig(lo)}, {sig(hi)}]"


def matched_table(report):
    rows = []
    cases = [("montecarlo_open_loop", "matched", "open-loop iLQGames, from zero controls"),
             ("montecarlo_open_loop", "matched_warm", "open-loop iLQGames, warm-started (warm start counted)"),
             ("montecarlo_feedback", "matched", "feedback iLQGames (feedback certificate)")]
    for run, key, label in cases:
        s = report[run]["summary"]
        n = s["instances"]
        for m in s[key]:
            rows.append([label, gap_text(m["gap"]), reached(m["potential_ilqr"], n), reached(m["ilqgames"], n),
                         f"{m['both_reached']}/{n}", ratio(m)])
    return table(["baseline", "gap", "Potential iLQR: reached, median ms", "baseline: reached, median ms",
                  "both reached", "ratio baseline / Potential iLQR, median [95 % CI]"], rows)


def stopping_row(label, x, n):
    return [label, x["stopping_rule"], sig(x["mean_ms"]), sig(x["sd_ms"]), sig(x["median_ms"]), sig(x["p95_ms"]),
            sig(x["max_ms"]), f"{x['successes']}/{n}"]


def stopping_table(report):
    ol, fb = report["montecarlo_open_loop"]["summary"], report["montecarlo_feedback"]["summary"]
    rows = [stopping_row("Potential iLQR", ol["potential_ilqr"], ol["instances"]),
            stopping_row("open-loop iLQGames", ol["ilqgames"], ol["instances"]),
            stopping_row("open-loop iLQGames, warm-started (warm start counted)", ol["ilqgames_warm"],
                         ol["instances"]),
            stopping_row("Potential iLQR (the feedback run)", fb["potential_ilqr"], fb["instances"]),
            stopping_row("feedback iLQGames", fb["ilqgames"], fb["instances"])]
    return table(["solver", "stopping rule", "mean ms", "sd", "median", "p95", "max", "converged"], rows)


def asymmetric_table(report):
    s = report["montecarlo_asymmetric"]["summary"]
    n = s["instances"]
    cold, warm = s["matched"], s["matched_warm"]
    rows = []
    for label, solver, matched, side in (
            ("Potential iLQR on the symmetrized game", s["potential_ilqr"], cold, "potential_ilqr"),
            ("open-loop iLQGames, from zero controls", s["ilqgames"], cold, "ilqgames"),
            ("open-loop iLQGames, warm-started (warm start counted)", s["ilqgames_warm"], warm, "ilqgames")):
        rows.append([label, f"{solver['successes']}/{n}", sig(solver["median_ms"]),
                     *[reached(m[side], n) for m in matched]])
    return table(["solver", "converged (own rule)", "median ms (own rule)",
                  *[f"gap ≤ {gap_text(m['gap'])} on the scenario: reached, median ms" for m in cold]], rows)


def scaling_rows(summary, layout, solver):
    return {r["agents"]: r for r in summary["layouts"].get(layout, {}).get(solver, {}).get("rows", [])}


def scaling_table(report):
    s = report["scaling"]["summary"]
    cells = {(layout, solver): scaling_rows(s, layout, solver)
             for layout in ("circle", "spread") for solver in ("potential_ilqr", "ilqgames")}
    agents = sorted({n for rows in cells.values() for n in rows})

    def cell(layout, solver, n, solve):
        r = cells[(layout, solver)].get(n)
        if r is None:
            return "–"
        text = f"{sig(r['per_iteration_ms'])} ({r['iterations']}" + (")" if r["status"] == "converged" else
                                                                       f", {r['status']})")
        return text + (f" → {sig(r['per_solve_ms'])}" if solve and r["status"] == "converged" else "")

    rows = [[n, cell("circle", "potential_ilqr", n, True), cell("circle", "ilqgames", n, False),
             cell("spread", "potential_ilqr", n, True), cell("spread", "ilqgames", n, False)] for n in agents]
    return table(["N", "circle: Potential iLQR ms/iteration (iterations) → ms/solve",
                  "circle: iLQGames ms/iteration (iterations)",
                  "spread: Potential iLQR ms/iteration (iterations) → ms/solve",
                  "spread: iLQGames ms/iteration (iterations)"], rows)


def exponent_table(report):
    def fitted(e, key):
        if len({r["agents"] for r in e["rows"]}) < 2:  # a slope needs two sizes
            return "–"
        # A per-solve time at the iteration cap is not a solve's time: no per-solve slope through it.
        if key == "per_solve_exponent" and any(r["status"] != "converged" for r in e["rows"]):
            return "– (a size did not converge)"
        return sig(e[key])

    s = report["scaling"]["summary"]
    rows = []
    for layout in ("circle", "spread"):
        for solver, label in (("potential_ilqr", "Potential iLQR"), ("ilqgames", "iLQGames")):
            e = s["layouts"].get(layout, {}).get(solver)
            if e:
                rows.append([layout, label, fitted(e, "per_iteration_exponent"), fitted(e, "per_solve_exponent")])
    f = report["scaling_field"]["summary"]["layouts"]["field"]["potential_ilqr"]
    rows.append(["field", "Potential iLQR (decomposed)", fitted(f, "per_iteration_exponent"),
                 fitted(f, "per_solve_exponent")])
    return table(["layout", "solver", "per-iteration exponent", "per-solve exponent"], rows)


def field_table(report):
    rows = []
    for key in ("scaling_field", "scaling_field_one_thread"):
        s = report[key]["summary"]
        threads = s["threads"] or "all cores"
        for r in s["layouts"]["field"]["potential_ilqr"]["rows"]:
            rows.append([r["agents"], threads, sig(r["per_solve_ms"]), r["iterations"], r["status"],
                         r["components"], r["largest_component"], sig(r["memory_mb"]),
                         f"{r['certificate_gap']:.1e} ({r['certified_agents']})"])
    return table(["N", "threads", "ms/solve", "iterations (largest component)", "status", "components", "largest",
                  "peak RSS MB", "certificate gap (agents)"], rows)


def mpc_table(report):
    rows = [[c["scenario"], c["plan"], f"{c['rate_hz']:g} Hz",
             f"{c['replans']} ({c['runs']} run{'s' if c['runs'] > 1 else ''})", sig(c["first_replan_ms_median"]),
             f"{sig(c['warm_median_ms'])} / {sig(c['warm_p95_ms'])} / {sig(c['warm_max_ms'])}",
             f"{c['warm_iterations_median']:g}", c["over_budget_replans"]] for c in report["mpc"]]
    return table(["scenario", "plan", "replan rate", "replans", "first replan ms (median)",
                  "warm replans ms: median / p95 / max", "iterations per warm replan (median)",
                  "over budget"], rows)


def instructions_table(report):
    x = report["instructions"]
    return table(["instances", "instructions, all", "instructions, no instance", "per solve", "iterations per solve",
                  "the Monte Carlo run's iterations and potentials"],
                 [[x["instances"], f"{x['total']:,}", f"{x['without_solves']:,}", f"{x['per_solve'] / 1e6:.2f} M",
                   sig(x["iterations_per_solve"]), "the same" if x["same_solves_as_monte_carlo"] else "DIFFERENT"]])


def commands_table(report):
    rows = [[name, f"`{report[name]['command']}`"] for name in
            ("montecarlo_open_loop", "montecarlo_feedback", "montecarlo_asymmetric", "scaling", "scaling_field",
             "scaling_field_one_thread")]
    for c in report["mpc"]:
        if c["scenario_command"]:
            rows.append([f"mpc: {c['scenario']}, the scenario", f"`{c['scenario_command']}`"])
        rows.append([f"mpc: {c['scenario']}", f"`{c['command']}`"])
    rows += [["instructions", f"`{report['instructions']['command']}`"],
             ["instructions, no instance", f"`{report['instructions']['baseline_command']}`"]]
    c = report["commonroad"]
    rows += [["commonroad: US-101 tiled (the same scene, written by commonroad_bench.py)", f"`{c['tiled_command']}`"],
             ["commonroad: import, per scene, t0 and mode", f"`{c['import_command']}`"],
             [f"commonroad: solve ({c['repeats']} times)", f"`{c['solve_command']}`"],
             ["commonroad: instructions inside the solve", f"`{c['instructions_command']}`"]]
    return table(["measurement", "command"], rows)


def commonroad_table(report):
    c = report["commonroad"]

    def horizon(r):
        short = r["horizon_s"] < c["horizon_s"]
        return f"{r['horizon_s']:g} s" + (f" (recording ends at step {r['recording_ends_step']})" if short else "")

    def ade(r):
        return "–" if r["ade_plan"] is None else f"{r['ade_plan']:.3f} / {r['ade_cv']:.3f} ({r['compared']})"

    rows = [[r["scene"], r["t0"], horizon(r), r["others"], f"{r['vehicles']} ({r['planned']})",
             "yes" if r["status"] == "converged" else f"no ({r['status']})", r["iterations"],
             sig(r["solve_ms_median"]), f"{r['instructions'] / 1e6:.0f} M", ade(r),
             "–" if r["ratio"] is None else f"{r['ratio']:.3f}", f"{r['off_road']} of {r['knots']}",
             r["new_overlaps"] if not r["overlap_examples"] else
             f"{r['new_overlaps']} ({', '.join(r['overlap_examples'])})"] for r in c["rows"]]
    return table(["scene", "t0", "horizon", "others", "vehicles (planned)", "converged", "iterations",
                  f"solve ms (median of {c['repeats']})", "instructions", "ADE plan / CV, m (agents compared)",
                  "ratio", "off-road knots", "planned overlaps not in the recording"], rows)


def commonroad_speed_table(report):
    rows = [[r["scene"], r["vehicles"], r["groups"] or 1,
             f"{sig(r['solve_ms_median'])} / {sig(r['solve_ms_fastest'])}", f"≤ {r['target_ms']:g}",
             "yes" if r["solve_ms_median"] <= r["target_ms"] else "no", f"{r['instructions'] / 1e6:.0f} M"]
            for r in report["commonroad"]["rows"] if r["target_ms"] is not None]
    return table(["scene (interactive, t0 = 0, 3 s)", "vehicles", "groups", "solve ms: median / fastest",
                  "target ms", "met", "instructions"], rows)


TABLES = {"header": header_table, "commands": commands_table, "matched": matched_table,
          "stopping": stopping_table, "asymmetric": asymmetric_table, "scaling": scaling_table,
          "exponents": exponent_table, "field": field_table,
          "mpc": mpc_table, "instructions": instructions_table, "commonroad": commonroad_table,
          "commonroad_speed": commonroad_speed_table}
BLOCK = re.compile(r"(<!-- report:table (?P<name>[a-z_]+) -->\n)(?P<body>.*?)(<!-- /report -->)", re.S)


def render(report, text):
    """`text` with every report block's body replaced by its table; ValueError for an unknown table name, a
    block never closed, or a report of another format."""
    if report.get("format") != FORMAT:
        raise ValueError(f"report format {report.get('format')!r}, expected {FORMAT}")
    opened = len(re.findall(r"<!-- report:table [a-z_]+ -->", text))
    blocks = list(BLOCK.finditer(text))
    if opened != len(blocks):
        raise ValueError(f"{opened} report blocks opened, {len(blocks)} closed by <!-- /report -->")
    for b in blocks:
        if b.group("name") not in TABLES:
            raise ValueError(f"unknown report table '{b.group('name')}' (known: {', '.join(TABLES)})")
    return BLOCK.sub(lambda b: b.group(1) + "\n".join(TABLES[b.group("name")](report)) + "\n" + b.group(4), text)


def render_file(report_path, doc_path, check=False):
    """Regenerates doc_path's tables (check: only compares); True when they differ."""
    report = json.loads(pathlib.Path(report_path).read_text())
    text = doc_path.read_text()
    new = render(report, text)
    if new != text and not check:
        doc_path.write_text(new)
    return new != text


def main(argv=None):
    p = argparse.ArgumentParser(prog="scripts/bench-report.sh", description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="measure, write the JSON (and the doc's tables with --doc)")
    r.add_argument("--quick", action="store_true", help="a few instances and sizes: for tests, not for figures")
    r.add_argument("-o", "--output", help="the JSON (default docs/benchmarks/report.json; --quick: "
                                          "out/bench-report/report.json)")
    r.add_argument("--doc", help="regenerate this Markdown file's tables (default with a full run: "
                                 "docs/benchmarks.md; --quick: none)")
    r.add_argument("--build", default="build", help="the build folder (default build)")
    g = sub.add_parser("render", help="regenerate (or --check) a Markdown file's tables from a report JSON")
    g.add_argument("report")
    g.add_argument("doc")
    g.add_argument("--check", action="store_true", help="change nothing; exit 1 when a table differs")
    args = p.parse_args(argv)
    if args.command == "run":
        if args.output is None:
            args.output = str(ROOT / ("out/bench-report/report.json" if args.quick else "docs/benchmarks/report.json"))
        if args.doc is None and not args.quick:
            args.doc = str(ROOT / "docs/benchmarks.md")
        run(args)
        return 0
    try:
        differs = render_file(args.report, pathlib.Path(args.doc), check=args.check)
    except (OSError, ValueError, KeyError) as e:
        print(f"bench-report: {e}", file=sys.stderr)
        return 2
    if args.check and differs:
        print(f"bench-report: the tables of {args.doc} differ from what {args.report} gives "
              f"(regenerate: scripts/bench-report.sh render {args.report} {args.doc})", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
