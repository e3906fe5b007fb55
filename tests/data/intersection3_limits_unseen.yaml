# intersection3_limits (speed limits, a hard separation of 2 m) with another
# goal for car2 (position and goal speed) and coupling weight: the unseen
# constrained game of docs/inverse.md, whose inverse-KKT start takes the
# active constraints with unknown multipliers.
name: intersection3_limits_unseen
dt: 0.1
horizon: 50
integrator: rk4
agents:
  - name: car1            # northbound
    dynamics: unicycle
    x0:   [0.0, -8.0, 1.5708, 2.0]
    goal: [0.0,  8.0, 1.5708, 0.0]
    Q:  [1.0, 1.0, 0.0, 1.0]
    R:  [1.0, 1.0]
    Qf: [10.0, 10.0, 0.0, 10.0]
    u_min: [-1.0, -2.0]                 # omega rad/s, a m/s^2
    u_max: [ 1.0,  2.0]
    x_min: [-.inf, -.inf, -.inf, 0.0]   # 0 <= v <= 4 m/s
    x_max: [ .inf,  .inf,  .inf, 4.0]
  - name: car2            # westbound
    dynamics: unicycle
    x0:   [8.0, 0.0, 3.1416, 2.0]
    goal: [-7.4, 0.5, 3.1416, 0.6]
    Q:  [1.0, 1.0, 0.0, 1.0]
    R:  [1.0, 1.0]
    Qf: [10.0, 10.0, 0.0, 10.0]
    u_min: [-1.0, -2.0]
    u_max: [ 1.0,  2.0]
    x_min: [-.inf, -.inf, -.inf, 0.0]
    x_max: [ .inf,  .inf,  .inf, 4.0]
  - name: car3            # north-east diagonal
    dynamics: unicycle
    x0:   [-5.66, -5.66, 0.7854, 2.0]
    goal: [5.66, 5.66, 0.7854, 0.0]
    Q:  [1.0, 1.0, 0.0, 1.0]
    R:  [1.0, 1.0]
    Qf: [10.0, 10.0, 0.0, 10.0]
    u_min: [-1.0, -2.0]
    u_max: [ 1.0,  2.0]
    x_min: [-.inf, -.inf, -.inf, 0.0]
    x_max: [ .inf,  .inf,  .inf, 4.0]
couplings:
  - type: proximity
    agents: all
    d_prox: 2.4
    weight: 140.0
constraints:
  - type: min_distance
    agents: all
    distance: 2.0         # m, below the soft d_prox 2.4
solver:
  max_iterations: 100
  tolerance: 1.0e-6
mpc:
  horizon_steps: 10
