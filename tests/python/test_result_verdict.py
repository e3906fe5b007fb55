# SPDX-License-Identifier: BSD-3-Clause
"""A solve's certificate verdict is part of how its Result reads: summary()
prints the CLI's `verify:` line, repr() names it, and bool(result.nash) is the
verdict (as bool() of pilqr.verify's Certificate), so a failing certificate
never reads as a certified answer. The failing case is a solve stopped after
two iterations: far from any equilibrium, whatever the solver's stopping rules."""

import pilqr_support as s  # noqa: F401  (puts the built package on the path)
import pilqr

SCENARIO = s.scenario("intersection3")


def test_a_stopped_solve_reads_as_not_a_nash_equilibrium():
    game = pilqr.load_scenario(SCENARIO)
    r = pilqr.solve(game, verify=True, max_iterations=2)
    assert r.nash is not None and r.nash.holds is False
    assert r.nash.max_gap is not None and r.nash.max_gap > 1e-3  # two iterations: far from the equilibrium
    assert not r.nash
    assert r.nash.verdict.startswith("not ")
    assert f"verify: {r.nash.verdict}" in r.summary().splitlines()[-1]
    assert f"verify: {r.nash.verdict}" in repr(r)
    # The same truth value as pilqr.verify's Certificate of the same controls.
    assert bool(pilqr.verify(game, r)) is bool(r.nash) is False


def test_a_converged_solve_reads_as_certified():
    game = pilqr.load_scenario(SCENARIO)
    r = pilqr.solve(game, verify=True)
    assert r.status == "converged"
    assert r.nash and r.nash.holds is True
    assert bool(pilqr.verify(game, r)) is True
    assert r.summary().splitlines()[-1] == f"verify: {r.nash.verdict} (pilqr verify for the table)"
    assert "Nash equilibrium" in repr(r) and "not a Nash" not in repr(r)


def test_without_verify_nothing_is_claimed():
    r = pilqr.solve(pilqr.load_scenario(SCENARIO))
    assert r.nash is None
    assert "verify:" not in r.summary() and "verify:" not in repr(r)


def test_the_verdict_line_is_the_clis_and_survives_the_result_file(tmp_path):
    out = tmp_path / "stopped.json"
    p = s.run_cli("solve", SCENARIO, "-o", out, "--verify", "--max-iterations", "2")
    assert p.returncode == 1, p.stderr
    cli_line = [line for line in (p.stdout + p.stderr).splitlines() if line.startswith("verify: ")]
    assert len(cli_line) == 1, p.stdout + p.stderr
    read = pilqr.load_result(out)
    assert not read.nash and read.nash.holds is False
    assert read.summary().splitlines()[-1] == cli_line[0]
    solved = pilqr.solve(pilqr.load_scenario(SCENARIO), verify=True, max_iterations=2)
    assert solved.summary().splitlines()[-1] == cli_line[0]
