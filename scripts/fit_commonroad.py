#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Inverse games on recorded traffic (docs/inverse.md, "Real data").

For each CommonRoad scene: observe the first OBSERVE_S seconds of every
recorded vehicle, fit each one's lane term (its nominal speed, the trend of
that speed and the lateral offset from the lane's centre) with `pilqr fit
--prior` (and without the prior, `--variants plain`), then predict the next
PREDICT_S seconds from the fitted game, started at the recorded state at the
end of the observation, where a fitted trend has moved the nominal speed on
by OBSERVE_S seconds (the recorded vehicles only: the planning problem's
ego is left out, as nobody in the recording saw it). The prediction is compared with the recording by
`pilqr evaluate commonroad`, beside the same game un-fitted (the importer's
defaults: the speed and lateral offset at the start of the prediction) and
beside constant velocity.

  scripts/fit_commonroad.py [--pilqr build/pilqr] [--t0 0,5] [--fit nominal_speed,speed_trend,offset]
                            [--variants prior,plain] [--prior-width speed_trend=3] [--time-budget 120]
                            [--json OUT.json] [--keep DIR] [SCENE.xml ...]

Each fit runs with `pilqr fit --time-budget` (default 120 s; 0: no limit):
a fit that hits it keeps the best point it had, and the summary lists it.

Without scenes: the recorded ones of tests/data/commonroad/. Exit 1 when a
step fails (a fit or solve that does not converge is reported, not fatal).
"""
import argparse
import importlib.util
import json
import pathlib
import subprocess
import sys
import tempfile

import yaml

ROOT = pathlib.Path(__file__).resolve().parents[1]
# pilqr.commonroad is pure Python: loaded from its file, it needs no built extension.
_spec = importlib.util.spec_from_file_location("pilqr_commonroad", ROOT / "python" / "pilqr" / "commonroad.py")
commonroad = importlib.util.module_from_spec(_spec)
sys.modules[_spec.name] = commonroad  # dataclasses look their module up
_spec.loader.exec_module(commonroad)

RECORDED = ["USA_US101-3_3_T-1.xml", "FRA_Anglet-1_1_T-1.xml"]
# Seconds per fit: with the prior a fit takes seconds; without it one took over 15 minutes (docs/inverse.md).
DEFAULT_TIME_BUDGET = 120.0


def run(cmd, allowed=(0,)):
    done = subprocess.run([str(c) for c in cmd], capture_output=True, text=True)
    if done.returncode not in allowed:
        sys.exit(f"{' '.join(map(str, cmd))} failed (exit {done.returncode}):\n{done.stderr}")
    return done


def lane_term_index(agent):
    for i, term in enumerate(agent.get("costs") or []):
        if term.get("type") == "lane":
            return i
    return None


def observations(scene, scenario, first_step, steps, path):
    """The recorded positions of the scenario's recorded agents at steps 0..steps (knot k = step first_step + k)."""
    rows = ["agent,step,x,y"]
    observed = []
    for agent in scenario["agents"]:
        obstacle_id = commonroad._recorded_id(agent["name"])
        obstacle = scene.dynamic_obstacle(obstacle_id) if obstacle_id is not None else None
        if obstacle is None or lane_term_index(agent) is None:
            continue
        knots = [(k, obstacle.state_at(first_step + k)) for k in range(steps + 1)]
        knots = [(k, s) for k, s in knots if s is not None]
        if len(knots) < steps + 1:
            continue  # leaves the recording during the observation: nothing to fit it on
        observed.append(agent["name"])
        rows += [f"{agent['name']},{k},{s.position[0]!r},{s.position[1]!r}" for k, s in knots]
    path.write_text("\n".join(rows) + "\n")
    return observed


def recorded_only(scenario):
    """The scenario without the agents that are no recorded vehicle (the planning problem's ego): the recorded
    drivers did not see it, and imported at a t0 after the problem's start it stands where the problem began."""
    keep = {a["name"] for a in scenario["agents"] if commonroad._recorded_id(a["name"]) is not None}
    scenario["agents"] = [a for a in scenario["agents"] if a["name"] in keep]
    for key in ("couplings", "constraints"):
        entries = [e for e in scenario.get(key) or [] if all(n in keep for n in e.get("agents", []))]
        if entries:
            scenario[key] = entries
        else:
            scenario.pop(key, None)
    # The provenance block names its agents too (their sizes): a dropped agent leaves it.
    origin = (scenario.get("commonroad") or {}).get("agents")
    if isinstance(origin, dict):
        scenario["commonroad"]["agents"] = {n: v for n, v in origin.items() if n in keep}
        if not scenario["commonroad"]["agents"]:
            scenario["commonroad"].pop("agents")
    return scenario


def identifiable(lane_term, keys):
    """The keys the observed game depends on: a lane term with no lateral weight (a road user the import leaves
    undecided, or one changing lanes: docs/commonroad.md) does not pull to its offset, which nothing then fits."""
    return [k for k in keys if not (k == "offset" and lane_term.get("weight_lateral", 1.0) == 0.0)]


def shifted_nominal_speed(nominal_speed, speed_trend, seconds):
    """The lane term's nominal speed `seconds` after its game's start (docs/scenario-format.md, `speed_trend`):
    a game imported that much later starts from there, with the same trend."""
    return max(nominal_speed + speed_trend * seconds, min(nominal_speed, 0.0))


def apply_fit(scenario, fitted, keys_by_name, later_s=0.0):
    """Copies each fitted lane term's parameters (keys_by_name: agent name -> its fitted keys) into scenario, a
    game that starts later_s seconds after the fitted one: a fitted speed trend moves the nominal speed on by it."""
    by_name = {a["name"]: a for a in fitted["agents"]}
    for agent in scenario["agents"]:
        keys = keys_by_name.get(agent["name"])
        if not keys:
            continue
        own, theirs = lane_term_index(agent), lane_term_index(by_name[agent["name"]])
        if own is None or theirs is None:
            continue
        source, target = by_name[agent["name"]]["costs"][theirs], agent["costs"][own]
        for key in keys:
            if source.get(key) is not None:
                target[key] = source[key]
        if "speed_trend" in keys and source.get("speed_trend") is not None:
            target["nominal_speed"] = shifted_nominal_speed(source.get("nominal_speed", target.get("nominal_speed")),
                                                            source["speed_trend"], later_s)


def ade_fde(evaluation, horizon_index, names, which):
    ade, fde = [], []
    for agent in evaluation["agents"]:
        if agent["name"] not in names:
            continue
        a, f = agent[which]["ade"][horizon_index], agent[which]["fde"][horizon_index]
        if a is not None and f is not None:
            ade.append(a)
            fde.append(f)
    return (sum(ade) / len(ade), sum(fde) / len(fde), len(ade)) if ade else (None, None, 0)


def fit_command(pilqr, start, csv, params, variant, noise, time_budget, fitted_path, report_path, widths=None):
    """The `pilqr fit` command line of one variant (prior: --prior, with the widths {lane key: width} for the
    --params of those keys; plain: none), bounded by time_budget seconds."""
    extra = ["--prior"] if variant == "prior" else []
    if variant == "prior":
        for path in params[1::2]:
            key = path.rsplit(".", 1)[-1]
            if key in (widths or {}):
                extra += ["--prior-width", f"{path}={widths[key]:g}"]
    if noise:
        extra += ["--noise", noise]
    return [pilqr, "fit", start, csv, *params, *extra, "--time-budget", f"{time_budget:g}", "-o", fitted_path,
            "--report", report_path, "-q"]


def budget_hits(rows):
    """(scene, t0, variant) of every fit whose report says it ran out of its time budget."""
    return [(r["scene"], r["t0"], variant) for r in rows for variant, fit in r["fits"].items()
            if fit["status"] == "time_budget"]


def study(pilqr, xml, t0, observe_s, predict_s, fitted, variants, noise, work, time_budget=DEFAULT_TIME_BUDGET,
          widths=None):
    """One window: observe [t0, t0 + observe_s], predict the next predict_s; one fitted game per variant."""
    scene = commonroad.read(xml)
    observe_steps = round(observe_s / scene.dt)
    base = work / f"{pathlib.Path(xml).stem}_t{t0}"

    class Stem:  # base.with_suffix(".x.yaml") -> "<scene>_t<t0>.x.yaml"
        @staticmethod
        def with_suffix(suffix):
            return base.parent / (base.name + suffix)

    stem = Stem
    start, later = stem.with_suffix(".observe.yaml"), stem.with_suffix(".predict.yaml")
    # The observed game models every driver as keeping its lane (--undecided lane): the fit learns that model's
    # offset and speed from what each one did, where the prediction's import leaves some undecided.
    run([pilqr, "import", "commonroad", xml, "-o", start, "--horizon-s", observe_s + predict_s, "--t0", t0,
         "--undecided", "lane", "-q"])
    run([pilqr, "import", "commonroad", xml, "-o", later, "--horizon-s", predict_s, "--t0", t0 + observe_steps, "-q"])
    observe_game = recorded_only(yaml.safe_load(start.read_text()))
    predict_game = recorded_only(yaml.safe_load(later.read_text()))
    start.write_text(yaml.safe_dump(observe_game, sort_keys=False))
    later.write_text(yaml.safe_dump(predict_game, sort_keys=False))
    csv = stem.with_suffix(".observed.csv")
    names = observations(scene, observe_game, t0, observe_steps, csv)
    names = [n for n in names if any(a["name"] == n for a in predict_game["agents"])]
    params, fitted_keys = [], {}
    for agent in observe_game["agents"]:
        if agent["name"] in names:
            i = lane_term_index(agent)
            fitted_keys[agent["name"]] = identifiable(agent["costs"][i], fitted)
            for name in fitted_keys[agent["name"]]:
                params += ["--param", f"agents[{agent['name']}].costs[{i}].{name}"]
    row = {"scene": pathlib.Path(xml).name, "t0": t0, "vehicles": len(names), "observed_s": observe_s,
           "predicted_s": predict_s, "fitted_parameters": fitted, "fits": {}}
    games = [("unfitted", later)]
    for variant in variants:
        fitted_path, report_path = stem.with_suffix(f".{variant}.fitted.yaml"), stem.with_suffix(f".{variant}.fit.json")
        run(fit_command(pilqr, start, csv, params, variant, noise, time_budget, fitted_path, report_path, widths),
            allowed=(0, 1))
        report = json.loads(report_path.read_text())
        game = json.loads(json.dumps(predict_game))
        apply_fit(game, yaml.safe_load(fitted_path.read_text()), fitted_keys, observe_steps * scene.dt)
        game_path = stem.with_suffix(f".{variant}.predict-fitted.yaml")
        game_path.write_text(yaml.safe_dump(game, sort_keys=False))
        games.append((variant, game_path))
        offsets = [abs(v - m) for p in report["parameters"] if p["path"].endswith(".offset")
                   for v, m in zip(p["value"], p["initial"])]
        row["fits"][variant] = {"status": report.get("status"), "solves": report.get("solves"),
                                "time_ms": report.get("time_ms"), "rms": report.get("rms"),
                                "prior_fraction": (report.get("prior") or {}).get("prior_fraction"),
                                "largest_offset_change": max(offsets) if offsets else None}
    for label, game in games:
        result, evaluation = stem.with_suffix(f".{label}.json"), stem.with_suffix(f".{label}.eval.json")
        solved = run([pilqr, "solve", game, "-o", result, "-q"], allowed=(0, 1))
        run([pilqr, "evaluate", "commonroad", xml, result, "-o", evaluation, "-q", "--horizons", f"{predict_s:g}",
             "--t0", t0 + observe_steps])
        evaluated = json.loads(evaluation.read_text())
        row[f"{label}_converged"] = solved.returncode == 0
        row[f"{label}_ade"], row[f"{label}_fde"], _ = ade_fde(evaluated, 0, names, "plan")
        row["cv_ade"], row["cv_fde"], row["compared"] = ade_fde(evaluated, 0, names, "constant_velocity")
    return row


def nonnegative_seconds(text):
    value = float(text)
    if not value >= 0.0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"expected a non-negative number of seconds, got '{text}'")
    return value


def prior_widths(text):
    """'nominal_speed=1,speed_trend=3' -> {'nominal_speed': 1.0, 'speed_trend': 3.0}."""
    widths = {}
    for item in text.split(","):
        key, _, value = item.partition("=")
        try:
            widths[key] = float(value)
        except ValueError:
            widths[key] = float("nan")  # refused below, with the others
        if not key or not widths[key] > 0.0:
            raise argparse.ArgumentTypeError(f"expected KEY=WIDTH with a positive width, got '{item}'")
    return widths


def argument_parser():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenes", nargs="*")
    parser.add_argument("--pilqr", default=str(ROOT / "build" / "pilqr"))
    parser.add_argument("--observe-s", type=float, default=1.0)
    parser.add_argument("--predict-s", type=float, default=2.0)
    parser.add_argument("--t0", type=lambda text: [int(v) for v in text.split(",")], default=[0],
                        help="recording steps where observation windows start, comma-separated (default 0)")
    parser.add_argument("--fit", type=lambda text: text.split(","),
                        default=["nominal_speed", "speed_trend", "offset"],
                        help="the lane term's parameters to fit, comma-separated "
                             "(default nominal_speed,speed_trend,offset)")
    parser.add_argument("--variants", type=lambda text: text.split(","), default=["prior"],
                        help="fits to compare, comma-separated: prior (pilqr fit --prior, the default), plain (no prior)")
    parser.add_argument("--noise", help="pilqr fit --noise (the prior's default: 0.1 m)")
    parser.add_argument("--prior-width", type=prior_widths, default={},
                        help="KEY=W[,KEY=W...]: the prior's width for a fitted lane key (default: pilqr fit's, "
                             "half the value's scale)")
    parser.add_argument("--json", help="write the table as JSON here")
    parser.add_argument("--keep", help="keep the scenarios, observations, fits and results in this folder")
    parser.add_argument("--time-budget", type=nonnegative_seconds, default=DEFAULT_TIME_BUDGET,
                        help="pilqr fit --time-budget of each fit, seconds "
                             f"(default {DEFAULT_TIME_BUDGET:g}; 0: no limit)")
    return parser


def main(argv=None):
    parser = argument_parser()
    args = parser.parse_args(argv)
    for variant in args.variants:
        if variant not in ("prior", "plain"):
            parser.error(f"--variants: unknown fit '{variant}' (prior, plain)")
    scenes = args.scenes or [str(ROOT / "tests" / "data" / "commonroad" / name) for name in RECORDED]
    rows = []
    with tempfile.TemporaryDirectory() as scratch:
        work = pathlib.Path(args.keep or scratch)
        work.mkdir(parents=True, exist_ok=True)
        for xml in scenes:
            for t0 in args.t0:
                rows.append(study(args.pilqr, xml, t0, args.observe_s, args.predict_s, args.fit, args.variants,
                                  args.noise, work, args.time_budget, args.prior_width))
    print(f"observe {args.observe_s:g} s from step t0, predict the next {args.predict_s:g} s; fitted "
          f"{','.join(args.fit)}; ADE / FDE over the prediction in m (mean over the vehicles), ratio = ADE / CV's")
    labels = ["unfitted", *args.variants]
    print(f"{'scene':28} {'t0':>3} {'veh':>3} " + " ".join(f"{label:>20}" for label in labels) + f" {'const. vel.':>13}")
    for r in rows:
        def cell(label):
            a, f = r[f"{label}_ade"], r[f"{label}_fde"]
            if a is None:
                return f"{'n/a':>20}"
            return f"{a:6.3f}/{f:6.3f} ({a / r['cv_ade']:.2f})" if r["cv_ade"] else f"{a:6.3f}/{f:6.3f}       "
        cv = "    n/a      " if r["cv_ade"] is None else f"{r['cv_ade']:6.3f}/{r['cv_fde']:6.3f}"
        print(f"{r['scene']:28} {r['t0']:3d} {r['compared']:3d} " + " ".join(cell(label) for label in labels) + f" {cv}")
    for r in rows:
        for variant, fit in r["fits"].items():
            rms = "n/a (not even the start was solved)" if fit["rms"] is None else f"{fit['rms']:.3f} m"
            change = "n/a" if fit["largest_offset_change"] is None else f"{fit['largest_offset_change']:.2f} m"
            print(f"  {r['scene']} t0 {r['t0']} {variant}: {fit['status']}, {fit['solves']} solves, "
                  f"{fit['time_ms'] / 1000:.1f} s, rms {rms}, largest offset change {change}" +
                  ("" if fit["prior_fraction"] is None else f", prior {100 * fit['prior_fraction']:.1f} % of the objective"))
    hits = budget_hits(rows)
    if hits:
        print(f"{len(hits)} fits hit --time-budget {args.time_budget:g} s (their best point by then is used): " +
              ", ".join(f"{scene} t0 {t0} {variant}" for scene, t0, variant in hits))
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(rows, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
