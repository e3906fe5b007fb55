# Four double integrators cross a corridor, bounded by two walls at y = -3 m
# and y = 3 m, through the 1.6 m gap between two round obstacles at x = 0
# (centers y = +-1.9 m, radius 1.1 m: each touches its wall, so the gap is the
# only way). Two agents fit through the gap abreast at the hard separation
# of 0.6 m. Speeds are limited to 2.5 m/s per axis and accelerations to
# 2 m/s^2, so an agent moves at most 0.35 m between knots (3.5 m/s diagonally)
# (docs/constraints.md, "Between knots"). Starts are staggered so that no two
# agents are mirror images.
name: bottleneck4
dt: 0.1
horizon: 80
integrator: rk4
agents:
  - name: a1
    dynamics: double_integrator
    x0:   [-6.0, -1.5, 0.0, 0.0]
    goal: [ 6.0, -1.5, 0.0, 0.0]
    Q:  [0.5, 0.5, 0.0, 0.0]
    R:  [1.0, 1.0]
    Qf: [20.0, 20.0, 5.0, 5.0]
    u_min: [-2.0, -2.0]
    u_max: [ 2.0,  2.0]
    x_min: [-.inf, -.inf, -2.5, -2.5]
    x_max: [ .inf,  .inf,  2.5,  2.5]
  - name: a2
    dynamics: double_integrator
    x0:   [-6.8, -0.5, 0.0, 0.0]
    goal: [ 6.0, -0.5, 0.0, 0.0]
    Q:  [0.5, 0.5, 0.0, 0.0]
    R:  [1.0, 1.0]
    Qf: [20.0, 20.0, 5.0, 5.0]
    u_min: [-2.0, -2.0]
    u_max: [ 2.0,  2.0]
    x_min: [-.inf, -.inf, -2.5, -2.5]
    x_max: [ .inf,  .inf,  2.5,  2.5]
  - name: a3
    dynamics: double_integrator
    x0:   [-6.4, 0.6, 0.0, 0.0]
    goal: [ 6.0, 0.6, 0.0, 0.0]
    Q:  [0.5, 0.5, 0.0, 0.0]
    R:  [1.0, 1.0]
    Qf: [20.0, 20.0, 5.0, 5.0]
    u_min: [-2.0, -2.0]
    u_max: [ 2.0,  2.0]
    x_min: [-.inf, -.inf, -2.5, -2.5]
    x_max: [ .inf,  .inf,  2.5,  2.5]
  - name: a4
    dynamics: double_integrator
    x0:   [-7.2, 1.6, 0.0, 0.0]
    goal: [ 6.0, 1.6, 0.0, 0.0]
    Q:  [0.5, 0.5, 0.0, 0.0]
    R:  [1.0, 1.0]
    Qf: [20.0, 20.0, 5.0, 5.0]
    u_min: [-2.0, -2.0]
    u_max: [ 2.0,  2.0]
    x_min: [-.inf, -.inf, -2.5, -2.5]
    x_max: [ .inf,  .inf,  2.5,  2.5]
couplings:
  - type: proximity
    agents: all
    d_prox: 1.0
    weight: 50.0
constraints:
  - type: halfplane       # south wall: y >= -3
    normal: [0.0, 1.0]
    offset: -3.0
    agents: all
  - type: halfplane       # north wall: -y >= -3, i.e. y <= 3
    normal: [0.0, -1.0]
    offset: -3.0
    agents: all
  - type: obstacle
    center: [0.0, 1.9]
    radius: 1.1
    agents: all
  - type: obstacle
    center: [0.0, -1.9]
    radius: 1.1
    agents: all
  - type: min_distance
    agents: all
    distance: 0.6
mpc:
  horizon_steps: 30       # 3 s: the gap is in view from the start
  duration: 12.0
