# onramp_merge with a stalled car: a car-sized block (4.5 x 1.8 m, a hard
# polygon_obstacle for every car) stands in the highway lane 30 m past the
# merge lane's end (x = 110-114.5 m). The lane past the merge is the only one,
# so every car must stop behind it: from 20 m/s at up to 4 m/s^2, 50 m, while
# the 15-step plans see 3 s (60 m at 20 m/s) ahead, and every car must stay
# on the road (its footprint between its route's edges, hard) while braking
# where the merge lane curves. `lead` wants to drive on (its goal is 90 m past
# the block, weighed as a marker), so the run lasts its duration and ends
# with the cars at rest in the queue. Test data for the braking fallback
# (docs/mpc.md, "When a replan fails"; tests/python/test_mpc_stalled_merge.py).
name: onramp_merge_stalled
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
    goal: [200.0, 0.0, 0.0, 0.0]         # on along the highway lane, past the block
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
    goal: [0.0, 0.0, 0.0, 0.0]
    Q:  [0.0, 0.1, 0.0, 0.0]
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
    goal: [0.0, 0.0, 0.0, 0.0]           # in the highway lane
    Q:  [0.0, 0.001, 0.0, 0.0]
    R:  [10.0, 1.0]
    Qf: [0.0, 0.001, 0.0, 0.0]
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
  - {type: polygon_obstacle, agents: all, points: [[110, -0.9], [114.5, -0.9], [114.5, 0.9], [110, 0.9]],
     length: 4.5, width: 1.8}
solver:
  max_iterations: 200
mpc:
  horizon_steps: 15
  duration: 14
