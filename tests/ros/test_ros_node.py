# SPDX-License-Identifier: BSD-3-Clause
"""pilqr_ros against a real ROS master on loopback: the node (build/pilqr_ros)
closes the loop with an independent kinematic plant (plant_sim.py) on the
shipped intersection and quadcopter swap; rate, latency, a goal change and a
stopped odometry. Every process it starts is stopped by it, in bounded time."""
import json
import math
import os
import pathlib
import subprocess
import tempfile
import time

import pytest
import yaml

from ros_harness import NODE, ROOT, Master, free_port, ros_environment, start_plant, stop

RATE = 20.0

pytestmark = pytest.mark.skipif(not NODE.exists(), reason=f"{NODE} not built (needs Debian's ROS 1)")


@pytest.fixture(scope="module")
def ros_env():
    port = free_port()
    env, home = ros_environment(port)
    master = Master(port, env).start()
    try:
        yield env, home
    finally:
        master.stop()


def run(ros_env, name, sim_args, duration, namespace=None, stop_node_after=None, node_args=(), driver=None):
    """Node and plant for `duration` s of plant time; the plant's record. With
    a namespace, the node is started the ROS way (__ns:=, _scenario:=, _rate:=).
    `node_args` go to the node; `driver`, a further command line, runs beside
    them (another node commanding the agents this one only observes)."""
    env, home = ros_env
    scenario = ROOT / "scenarios" / f"{name}.yaml"
    record = pathlib.Path(home) / f"{name}-{time.monotonic_ns()}.json"
    node_log = open(pathlib.Path(home) / f"{name}-node.log", "w")
    if namespace:
        node_cmd = [str(NODE), f"__ns:={namespace}", f"_scenario:={scenario}", f"_rate:={RATE}"]
        sim_env = dict(env, ROS_NAMESPACE=namespace)
    else:
        node_cmd = [str(NODE), "--scenario", str(scenario), "--rate", str(RATE)]
        sim_env = env
    node = subprocess.Popen(node_cmd + [str(a) for a in node_args], env=env, stdout=node_log, stderr=subprocess.STDOUT)
    driver_log = open(pathlib.Path(home) / f"{name}-driver.log", "w")
    second = subprocess.Popen([str(a) for a in driver], env=env, stdout=driver_log,
                              stderr=subprocess.STDOUT) if driver else None
    sim = None
    try:
        sim = start_plant(sim_env, scenario, duration, record, *sim_args)
        if stop_node_after is not None:  # the node stops while the plant still listens
            driving = pathlib.Path(str(record) + ".driving")
            deadline = time.monotonic() + 30
            while not driving.exists() and sim.poll() is None and time.monotonic() < deadline:
                time.sleep(0.05)
            time.sleep(stop_node_after)
            stop(node)
        sim.wait(duration + 30)
        assert sim.returncode == 0, "plant_sim failed"
        if stop_node_after is None:
            assert node.poll() is None, "pilqr_ros exited early: " + (pathlib.Path(node_log.name).read_text())
    finally:
        if sim is not None:
            stop(sim)
        stop(node)
        if second is not None:
            stop(second)
        node_log.close()
        driver_log.close()
    assert node.returncode == 0, pathlib.Path(node_log.name).read_text()
    if second is not None:
        assert second.returncode == 0, pathlib.Path(driver_log.name).read_text()
    return yaml.safe_load(open(scenario)), json.load(open(record))


def position(pose, dims):
    return pose[:dims]


def min_distance(spec, record):
    dims = 3 if spec["agents"][0]["dynamics"] == "quadrotor6d" else 2
    best = math.inf
    for row in record["trajectory"]:
        poses = row[1:]
        for i in range(len(poses)):
            for j in range(i + 1, len(poses)):
                best = min(best, math.dist(position(poses[i], dims), position(poses[j], dims)))
    return best


def d_prox(spec):
    return min(c["d_prox"] for c in spec["couplings"])


def final_errors(spec, record, goals=None):
    goals = goals or {}
    last = record["trajectory"][-1][1:]
    out = {}
    for agent, pose in zip(spec["agents"], last):
        dims = 3 if agent["dynamics"] == "quadrotor6d" else 2
        goal = goals.get(agent["name"], agent["goal"][:dims])
        out[agent["name"]] = math.dist(pose[:dims], goal)
    return out


def planning_statuses(record):
    return [s for t, s in record["statuses"] if s.get("status") in ("planning", "kept_previous_plan")]


@pytest.mark.parametrize("name", ["intersection3", "quad_swap"])
def test_closed_loop_reaches_goals_apart(ros_env, name):
    spec = yaml.safe_load(open(ROOT / "scenarios" / f"{name}.yaml"))
    three_horizons = 3 * spec["horizon"] * spec["dt"]
    spec, record = run(ros_env, name, ["--until-within", "0.1"], three_horizons)
    errors = final_errors(spec, record)
    assert max(errors.values()) < 0.1, errors
    assert min_distance(spec, record) >= 0.5 * d_prox(spec)
    assert sum(record["nan_commands"].values()) == 0

    # Rate: cmd_vel arrivals over the run, per agent.
    for agent, times in record["commands"].items():
        assert len(times) > 20, agent
        span = times[-1] - times[0]
        rate = (len(times) - 1) / span
        assert abs(rate - RATE) < 0.1 * RATE, (agent, rate)
    # Latency from a replan's start to its last cmd_vel publish, as the node reports it.
    statuses = planning_statuses(record)
    assert statuses, "no planning status"
    latencies = sorted(s["latency_ms"] for s in statuses)
    p99 = latencies[math.ceil(0.99 * len(latencies)) - 1]
    assert p99 < 20.0, p99
    assert statuses[-1]["latency_p99_ms"] < 20.0
    assert all(s["stale"] == [] and s["missing"] == [] for s in statuses)
    for key in ("solve_time_ms", "iterations", "solver_status", "min_distance"):
        assert key in statuses[-1], key


def first_planning(record):
    statuses = planning_statuses(record)
    assert statuses, "no planning status"
    return statuses[0]


def test_the_first_command_comes_from_a_converged_initial_plan(ros_env):
    # quad_swap's first replan from zero controls needs several iterations; the
    # initial plan (at rest, no budget) makes them, and the first update reuses it.
    spec, record = run(ros_env, "quad_swap", [], 2.0)
    first = first_planning(record)
    assert first["initial_plan"]["status"] == "converged", first
    assert first["initial_plan"]["iterations"] > 0, first
    assert first["iterations"] == 0 and first["solver_status"] == "converged", first
    # No command before that status: the plant saw the first cmd_vel after it.
    first_time = next(t for t, s in record["statuses"] if s is first)
    assert min(times[0] for times in record["commands"].values()) >= first_time - 0.05


def test_without_the_initial_plan_the_first_replan_starts_cold(ros_env):
    spec, record = run(ros_env, "quad_swap", [], 2.0, node_args=["--no-initial-plan"])
    first = first_planning(record)
    assert "initial_plan" not in first, first
    assert first["iterations"] > 0, first
    statuses = [s for t, s in record["statuses"]]
    assert all("initial_plan" not in s for s in statuses)


def test_the_observed_agent_s_hidden_goal_is_estimated(ros_env, tmp_path):
    # car2 is observed, not commanded: a second node, planning the same game
    # with car2's true goal (hidden from the first), commands it and only
    # observes car1 and car3. The first node estimates car2's goal from its
    # odometry every replan and plans car1 and car3 against the estimate.
    truth = [-7.0, 0.6]
    spec = yaml.safe_load(open(ROOT / "scenarios" / "intersection3.yaml"))
    start = spec["agents"][1]["goal"][:2]
    spec["agents"][1]["goal"][:2] = truth
    truth_scenario = tmp_path / "intersection3_truth.yaml"
    truth_scenario.write_text(yaml.safe_dump(spec))
    driver = [NODE, "__ns:=truth", "--scenario", truth_scenario, "--rate", RATE, "--observe", "car1",
              "--observe", "car3"] + [f"{a}/odom:=/{a}/odom" for a in ("car1", "car2", "car3")] + \
             ["car2/cmd_vel:=/car2/cmd_vel"]
    spec, record = run(ros_env, "intersection3", [], 8.0, driver=driver,
                       node_args=["--observe", "car2", "--estimate", "agents[car2].goal[0,1]"])
    statuses = planning_statuses(record)
    assert statuses and all(s["observed"] == ["car2"] for s in statuses)
    assert len(record["commands"]["car2"]) > 20  # the driver's commands, not this node's
    estimated = [s["estimation"] for s in statuses if s["estimation"]["refitted"]]
    assert len(estimated) > 20, statuses[-1]

    def error(e):
        return math.dist([e["estimates"]["agents[car2].goal[0]"], e["estimates"]["agents[car2].goal[1]"]], truth)

    # The estimate improves as car2 drives: the first refit sees a short observation, which determines the goal
    # poorly (from 0.4 to 5 m off in repeated runs; the scenario's guess is math.dist(start, truth) off); the
    # last ones see the whole turn.
    assert error(estimated[0]) > error(estimated[-1]) + 0.1, (estimated[0], estimated[-1])
    assert error(estimated[-1]) < 0.2, estimated[-1]
    assert max(error(e) for e in estimated[-10:]) < 0.25
    errors = final_errors(spec, record, {"car2": truth})
    assert max(errors.values()) < 0.3, errors


def test_an_observed_agent_gets_no_command_topics(ros_env):
    import xmlrpc.client
    env, home = ros_env
    node = subprocess.Popen([str(NODE), "--scenario", ROOT / "scenarios" / "intersection3.yaml", "--observe", "car2"],
                            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    try:
        master = xmlrpc.client.ServerProxy(env["ROS_MASTER_URI"])
        deadline = time.monotonic() + 20
        while True:
            publishers, subscribers, _ = master.getSystemState("/test")[2]
            published = {topic for topic, nodes in publishers if "/pilqr_ros" in nodes}
            subscribed = {topic for topic, nodes in subscribers if "/pilqr_ros" in nodes}
            if "/pilqr/status" in published or time.monotonic() > deadline:
                break
            time.sleep(0.1)
        assert {"/car1/cmd_vel", "/car3/cmd_vel", "/car1/waypoint", "/car1/plan"} <= published, published
        assert not {t for t in published if t.startswith("/car2/")}, published
        assert "/car2/odom" in subscribed and "/car2/goal" not in subscribed, subscribed
    finally:
        stop(node)


def test_goal_change_is_followed(ros_env):
    # car1 is sent 3 m west of its goal at 1 s.
    new_goal = [-3.0, 8.0]
    spec, record = run(ros_env, "intersection3",
                       ["--goal", "car1", str(new_goal[0]), str(new_goal[1]), "1.5708", "1.0"], 12.0)
    errors = final_errors(spec, record, {"car1": new_goal})
    assert errors["car1"] < 0.2, errors
    assert errors["car2"] < 0.2, errors
    assert sum(record["nan_commands"].values()) == 0


def test_one_stale_odometry_stops_every_robot_until_it_is_back(ros_env):
    # car3's odometry stops at 2 s and comes back at 3.5 s.
    spec, record = run(ros_env, "intersection3", ["--stop-odom", "car3", "2.0", "--resume-odom", "car3", "3.5"], 8.0)
    flagged = [t for t, s in record["statuses"] if s.get("stale") == ["car3"]]
    assert flagged, "car3 never flagged stale"
    assert all(s["status"] == "stopped" and s["reason"] == "stale_odometry"
               for t, s in record["statuses"] if s.get("stale"))
    assert 2.0 < min(flagged) < 2.0 + 0.5 + 0.2, min(flagged)  # within odom_timeout (0.5 s) and a period or so
    # Every robot, car3 too, gets zeros while it is stale, and plans again after.
    for agent in ("car1", "car2", "car3"):
        times, zero = record["commands"][agent], record["zero_commands"][agent]
        during = [z for t, z in zip(times, zero) if min(flagged) + 0.1 < t < 3.5]
        assert during and all(during), (agent, during)
        after = [z for t, z in zip(times, zero) if t > 3.5 + 0.3]
        assert len(after) > 20 and not all(after), agent
    assert record["statuses"][-1][1]["status"] == "planning"
    assert sum(record["nan_commands"].values()) == 0


def test_waits_for_every_agent_and_reports_who_is_missing(ros_env):
    # Only car1 and car2 publish odometry: the node publishes no command.
    # Started with private parameters in a namespace: its topics follow it.
    spec, record = run(ros_env, "intersection3", ["--stop-odom", "car3", "0.0"], 2.0, namespace="team")
    assert all(len(times) == 0 for times in record["commands"].values()), record["commands"]
    waiting = [s for t, s in record["statuses"] if s.get("status") == "waiting"]
    assert waiting and all(s["missing"] == ["car3"] for s in waiting[-3:])


def test_shutdown_sends_zero_commands(ros_env):
    spec, record = run(ros_env, "intersection3", [], 4.0, stop_node_after=1.5)
    for agent in ("car1", "car2", "car3"):
        assert len(record["commands"][agent]) > 10, agent  # it was driving
        assert record["last_command"][agent] == [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]], record["last_command"][agent]


def test_every_odometry_stopped_gives_zero_commands(ros_env):
    stops = [arg for car in ("car1", "car2", "car3") for arg in ("--stop-odom", car, "1.5")]
    spec, record = run(ros_env, "intersection3", stops, 3.5)
    assert any(s.get("status") == "stopped" and s.get("stale") == ["car1", "car2", "car3"]
               for t, s in record["statuses"])
    for agent in ("car1", "car2", "car3"):
        assert len(record["commands"][agent]) > 10, agent
        assert record["last_command"][agent] == [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]], record["last_command"][agent]


@pytest.mark.parametrize("args, message", [
    (["--scenario", "/nonexistent.yaml"], "/nonexistent.yaml"),
    (["--scenario", "SCENARIO", "--rate", "-3"], "rate must be positive"),
    (["--scenario", "SCENARIO", "--rate", "fast"], "--rate needs a number"),
    (["--scenario", "BADNAME"], "'car-1' is not a valid ROS name"),
    (["--scenario", "ASYMMETRIC"], "constrained games need a potential game"),  # the Planner refuses it
    ([], "no scenario"),
    (["--scenario", "SCENARIO", "--observe", "car9"], "observe: no agent named 'car9'"),
    (["--scenario", "SCENARIO", "--observe", "car1", "--observe", "car2", "--observe", "car3"],
     "every agent is observed"),
    (["--scenario", "SCENARIO", "--observe", "car2", "--estimate", "agents[car9].goal"], "estimate agents[car9]"),
    (["--scenario", "SCENARIO", "--estimate", "agents[car2].goal"], "estimate needs the agents it observes"),
    (["--scenario", "SCENARIO", "--initial-time-budget", "-1"], "initial_time_budget must be"),
    (["--scenario", "SCENARIO", "--initial-plan", "maybe"], "--initial-plan needs true or false"),
    (["--scenario", "SCENARIO", "--constraint-backoff", "-0.1"], "constraint_backoff must be"),
    # The estimation prior, checked as pilqr mpc checks it, named by the node's settings.
    (["--scenario", "SCENARIO", "--observe", "car2", "--estimate", "agents[car2].goal", "--estimate-prior", "last"],
     "estimate_prior: the prior's mean is 'scenario' or 'previous', not 'last'"),
    (["--scenario", "SCENARIO", "--observe", "car2", "--estimate", "agents[car2].goal[0,1]",
      "--estimate-prior-width", "agents[car1].goal[0,1]=1"],
     "estimate_prior_width 'agents[car1].goal[0,1]=1': 'agents[car1].goal[0,1]' is not one of the estimate paths"),
    (["--scenario", "SCENARIO", "--observe", "car2", "--estimate", "agents[car2].goal[0,1]",
      "_estimate_prior_width:=agents[car2].goal[0,1]=1,2,3"], "give one width or 2"),
    (["--scenario", "SCENARIO", "--observe", "car2", "--estimate", "agents[car2].goal", "--estimate-noise", "0"],
     "estimate_noise must be positive"),
    (["--scenario", "SCENARIO", "_estimate_prior:=previous"],
     "estimate_prior, estimate_prior_width and estimate_noise are for estimate"),
    (["--scenario", "SCENARIO", "--observe", "car2", "--estimate", "agents[car2].goal", "--estimate-prior", "none",
      "_estimate_noise:=2"], "estimate_prior_width and estimate_noise need a prior (not estimate_prior none)"),
])
def test_bad_start_exits_2_naming_the_problem(ros_env, tmp_path, args, message):
    env, _ = ros_env
    text = (ROOT / "scenarios" / "intersection3.yaml").read_text()
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace("name: car1", "name: car-1"))
    limits = (ROOT / "scenarios" / "intersection3_limits.yaml").read_text()
    asymmetric = tmp_path / "asymmetric.yaml"
    asymmetric.write_text(limits.replace("weight: 100.0", "weight: {car1: 100.0, car2: 20.0, car3: 100.0}"))
    named = {"SCENARIO": ROOT / "scenarios" / "intersection3.yaml", "BADNAME": bad, "ASYMMETRIC": asymmetric}
    args = [str(named.get(a, a)) for a in args]
    done = subprocess.run([str(NODE), *args], env=env, capture_output=True, text=True, timeout=30)
    assert done.returncode == 2, done
    assert message in done.stderr, done.stderr


def test_estimation_prior_settings_from_the_parameter_server_are_checked(ros_env):
    # roslaunch's way: the settings on the server, the width list as a YAML list.
    import xmlrpc.client
    env, _ = ros_env
    master = xmlrpc.client.ServerProxy(env["ROS_MASTER_URI"])
    try:
        for key, value in [("scenario", str(ROOT / "scenarios" / "intersection3.yaml")), ("observe", "car2"),
                           ("estimate", ["agents[car2].goal[0,1]"]),
                           ("estimate_prior_width", ["agents[car2].goal[0,1]=0.5", "agents[car3].goal=1"])]:
            master.setParam("/test", f"/prior_settings/pilqr_ros/{key}", value)
        done = subprocess.run([str(NODE), "__ns:=prior_settings"], env=env, capture_output=True, text=True,
                              timeout=30)
        assert done.returncode == 2, done
        assert "estimate_prior_width 'agents[car3].goal=1': 'agents[car3].goal' is not one of the estimate paths" \
            in done.stderr, done.stderr
        master.setParam("/test", "/prior_settings/pilqr_ros/estimate_prior", "none")  # a width needs a prior
        done = subprocess.run([str(NODE), "__ns:=prior_settings"], env=env, capture_output=True, text=True,
                              timeout=30)
        assert done.returncode == 2 and "need a prior (not estimate_prior none)" in done.stderr, done
    finally:
        master.deleteParam("/test", "/prior_settings")


def test_help_and_bad_input_need_no_master():
    env, _ = ros_environment(free_port())
    done = subprocess.run([str(NODE), "--help"], env=env, capture_output=True, text=True, timeout=30)
    assert done.returncode == 0 and "--scenario FILE" in done.stdout, done
    for args, message in [(["--scenario", "/nonexistent.yaml"], "/nonexistent.yaml"),
                          (["_scenario:=/nonexistent.yaml"], "/nonexistent.yaml"),
                          (["--scenario", str(ROOT / "scenarios" / "intersection3.yaml"), "_rate:=fast"],
                           "rate needs a number"),
                          (["--scenario", str(ROOT / "scenarios" / "intersection3.yaml"), "--odom-timeout", "0"],
                           "odom_timeout must be positive")]:
        done = subprocess.run([str(NODE), *args], env=env, capture_output=True, text=True, timeout=30)
        assert done.returncode == 2 and message in done.stderr, done
    no_uri = {k: v for k, v in env.items() if k != "ROS_MASTER_URI"}
    done = subprocess.run([str(NODE), "--scenario", str(ROOT / "scenarios" / "intersection3.yaml")], env=no_uri,
                          capture_output=True, text=True, timeout=30)
    assert done.returncode == 2 and "ROS_MASTER_URI is not set" in done.stderr, done
