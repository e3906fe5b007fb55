# SPDX-License-Identifier: BSD-3-Clause
"""docs/benchmarks.md's tables are what scripts/bench_report.py makes from the committed run
(docs/benchmarks/report.json), so no hand edit survives; the generator catches edits, unknown and unclosed
blocks; and a quick run of scripts/bench-report.sh writes every section, consistent with itself (the CommonRoad
rows with horizons that stop where the recording does)."""
import json
import pathlib
import shutil
import subprocess
import sys

import pytest

from pilqr_support import ROOT, cli_path

sys.path.insert(0, str(ROOT / "scripts"))
import bench_report  # noqa: E402

DOC = ROOT / "docs" / "benchmarks.md"
REPORT = ROOT / "docs" / "benchmarks" / "report.json"


def committed():
    return json.loads(REPORT.read_text())


def test_doc_tables_equal_what_the_committed_report_gives():
    text = DOC.read_text()
    assert bench_report.render(committed(), text) == text, (
        "docs/benchmarks.md's tables differ from docs/benchmarks/report.json: regenerate them with "
        "scripts/bench-report.sh render docs/benchmarks/report.json docs/benchmarks.md")
    # Every table the generator knows is in the doc, each once.
    names = [b.group("name") for b in bench_report.BLOCK.finditer(text)]
    assert sorted(names) == sorted(bench_report.TABLES)


def test_the_committed_report_is_one_full_run():
    r = committed()
    h = r["header"]
    assert h["mode"] == "full"
    assert h["cpu_level"] in ("portable", "x86-64-v3")
    assert len(h["load_average_start"]) == 3 and len(h["load_average_end"]) == 3
    assert h["commit"] != "unknown"
    # The instances of one run: the same count on both sides of every matched row.
    for key in ("montecarlo_open_loop", "montecarlo_feedback", "montecarlo_asymmetric"):
        s = r[key]["summary"]
        for m in s["matched"] + s.get("matched_warm", []):
            assert m["both_reached"] <= min(m["potential_ilqr"]["reached"], m["ilqgames"]["reached"])
    x = r["instructions"]
    assert x["per_solve"] == (x["total"] - x["without_solves"]) / x["instances"]
    assert x["same_solves_as_monte_carlo"]
    # Every shipped CommonRoad scene and the tiled one, at both start steps, in both modes.
    rows = r["commonroad"]["rows"]
    shipped = sorted(p.stem for p in (ROOT / "tests" / "data" / "commonroad").glob("*.xml"))
    assert sorted({row["scene"] for row in rows}) == sorted(shipped + ["USA_US101-3_3_T-1_tiled"])
    assert len(rows) == len({(row["scene"], row["t0"], row["others"]) for row in rows}) == (len(shipped) + 1) * 4
    check_commonroad_rows(rows)
    targets = {row["scene"]: row["target_ms"] for row in rows if row["target_ms"] is not None}
    assert targets == {"USA_US101-3_3_T-1": 20.0, "USA_US101-3_3_T-1_tiled": 50.0, "FRA_Anglet-1_1_T-1": 20.0}


def check_commonroad_rows(rows):
    """What holds for every CommonRoad row whatever the figures: the horizon within 3 s and the recording, one
    knot per step of it for every planned vehicle, the ratio the ADEs', the ego alone with the others recorded."""
    for row in rows:
        where = f"{row['scene']} t0 {row['t0']} {row['others']}"
        steps = round(row["horizon_s"] / 0.1)  # the shipped scenes' dt
        assert steps == min(30, row["recording_ends_step"] - row["t0"]), where
        assert row["knots"] == row["planned"] * (steps + 1), where
        assert 0 <= row["off_road"] <= row["knots"] and row["new_overlaps"] >= 0 and not row["errors"], where
        assert row["instructions"] > 0 and row["solve_ms_fastest"] <= row["solve_ms_median"], where
        if row["others"] == "recorded":
            assert row["planned"] == 1 and row["compared"] == 0 and row["ratio"] is None, where
        else:
            # Every road user is planned; all but the ego have a recording to be compared with.
            assert row["planned"] == row["vehicles"] and row["compared"] == row["vehicles"] - 1, where
            assert row["ratio"] == pytest.approx(row["ade_plan"] / row["ade_cv"], rel=1e-12), where


def test_the_horizon_stops_where_the_recording_does():
    import commonroad_audit
    scene = commonroad_audit.Scene(ROOT / "tests" / "data" / "commonroad" / "USA_US101-3_3_T-1.xml")
    assert scene.last_step() == 31  # 3.1 s of NGSIM recording (tests/data/commonroad/README.md)
    assert scene.horizon_within(0, 3.0) == 3.0
    assert scene.horizon_within(10, 3.0) == pytest.approx(2.1)
    assert scene.horizon_within(10, 1.0) == pytest.approx(1.0)
    with pytest.raises(ValueError, match="ends at step 31"):
        scene.horizon_within(31, 3.0)


def test_a_hand_edit_of_a_table_is_caught_and_text_outside_is_kept():
    text = DOC.read_text()
    block = next(bench_report.BLOCK.finditer(text))
    body = block.group("body")
    edited_body = body.replace("|", "| 1", 1) if "|" in body else body + "| x |\n"
    edited = text[:block.start("body")] + edited_body + text[block.end("body"):]
    assert edited != text
    assert bench_report.render(committed(), edited) == text
    outside = text.replace("## Method", "## Method (edited)", 1)
    assert bench_report.render(committed(), outside) == outside


def test_check_mode_exits_1_on_an_edit_and_leaves_the_file(tmp_path):
    doc = tmp_path / "benchmarks.md"
    doc.write_text(DOC.read_text().replace("| date |", "| date (edited) |", 1))
    before = doc.read_text()
    p = subprocess.run([str(ROOT / "scripts" / "bench-report.sh"), "render", str(REPORT), str(doc), "--check"],
                       capture_output=True, text=True)
    assert p.returncode == 1 and "differ" in p.stderr
    assert doc.read_text() == before


@pytest.mark.parametrize("text, message", [
    ("<!-- report:table nonsense -->\n<!-- /report -->\n", "unknown report table 'nonsense'"),
    ("<!-- report:table header -->\n| a |\n", "1 report blocks opened, 0 closed"),
])
def test_bad_blocks_are_errors(text, message):
    with pytest.raises(ValueError, match=message):
        bench_report.render(committed(), text)


def test_a_report_of_another_format_is_refused():
    with pytest.raises(ValueError, match="format"):
        bench_report.render(dict(committed(), format=99), "")


def test_number_formatting():
    assert [bench_report.sig(x) for x in (0.81234, 12.345, 245.6, 1250.4, 0.0)] == ["0.812", "12.3", "246", "1250",
                                                                                   "0"]
    assert bench_report.sig(None) == "–" and bench_report.sig(float("nan")) == "–"
    assert bench_report.gap_text(1e-3) == "1e-3" and bench_report.gap_text(1e-6) == "1e-6"


def test_quick_run_writes_every_section_and_its_tables(tmp_path):
    if shutil.which("valgrind") is None:
        pytest.fail("valgrind is missing (scripts/install-deps.sh installs it)")
    build = pathlib.Path(cli_path()).parent
    doc = tmp_path / "benchmarks.md"
    shutil.copy(DOC, doc)
    out = tmp_path / "report.json"
    p = subprocess.run([str(ROOT / "scripts" / "bench-report.sh"), "--quick", "--build", str(build), "-o", str(out),
                        "--doc", str(doc)], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    r = json.loads(out.read_text())
    assert r["header"]["mode"] == "quick"
    for key in ("montecarlo_open_loop", "montecarlo_feedback", "montecarlo_asymmetric", "scaling", "scaling_field",
                "scaling_field_one_thread", "mpc", "instructions", "commonroad"):
        assert key in r, key
    ol = r["montecarlo_open_loop"]["summary"]
    n = ol["instances"]
    # The warm-started baseline starts at Potential iLQR's answer and counts its time.
    for cold, warm in zip(ol["matched"], ol["matched_warm"]):
        assert warm["ilqgames"]["reached"] >= cold["ilqgames"]["reached"]
        if warm["both_reached"]:
            assert warm["ratio_median"] >= 1.0
    assert ol["ilqgames_warm"]["successes"] <= n
    assert all(c["replans"] > 1 and c["warm_median_ms"] > 0 for c in r["mpc"])
    x = r["instructions"]
    assert x["total"] > x["without_solves"] > 0 and x["per_solve"] > 0
    # The counted solves are the Monte Carlo run's (the re-used solver changes nothing).
    assert x["same_solves_as_monte_carlo"]
    # The cut-down CommonRoad section: US-101 at t0 0 (3 s) and 10 (2.1 s: its recording ends at step 31).
    cr = r["commonroad"]["rows"]
    assert [(row["scene"], row["t0"], row["others"]) for row in cr] == [
        ("USA_US101-3_3_T-1", t0, others) for t0 in (0, 10) for others in ("interactive", "recorded")]
    check_commonroad_rows(cr)
    assert [row["horizon_s"] for row in cr] == [3.0, 3.0, 2.1, 2.1]
    assert all(row["status"] == "converged" and row["vehicles"] == 13 for row in cr)
    assert [row["target_ms"] for row in cr] == [20.0, None, None, None]
    # The doc copy was regenerated from this run, and checks clean against it.
    assert bench_report.render(r, doc.read_text()) == doc.read_text()
    assert f"`{r['header']['commit']}`" in doc.read_text()
