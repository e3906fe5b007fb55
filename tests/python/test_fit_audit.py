# SPDX-License-Identifier: BSD-3-Clause
"""`pilqr fit` on random unseen games through the CLI (tests/python/fit_audit.py, issue 29's check): from
complete observations every case recovers its true goals, goal speeds, Q entries and coupling weight within
0.05 and 5 %; from noisy positions at half the knots the misses stay within the reported uncertainty."""
import pathlib

import fit_audit
from pilqr_support import cli_path

SEEDS = range(1, 13)


def test_complete_observations_recover_the_truth(tmp_path, monkeypatch):
    monkeypatch.setenv("PILQR_CLI", cli_path())
    ran = 0
    for seed in SEEDS:
        ok, detail = fit_audit.audit_case(seed, False, pathlib.Path(tmp_path))
        if ok is None:
            continue
        ran += 1
        assert ok, (seed, detail)
    assert ran >= 10  # the cases drawn are not all skipped


def test_noisy_misses_are_within_the_reported_uncertainty(tmp_path, monkeypatch):
    monkeypatch.setenv("PILQR_CLI", cli_path())
    honest, ran = 0, 0
    for seed in SEEDS:
        ok, detail = fit_audit.audit_case(seed, True, pathlib.Path(tmp_path))
        if ok is None:
            continue
        ran += 1
        assert detail["exit"] in (0, 1), (seed, detail)
        honest += ok or detail["within_3_sd"]
    assert ran >= 10
    assert honest >= ran - 1, f"{ran - honest} of {ran} noisy fits missed by more than 3 standard deviations"


def test_the_audit_runs_as_a_script(capsys, monkeypatch):
    monkeypatch.setenv("PILQR_CLI", cli_path())
    assert fit_audit.main(["--cases", "3", "--seed", "2"]) == 0
    assert "complete: 3/3 cases met the targets" in capsys.readouterr().out
