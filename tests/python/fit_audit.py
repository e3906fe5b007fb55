# SPDX-License-Identifier: BSD-3-Clause
"""An audit of `pilqr fit` on unseen games, through the CLI (issue 29's check).

Each case draws a random game of 2-4 agents (unicycles, bicycles, double
integrators, crossing one another; with or without control bounds) as the
scenario, then a true game that differs from it in a random mix of
parameters: goal positions, goal speeds (a goal entry that is a speed or a
velocity), Q diagonal entries and the coupling weight. The true game's
equilibrium (`pilqr solve TRUE.yaml -o OBS.json`) is observed and fitted from
the unchanged scenario (`pilqr fit SCENARIO.yaml OBS.json --param ... -o
FITTED.yaml`); FITTED.yaml is read back as YAML and its values compared with
the truth:

  complete: OBS.json itself (every state of every agent, no noise): goals and
            goal speeds within 0.05, weights within 5 %;
  noisy:    a CSV agent,step,x,y of every other knot's position with 0.1 m
            Gaussian noise: 0.3 and 20 %.

    PILQR_CLI=build/pilqr /usr/bin/python3 tests/python/fit_audit.py [--cases N] [--seed S] [--noisy] [--keep DIR]

prints one line per case and the success rate; exit 0 when every case met
its targets.
"""
import argparse
import json
import math
import os
import pathlib
import random
import subprocess
import sys
import tempfile

import yaml

ROOT = pathlib.Path(__file__).resolve().parents[2]

# Per dynamics: the goal entries that are a speed (unicycle and bicycle: v; double integrator: vx, vy), the
# tracking weights, the control bounds when bounded.
MODELS = {
    "unicycle": {"speed": [3], "Q": [1.0, 1.0, 0.0, 1.0], "R": [1.0, 1.0], "Qf": [10.0, 10.0, 0.0, 10.0],
                 "bounds": ([-1.0, -2.5], [1.0, 2.5])},
    "bicycle": {"speed": [3], "Q": [1.0, 1.0, 0.0, 1.0], "R": [4.0, 1.0], "Qf": [10.0, 10.0, 0.0, 10.0],
                "bounds": ([-0.5, -2.5], [0.5, 2.5])},
    "double_integrator": {"speed": [2, 3], "Q": [1.0, 1.0, 1.0, 1.0], "R": [1.0, 1.0], "Qf": [10.0, 10.0, 5.0, 5.0],
                          "bounds": ([-2.0, -2.0], [2.0, 2.0])},
}


def cli():
    return os.environ.get("PILQR_CLI", str(ROOT / "build" / "pilqr"))


def flow(values):
    return "[" + ", ".join(repr(float(v)) for v in values) + "]"


class Case:
    """A random scenario, its true game and the parameters that differ."""

    def __init__(self, seed):
        rng = random.Random(seed)
        self.seed = seed
        n = rng.randint(2, 4)
        self.bounded = rng.random() < 0.5
        radius = rng.uniform(6.0, 9.0)
        first = rng.uniform(0.0, 2 * math.pi)
        self.agents = []
        for i in range(n):
            kind = rng.choice(sorted(MODELS))
            angle = first + 2 * math.pi * i / n + rng.uniform(-0.3, 0.3)
            speed = rng.uniform(1.0, 2.0)
            x, y = radius * math.cos(angle), radius * math.sin(angle)
            heading = angle + math.pi + rng.uniform(-0.15, 0.15)  # through the middle
            gx, gy = -x * rng.uniform(0.7, 1.0), -y * rng.uniform(0.7, 1.0)
            if kind == "double_integrator":
                x0 = [x, y, speed * math.cos(heading), speed * math.sin(heading)]
                goal = [gx, gy, 0.0, 0.0]
            else:
                x0 = [x, y, heading, speed]
                goal = [gx, gy, heading, 0.0]
            self.agents.append({"name": f"a{i}", "kind": kind, "x0": x0, "goal": goal, "Q": list(MODELS[kind]["Q"])})
        self.d_prox = rng.uniform(1.5, 2.5)
        self.weight = rng.choice([50.0, 100.0, 150.0])
        # The parameters to fit and their true values: every agent's goal position, or some; a goal speed, a Q
        # entry; the coupling weight more often than not. At least one of each kind over the audit's cases.
        self.params = []  # (path, entries, agent index or None, field, kind of tolerance)
        self.truth = []   # true value per fitted entry, in the order of the paths' entries
        self.true_agents = [dict(a, goal=list(a["goal"]), Q=list(a["Q"])) for a in self.agents]
        self.true_weight = self.weight
        for i, a in enumerate(self.true_agents):
            model = MODELS[a["kind"]]
            entries = []
            if rng.random() < 0.8:
                entries += [0, 1]
            if rng.random() < 0.5:
                entries.append(rng.choice(model["speed"]))
            if entries:
                for e in entries:
                    if e in (0, 1):
                        a["goal"][e] += rng.uniform(-1.0, 1.0)
                    else:
                        a["goal"][e] = rng.uniform(0.0, 1.0) * (1.0 if a["kind"] != "double_integrator"
                                                               else rng.choice([-1.0, 1.0]))
                self.params.append((f"agents[{a['name']}].goal[{','.join(map(str, entries))}]", entries, i, "goal"))
            if rng.random() < 0.3:
                e = rng.choice([j for j, q in enumerate(a["Q"]) if q > 0.0])
                a["Q"][e] *= rng.uniform(0.6, 1.5)
                self.params.append((f"agents[{a['name']}].Q[{e}]", [e], i, "Q"))
        if rng.random() < 0.7 or not self.params:
            self.true_weight = rng.uniform(0.6, 1.6) * self.weight
            self.params.append(("couplings[0].weight", [0], None, "weight"))

    def yaml(self, agents, weight):
        lines = [f"name: audit{self.seed}", "dt: 0.1", "horizon: 40", "integrator: rk4", "agents:"]
        for a in agents:
            model = MODELS[a["kind"]]
            lines += [f"  - name: {a['name']}", f"    dynamics: {a['kind']}", f"    x0: {flow(a['x0'])}",
                      f"    goal: {flow(a['goal'])}", f"    Q: {flow(a['Q'])}", f"    R: {flow(model['R'])}",
                      f"    Qf: {flow(model['Qf'])}"]
            if self.bounded:
                lines += [f"    u_min: {flow(model['bounds'][0])}", f"    u_max: {flow(model['bounds'][1])}"]
        lines += ["couplings:", "  - type: proximity", "    agents: all", f"    d_prox: {self.d_prox!r}",
                  f"    weight: {weight!r}"]
        return "\n".join(lines) + "\n"

    def value(self, agents, weight, param):
        path, entries, i, field = param
        if field == "weight":
            return [weight]
        return [agents[i][field][e] for e in entries]

    def fitted_value(self, fitted, param):
        path, entries, i, field = param
        if field == "weight":
            return [float(fitted["couplings"][0]["weight"])]
        return [float(fitted["agents"][i][field][e]) for e in entries]


def run(*args):
    return subprocess.run([cli(), *map(str, args)], capture_output=True, text=True)


def noisy_csv(obs_json, out, seed, noise=0.1, every=2):
    rng = random.Random(seed)
    rows = ["agent,step,x,y"]
    for a in json.loads(pathlib.Path(obs_json).read_text())["agents"]:
        for k, s in enumerate(a["states"]):
            if k % every == 0:
                rows.append(f"{a['name']},{k},{s[0] + rng.gauss(0.0, noise)!r},{s[1] + rng.gauss(0.0, noise)!r}")
    pathlib.Path(out).write_text("\n".join(rows) + "\n")


def audit_case(seed, noisy, folder, prior=False):
    """Runs one case; returns (met, detail) with detail a dict of what was compared."""
    case = Case(seed)
    folder = pathlib.Path(folder)
    scenario, truth = folder / f"case{seed}.yaml", folder / f"case{seed}.true.yaml"
    obs, fitted = folder / f"case{seed}.obs.json", folder / f"case{seed}.fitted.yaml"
    scenario.write_text(case.yaml(case.agents, case.weight))
    truth.write_text(case.yaml(case.true_agents, case.true_weight))
    solved = run("solve", truth, "-o", obs, "-q")
    if solved.returncode != 0:
        return None, {"skipped": f"the true game does not converge (exit {solved.returncode})"}
    # A kinematic bicycle's motion is pi-periodic in its steering angle: an equilibrium that steers past
    # +-90 degrees (found without steering bounds) is one that states cannot tell from its twin at delta -+ pi,
    # and no physical car: not a case.
    result = json.loads(obs.read_text())
    for a, spec in zip(result["agents"], case.true_agents):
        if spec["kind"] == "bicycle" and max(abs(u[0]) for u in a["controls"]) >= math.pi / 2:
            return None, {"skipped": f"the true equilibrium steers {spec['name']} past 90 degrees"}
    observed = obs
    if noisy:
        observed = folder / f"case{seed}.obs.csv"
        noisy_csv(obs, observed, seed)
    flags = [a for p in case.params for a in ("--param", p[0])]
    if prior:
        flags += ["--prior", "--noise", "0.1"]
    report = folder / f"case{seed}.fit.json"
    fit = run("fit", scenario, observed, *flags, "-o", fitted, "--report", report)
    detail = {"agents": [a["kind"] for a in case.agents], "bounded": case.bounded, "exit": fit.returncode,
              "params": [p[0] for p in case.params], "errors": []}
    if fit.returncode not in (0, 1):
        detail["stderr"] = fit.stderr.strip()
        return False, detail
    values = yaml.safe_load(fitted.read_text())
    deviations = [d for p in json.loads(report.read_text())["parameters"] for d in p["std"]]
    position_target, weight_target = (0.3, 0.2) if noisy else (0.05, 0.05)
    met = fit.returncode == 0
    detail["within_3_sd"] = True  # every miss within three of the reported standard deviations
    entry = 0
    for p in case.params:
        got, want = case.fitted_value(values, p), case.value(case.true_agents, case.true_weight, p)
        for e, g, w in zip(p[1], got, want):
            relative = p[3] != "goal"
            error = abs(g - w) / abs(w) if relative else abs(g - w)
            ok = error <= (weight_target if relative else position_target)
            sd = deviations[entry] if deviations[entry] is not None else math.inf
            entry += 1
            detail["within_3_sd"] = detail["within_3_sd"] and (ok or abs(g - w) <= 3.0 * sd)
            met = met and ok
            detail["errors"].append((f"{p[0]}[{e}]" if len(p[1]) > 1 else p[0], g, w, error, ok, sd))
    return met, detail


def classify(detail, noisy):
    """Why a case missed its targets: "undetermined" when every entry that missed has a reported standard
    deviation wider than its target (the fit says it cannot tell; honest), "wrong" when some entry missed by
    more than 3 reported standard deviations (a confident wrong answer), else "within_3_sd" (the fit claimed
    the target's precision for some entry and missed it, but by no more than its uncertainty)."""
    position_target, weight_target = (0.3, 0.2) if noisy else (0.05, 0.05)
    kind = "undetermined"
    for name, got, want, error, ok, sd in detail["errors"]:
        if ok:
            continue
        relative = ".goal" not in name  # weights are compared relatively, goals absolutely
        target = weight_target * abs(want) if relative else position_target
        if abs(got - want) > 3.0 * sd:
            return "wrong"
        if sd <= target:
            kind = "within_3_sd"
    return kind


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--cases", type=int, default=20)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--noisy", action="store_true", help="0.1 m noise on every other knot's positions")
    parser.add_argument("--prior", action="store_true", help="fit with --prior (noise 0.1)")
    parser.add_argument("--keep", help="write the cases' files into this folder (default: a temporary one)")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        folder = pathlib.Path(args.keep or tmp)
        folder.mkdir(parents=True, exist_ok=True)
        met = total = honest = 0
        misses = {"undetermined": 0, "within_3_sd": 0, "wrong": 0}
        for seed in range(args.seed, args.seed + args.cases):
            ok, detail = audit_case(seed, args.noisy, folder, args.prior)
            if ok is None:
                print(f"case {seed}: skipped, {detail['skipped']}")
                continue
            total += 1
            met += ok
            honest += ok or detail.get("within_3_sd", False)
            worst = max(detail["errors"], key=lambda e: e[3] / (0.2 if e[0].find("goal") < 0 else 0.3),
                        default=None)
            print(f"case {seed}: {'met' if ok else 'MISSED'} exit {detail['exit']} {'+'.join(detail['agents'])}"
                  f"{' bounded' if detail['bounded'] else ''}; {len(detail['errors'])} entries"
                  + ("" if ok or worst is None else f"; worst {worst[0]} {worst[1]:.4g} (truth {worst[2]:.4g})")
                  + (f"; {detail['stderr']}" if "stderr" in detail else ""))
            if not ok:
                if "stderr" not in detail:
                    misses[classify(detail, args.noisy)] += 1
                for e in detail["errors"]:
                    if not e[4]:
                        print(f"    {e[0]}: {e[1]:.6g} +- {e[5]:.2g}, truth {e[2]:.6g}, error {e[3]:.3g}")
        print(f"{'noisy' if args.noisy else 'complete'}{' with the prior' if args.prior else ''}: {met}/{total} cases "
              f"met the targets; {honest}/{total} met them or missed by at most 3 reported standard deviations")
        if met < total:
            print(f"misses: {misses['undetermined']} undetermined (every entry that missed has a reported standard "
                  f"deviation wider than its target), {misses['within_3_sd']} within 3 standard deviations of an "
                  f"entry reported as determined, {misses['wrong']} wrong (off by more than 3)")
        return 0 if met == total else 1


if __name__ == "__main__":
    sys.exit(main())
