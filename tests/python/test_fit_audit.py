# SPDX-License-Identifier: BSD-3-Clause
"""`pilqr fit` on random unseen games through the CLI (tests/python/fit_audit.py, issue 29's check): from
complete observations every case recovers its true goals, goal speeds, Q entries and coupling weight within
0.05 and 5 %; from noisy positions at half the knots the misses stay within the reported uncertainty."""
import json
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


def test_noisy_bounded_game_is_not_fitted_to_a_wrong_minimum(tmp_path, monkeypatch):
    """Case 27: four agents with control bounds, observed by noisy positions. The reconstruction that the
    inverse-KKT start reads its conditions off ignored the bounds and was clamped afterwards (1 m off the
    observations); the fit then started from the scenario's values, on the other passing order, and ended with
    the coupling weight at 0.9 (truth 207) and a residual five times the noise, reported as converged."""
    monkeypatch.setenv("PILQR_CLI", cli_path())
    ok, detail = fit_audit.audit_case(27, True, pathlib.Path(tmp_path))
    assert ok, detail
    report = json.loads((pathlib.Path(tmp_path) / "case27.fit.json").read_text())
    assert report["start"] == "inverse_kkt_reconstructed"
    assert report["rms"] < 0.12  # the observations' noise is 0.1 m


def test_local_minimum_of_both_starts_is_left_for_the_observed_branch(tmp_path, monkeypatch):
    """Case 33 with the prior: from the inverse-KKT and from the scenario's values the refinement ends at an rms
    of 0.3 (the reconstruction through the observations: 0.09), with the coupling weight at 10 (truth 69) and a
    deviation of 0.65. The third start, the scenario's values on the observed branch, ends at the noise."""
    monkeypatch.setenv("PILQR_CLI", cli_path())
    ok, detail = fit_audit.audit_case(33, True, pathlib.Path(tmp_path), prior=True)
    assert ok, detail
    report = json.loads((pathlib.Path(tmp_path) / "case33.fit.json").read_text())
    assert report["starts"] == 3 and report["start"] == "observed_branch"
    assert not report["far_from_observations"]
    assert report["rms"] < 1.2 * report["inverse_kkt"]["reconstruction_rms"]


def test_the_audit_runs_as_a_script(capsys, monkeypatch):
    monkeypatch.setenv("PILQR_CLI", cli_path())
    assert fit_audit.main(["--cases", "3", "--seed", "2"]) == 0
    assert "complete: 3/3 cases met the targets" in capsys.readouterr().out
