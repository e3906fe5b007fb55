# SPDX-License-Identifier: BSD-3-Clause
"""scripts/equilibria_audit.py, the outside audit of `pilqr solve --equilibria` (docs/equilibria.md): it passes on
its game 10, which it failed before the obstacle-side starts, and each of its checks fails on a result doctored to
break it (an entry listed twice, an entry that is no equilibrium, a top level above what restarts reach)."""
import json
import os
import pathlib
import stat
import subprocess
import sys

from pilqr_support import ROOT, cli_path

AUDIT = ROOT / "scripts" / "equilibria_audit.py"


def audit(*args, pilqr=None):
    return subprocess.run([sys.executable, str(AUDIT), "--pilqr", pilqr or cli_path(), *map(str, args)],
                          capture_output=True, text=True)


def test_game_10_of_the_first_audit_passes_now():
    # Restarts reached P 470.52 below the top level's 472.01 there: one agent round the obstacle's other side.
    proc = audit("--only", 10, "--restarts", 30)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "game 10: 3 agents" in proc.stdout
    assert "0 games with a failure" in proc.stdout


DOCTOR = """#!{python}
# pilqr, with the result of `solve --equilibria` doctored: entry 0 listed twice, entry 1's controls of its first
# agent scaled (states rolled out by pilqr itself would differ: verify fails, and a best response gains), and the top
# level's potential raised above what restarts reach.
import json, subprocess, sys
args = sys.argv[1:]
proc = subprocess.run([{cli!r}] + args)
if args[0] == "solve" and "--equilibria" in args:
    out = args[args.index("-o") + 1]
    doc = json.load(open(out))
    entries = doc["equilibria"]
    entries.insert(1, json.loads(json.dumps(entries[0])))
    agent = entries[2]["agents"][0]
    agent["controls"] = [[1.3 * v + 0.2 for v in u] for u in agent["controls"]]
    doc["potential"] = 2.0 * abs(doc["potential"]) + 1.0
    json.dump(doc, open(out, "w"))
sys.exit(proc.returncode)
"""


def test_each_check_fails_on_a_doctored_result(tmp_path):
    fake = tmp_path / "pilqr"
    fake.write_text(DOCTOR.format(python=sys.executable, cli=os.path.abspath(cli_path())))
    fake.chmod(fake.stat().st_mode | stat.S_IXUSR)
    proc = audit("--only", 5, "--restarts", 4, pilqr=str(fake))
    assert proc.returncode == 1, proc.stdout + proc.stderr
    out = proc.stdout
    assert "entries 0 and 1: one equilibrium listed twice" in out, out
    assert "entry 2: pilqr verify exit" in out, out
    assert "entry 2: a0's best response gains" in out, out
    assert "restarts reach P" in out, out
    # The undoctored entries pass.
    assert "entry 3:" not in out and "entry 0:" not in out, out
