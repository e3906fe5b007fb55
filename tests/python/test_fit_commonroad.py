# SPDX-License-Identifier: BSD-3-Clause
"""scripts/fit_commonroad.py's game editing: the recorded vehicles only, the
fitted lane values copied by agent name; each fit bounded by --time-budget and
the fits that hit it reported (the study itself is a benchmark:
docs/inverse.md, "Real data")."""
import importlib.util
import json
import pathlib

import pytest

from pilqr_support import cli_path

ROOT = pathlib.Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("fit_commonroad", ROOT / "scripts" / "fit_commonroad.py")
fit_commonroad = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(fit_commonroad)


def lane(**values):
    return {"type": "lane", "nominal_speed": 10.0, "offset": 0.0, **values}


def scene():
    return {
        "agents": [
            {"name": "ego", "costs": [lane()]},
            {"name": "car_363", "costs": [{"type": "road"}, lane()]},
            {"name": "truck_30", "costs": [lane()]},
        ],
        "couplings": [{"type": "footprint_proximity", "agents": ["ego", "car_363"]},
                      {"type": "footprint_proximity", "agents": ["car_363", "truck_30"]}],
        "constraints": [{"type": "road", "agents": ["ego"]}],
    }


def test_recorded_only_drops_the_ego_and_every_entry_naming_it():
    game = fit_commonroad.recorded_only(scene())
    assert [a["name"] for a in game["agents"]] == ["car_363", "truck_30"]
    assert game["couplings"] == [{"type": "footprint_proximity", "agents": ["car_363", "truck_30"]}]
    assert "constraints" not in game  # its only entry was the ego's


def test_apply_fit_copies_the_named_values_into_each_agents_own_lane_term():
    game = fit_commonroad.recorded_only(scene())
    fitted = {"agents": [{"name": "car_363", "costs": [lane(nominal_speed=8.5, offset=-0.4)]},
                         {"name": "truck_30", "costs": [lane(nominal_speed=3.0, offset=0.2)]}]}
    fit_commonroad.apply_fit(game, fitted, {"car_363": ["nominal_speed", "offset"]})
    assert game["agents"][0]["costs"][1] == lane(nominal_speed=8.5, offset=-0.4)  # its lane term is its second
    assert game["agents"][1]["costs"][0] == lane()  # not among the fitted names: unchanged
    # Only the keys fitted for an agent are copied.
    fit_commonroad.apply_fit(game, fitted, {"truck_30": ["nominal_speed"]})
    assert game["agents"][1]["costs"][0] == lane(nominal_speed=3.0)


def test_a_fitted_speed_trend_moves_the_nominal_speed_on_to_the_later_games_start():
    game = fit_commonroad.recorded_only(scene())
    fitted = {"agents": [{"name": "car_363", "costs": [lane(nominal_speed=8.5, speed_trend=-3.0)]},
                         {"name": "truck_30", "costs": [lane(nominal_speed=1.0, speed_trend=-2.0)]}]}
    keys = ["nominal_speed", "speed_trend"]
    fit_commonroad.apply_fit(game, fitted, {"car_363": keys, "truck_30": keys}, later_s=1.0)
    assert game["agents"][0]["costs"][1] == lane(nominal_speed=5.5, speed_trend=-3.0)
    assert game["agents"][1]["costs"][0] == lane(nominal_speed=0.0, speed_trend=-2.0)  # stopped, not reversing
    # Without a fitted trend the nominal speed is the fitted one, however much later the game starts.
    game = fit_commonroad.recorded_only(scene())
    fit_commonroad.apply_fit(game, fitted, {"car_363": ["nominal_speed"]}, later_s=1.0)
    assert game["agents"][0]["costs"][1] == lane(nominal_speed=8.5)


def test_an_offset_no_lateral_weight_pulls_to_is_not_fitted():
    assert fit_commonroad.identifiable({"type": "lane", "weight_lateral": 1.0}, ["nominal_speed", "offset"]) == [
        "nominal_speed", "offset"]
    assert fit_commonroad.identifiable({"type": "lane", "weight_lateral": 0.0}, ["nominal_speed", "offset"]) == [
        "nominal_speed"]


def test_prior_widths_are_given_per_lane_key_and_reach_only_the_prior_fit():
    args = fit_commonroad.argument_parser().parse_args(["--prior-width", "speed_trend=2,offset=0.3"])
    assert args.prior_width == {"speed_trend": 2.0, "offset": 0.3}
    for bad in ("speed_trend", "speed_trend=0", "=2", "offset=wide"):
        with pytest.raises(SystemExit):
            fit_commonroad.argument_parser().parse_args(["--prior-width", bad])
    params = ["--param", "agents[car_1].costs[0].speed_trend", "--param", "agents[car_1].costs[0].nominal_speed"]
    cmd = fit_commonroad.fit_command("pilqr", "s.yaml", "o.csv", params, "prior", None, 30.0, "f.yaml", "r.json",
                                     args.prior_width)
    assert cmd[cmd.index("--prior-width") + 1] == "agents[car_1].costs[0].speed_trend=2"
    assert cmd.count("--prior-width") == 1  # no width given for nominal_speed: pilqr fit's default
    plain = fit_commonroad.fit_command("pilqr", "s.yaml", "o.csv", params, "plain", None, 30.0, "f.yaml", "r.json",
                                       args.prior_width)
    assert "--prior-width" not in plain and "--prior" not in plain


def test_each_fit_runs_with_the_time_budget():
    assert fit_commonroad.argument_parser().parse_args([]).time_budget == fit_commonroad.DEFAULT_TIME_BUDGET
    assert fit_commonroad.argument_parser().parse_args(["--time-budget", "0"]).time_budget == 0.0  # no limit
    with pytest.raises(SystemExit):
        fit_commonroad.argument_parser().parse_args(["--time-budget", "-1"])
    cmd = fit_commonroad.fit_command("pilqr", "s.yaml", "o.csv", ["--param", "p"], "prior", None, 30.0,
                                     "f.yaml", "r.json")
    assert cmd[cmd.index("--time-budget") + 1] == "30" and "--prior" in cmd


def test_a_fit_that_hits_the_budget_is_reported(tmp_path, capsys):
    # 1 ms: the fit stops at its start (status time_budget), the study goes on with the values it had.
    scene_xml = ROOT / "tests" / "data" / "commonroad" / "FRA_Anglet-1_1_T-1.xml"
    out = tmp_path / "rows.json"
    argv = ["--pilqr", cli_path(), "--time-budget", "0.001", "--json", str(out), str(scene_xml)]
    assert fit_commonroad.main(argv) == 0
    rows = json.loads(out.read_text())
    assert rows[0]["fits"]["prior"]["status"] == "time_budget"
    assert fit_commonroad.budget_hits(rows) == [("FRA_Anglet-1_1_T-1.xml", 0, "prior")]
    assert "1 fits hit --time-budget 0.001 s" in capsys.readouterr().out
