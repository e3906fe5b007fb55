# A roundabout entry: a one-lane ring (centre line radius 12 m, 4 m wide,
# counter-clockwise) with four arms (lanes 3.5 m wide, right-hand traffic),
# every lane a polyline. `ego` comes up the south arm and takes the first
# exit (east); `circ_a` and `circ_b` circulate, `circ_a` arriving at the
# south entry about half a second before `ego` and `circ_b` some three
# seconds after it: `ego` yields or slots in between. Kinematic bicycles,
# 4.5 x 1.8 m, each on its route's lane with the road's edges (hard, and
# softly 0.3 m inside), |a|, |a_lat| <= 3 m/s^2 (soft). The coupling sees
# each car 7 m long (its 4.5 m and a buffer). Goals are regions: `ego` and
# `circ_a` are done when they are in the east exit lane (only y is weighed,
# y = -2 there and nowhere before on their routes), `circ_b` only circulates.
name: roundabout_entry
dt: 0.1
horizon: 80
integrator: rk4
map:
  lanes:
    - {id: 10, width: 4.0, successors: [11, 21], centre: [[-10.392, -6], [-9.193, -7.713], [-7.713, -9.193], [-6, -10.392]]}   # ring 210 to 240 deg
    - {id: 11, width: 4.0, successors: [12], centre: [[-6, -10.392], [-4.104, -11.276], [-2.084, -11.818], [0, -12], [2.084, -11.818], [4.104, -11.276], [6, -10.392]]}   # ring 240 to 300 deg
    - {id: 12, width: 4.0, successors: [13, 23], centre: [[6, -10.392], [7.713, -9.193], [9.193, -7.713], [10.392, -6]]}   # ring 300 to 330 deg
    - {id: 13, width: 4.0, successors: [14], centre: [[10.392, -6], [11.276, -4.104], [11.818, -2.084], [12, 0], [11.818, 2.084], [11.276, 4.104], [10.392, 6]]}   # ring 330 to 30 deg
    - {id: 14, width: 4.0, successors: [15, 25], centre: [[10.392, 6], [9.193, 7.713], [7.713, 9.193], [6, 10.392]]}   # ring 30 to 60 deg
    - {id: 15, width: 4.0, successors: [16], centre: [[6, 10.392], [4.104, 11.276], [2.084, 11.818], [0, 12], [-2.084, 11.818], [-4.104, 11.276], [-6, 10.392]]}   # ring 60 to 120 deg
    - {id: 16, width: 4.0, successors: [17, 27], centre: [[-6, 10.392], [-7.713, 9.193], [-9.193, 7.713], [-10.392, 6]]}   # ring 120 to 150 deg
    - {id: 17, width: 4.0, successors: [10], centre: [[-10.392, 6], [-11.276, 4.104], [-11.818, 2.084], [-12, 0], [-11.818, -2.084], [-11.276, -4.104], [-10.392, -6]]}   # ring 150 to 210 deg
    - {id: 20, width: 3.5, successors: [12], centre: [[2, -60], [2, -28], [1.934, -24.815], [1.879, -21.429], [2.045, -18.068], [2.646, -14.957], [3.894, -12.324], [6, -10.392]]}   # south arm, in
    - {id: 21, width: 3.5, centre: [[-6, -10.392], [-3.894, -12.324], [-2.646, -14.957], [-2.045, -18.068], [-1.879, -21.429], [-1.934, -24.815], [-2, -28], [-2, -60]]}   # south arm, out
    - {id: 22, width: 3.5, successors: [14], centre: [[60, 2], [28, 2], [24.815, 1.934], [21.429, 1.879], [18.068, 2.045], [14.957, 2.646], [12.324, 3.894], [10.392, 6]]}   # east arm, in
    - {id: 23, width: 3.5, centre: [[10.392, -6], [12.324, -3.894], [14.957, -2.646], [18.068, -2.045], [21.429, -1.879], [24.815, -1.934], [28, -2], [60, -2]]}   # east arm, out
    - {id: 24, width: 3.5, successors: [16], centre: [[-2, 60], [-2, 28], [-1.934, 24.815], [-1.879, 21.429], [-2.045, 18.068], [-2.646, 14.957], [-3.894, 12.324], [-6, 10.392]]}   # north arm, in
    - {id: 25, width: 3.5, centre: [[6, 10.392], [3.894, 12.324], [2.646, 14.957], [2.045, 18.068], [1.879, 21.429], [1.934, 24.815], [2, 28], [2, 60]]}   # north arm, out
    - {id: 26, width: 3.5, successors: [10], centre: [[-60, -2], [-28, -2], [-24.815, -1.934], [-21.429, -1.879], [-18.068, -2.045], [-14.957, -2.646], [-12.324, -3.894], [-10.392, -6]]}   # west arm, in
    - {id: 27, width: 3.5, centre: [[-10.392, 6], [-12.324, 3.894], [-14.957, 2.646], [-18.068, 2.045], [-21.429, 1.879], [-24.815, 1.934], [-28, 2], [-60, 2]]}   # west arm, out
agents:
  - name: ego
    dynamics: bicycle
    params: {wheelbase: 2.7}
    x0:   [2.0, -32.0, 1.5708, 4.5]
    goal: [0.0, -2.0, 0.0, 0.0]          # the east exit lane: only y is weighed
    Q:  [0.0, 0.0, 0.0, 0.0]
    R:  [4.0, 1.0]
    Qf: [0.0, 0.01, 0.0, 0.0]
    u_min: [-0.6, -4.0]                  # steering rad, acceleration m/s^2
    u_max: [ 0.6,  3.0]
    x_min: [-.inf, -.inf, -.inf, 0.0]    # no reversing
    route: [20, 12, 23]
    costs:
      - {type: lane, nominal_speed: 4.5, weight_lateral: 2, weight_heading: 4, weight_speed: 1}
      - {type: road, length: 4.5, width: 1.8, margin: 0.3, weight: 100}
      - {type: acceleration_limits, longitudinal_max: 3, lateral_max: 3, speed_min: 0, weight: 100}
  - name: circ_b
    dynamics: bicycle
    params: {wheelbase: 2.7}
    x0:   [-8.918, 8.030, -2.3038, 4.5]     # on the ring at 138 degrees
    goal: [0.0, 0.0, 0.0, 0.0]           # no goal position: it only circulates (to the north exit)
    Q:  [0.0, 0.0, 0.0, 0.0]
    R:  [4.0, 1.0]
    u_min: [-0.6, -4.0]
    u_max: [ 0.6,  3.0]
    x_min: [-.inf, -.inf, -.inf, 0.0]
    route: [16, 17, 10, 11, 12, 13, 14, 25]
    costs:
      - {type: lane, nominal_speed: 4.5, weight_lateral: 2, weight_heading: 4, weight_speed: 1}
      - {type: road, length: 4.5, width: 1.8, margin: 0.3, weight: 100}
      - {type: acceleration_limits, longitudinal_max: 3, lateral_max: 3, speed_min: 0, weight: 100}
  - name: circ_a
    dynamics: bicycle
    params: {wheelbase: 2.7}
    x0:   [-10.963, -4.881, -1.1519, 4.5]   # on the ring at 204 degrees
    goal: [0.0, -2.0, 0.0, 0.0]          # the east exit lane
    Q:  [0.0, 0.001, 0.0, 0.0]
    R:  [4.0, 1.0]
    Qf: [0.0, 0.001, 0.0, 0.0]
    u_min: [-0.6, -4.0]
    u_max: [ 0.6,  3.0]
    x_min: [-.inf, -.inf, -.inf, 0.0]
    route: [17, 10, 11, 12, 23]
    costs:
      - {type: lane, nominal_speed: 4.5, weight_lateral: 2, weight_heading: 4, weight_speed: 1}
      - {type: road, length: 4.5, width: 1.8, margin: 0.3, weight: 100}
      - {type: acceleration_limits, longitudinal_max: 3, lateral_max: 3, speed_min: 0, weight: 100}
couplings:
  - {type: footprint_proximity, agents: all, length: 7.0, width: 1.8, d_prox: 0.5, weight: 100}
constraints:
  - {type: road, agents: all, length: 4.5, width: 1.8}
solver:
  max_iterations: 200
mpc:
  horizon_steps: 30
