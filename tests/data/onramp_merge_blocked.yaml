# onramp_merge with its road blocked: a round obstacle of radius 1 m (hard:
# no car's position inside it) stands on the highway lane's centre at x = 70
# m, where the merge lane has almost joined it, and leaves no room to pass
# (a car's centre 1 m off it puts its footprint at or over the road's edge). Every car
# must stop before it: from 20 m/s at up to 4 m/s^2, 50 m, while the 15-step
# plans see 3 s (60 m) ahead. `lead` is 115 m from it at the start and its
# replans find no feasible plan once it is in view; the joint replans then
# fail and the cars fly their kept plans. Test data for braking decided per
# agent (docs/mpc.md, "Braking in time"; tests/python/test_mpc_stalled_merge.py):
# decided for all three by the largest excess (the lead's, shrinking a little
# each step), the merging car was held to its kept plan and its centre ran
# 0.22 m into the obstacle. Every goal is a marker 130 m past it (x weighed lightly), so the
# cars want to drive on.
name: onramp_merge_blocked
dt: 0.2
horizon: 30
integrator: rk4
map:
  lanes:
    - {id: 1, centre: [[-100, 0], [80, 0]], width: 3.5, successors: [2], speed_limit: 22.2}    # the highway's right lane
    - {id: 2, centre: [[80, 0], [250, 0]], width: 3.5, speed_limit: 22.2}                      # ... past the merge
    - {id: 3, centre: [[-100, -3.5], [0, -3.5]], width: 3.5, successors: [4], left_neighbour: 1, speed_limit: 22.2}  # the on-ramp
    - id: 4                                              # the merge: a smooth step of 3.5 m over 80 m, where the ramp ends
      centre: [[0, -3.5], [10, -3.35], [20, -2.953], [30, -2.393], [40, -1.75], [50, -1.107], [60, -0.547], [70, -0.15], [80, 0]]
      width: 3.5
      successors: [2]
agents:
  - name: lead
    dynamics: bicycle
    params: {wheelbase: 2.7}
    x0:   [-45.0, 0.0, 0.0, 20.0]
    goal: [200.0, 0.0, 0.0, 0.0]
    Q:  [0.001, 0.1, 0.0, 0.0]
    R:  [10.0, 1.0]
    u_min: [-0.3, -4.0]                  # steering rad, acceleration m/s^2
    u_max: [ 0.3,  3.0]
    x_min: [-.inf, -.inf, -.inf, 0.0]
    route: [1, 2]
    costs:
      - {type: lane, nominal_speed: 20.0, weight_lateral: 10, weight_heading: 10, weight_speed: 1}
      - {type: road, length: 4.5, width: 1.8, margin: 0.3, weight: 100}
      - {type: acceleration_limits, longitudinal_max: 3, lateral_max: 3, speed_min: 0, weight: 100}
  - name: follower
    dynamics: bicycle
    params: {wheelbase: 2.7}
    x0:   [-72.0, 0.0, 0.0, 20.0]
    goal: [200.0, 0.0, 0.0, 0.0]
    Q:  [0.001, 0.1, 0.0, 0.0]
    R:  [10.0, 1.0]
    u_min: [-0.3, -4.0]
    u_max: [ 0.3,  3.0]
    x_min: [-.inf, -.inf, -.inf, 0.0]
    route: [1, 2]
    costs:
      - {type: lane, nominal_speed: 20.0, weight_lateral: 10, weight_heading: 10, weight_speed: 1}
      - {type: road, length: 4.5, width: 1.8, margin: 0.3, weight: 100}
      - {type: acceleration_limits, longitudinal_max: 3, lateral_max: 3, speed_min: 0, weight: 100}
  - name: merger
    dynamics: bicycle
    params: {wheelbase: 2.7}
    x0:   [-70.0, -3.5, 0.0, 20.0]
    goal: [200.0, 0.0, 0.0, 0.0]
    Q:  [0.001, 0.1, 0.0, 0.0]
    R:  [10.0, 1.0]
    u_min: [-0.3, -4.0]
    u_max: [ 0.3,  3.0]
    x_min: [-.inf, -.inf, -.inf, 0.0]
    route: [3, 4, 2]
    costs:
      - {type: lane, nominal_speed: 20.0, weight_lateral: 10, weight_heading: 10, weight_speed: 1}
      - {type: road, length: 4.5, width: 1.8, margin: 0.3, weight: 100}
      - {type: acceleration_limits, longitudinal_max: 3, lateral_max: 3, speed_min: 0, weight: 100}
couplings:
  - {type: footprint_proximity, agents: all, length: 12.0, width: 1.8, d_prox: 1.0, weight: 50}
constraints:
  - {type: road, agents: all, length: 4.5, width: 1.8}
  - {type: obstacle, agents: all, center: [70.0, 0.0], radius: 1.0}
solver:                        # capped: the failing replans are the cost of a run without a deadline
  max_iterations: 30
  max_outer_iterations: 10
mpc:
  horizon_steps: 15
  duration: 14
