# Unseen-style constrained test scenario (not shipped): two quadrotors swap,
# offset by less than their hard xyz separation, beside a spherical obstacle
# (3-entry center) and above a floor (3-entry halfplane normal); a ground
# robot (double integrator) drives past the same sphere, which is a disc (its
# xy part) for it.
name: quad_sphere_floor3
dt: 0.2
horizon: 20
integrator: rk4
agents:
  - name: cf1
    dynamics: quadrotor6d
    x0:   [0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
    goal: [3.0, 0.0, 1.0, 0.0, 0.0, 0.0]
    Q:  [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
    R:  [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
    Qf: [10.0, 10.0, 10.0, 5.0, 5.0, 5.0]
    u_min: [-1.5, -1.5, -1.5, -1.0, -1.0, -1.0]
    u_max: [ 1.5,  1.5,  1.5,  1.0,  1.0,  1.0]
    x_min: [-.inf, -.inf, -.inf, -0.5, -0.5, -.inf]
    x_max: [ .inf,  .inf,  2.5,  0.5,  0.5,  .inf]
  - name: cf2
    dynamics: quadrotor6d
    x0:   [3.0, 0.3, 1.2, 0.0, 0.0, 0.0]
    goal: [0.0, 0.3, 1.2, 0.0, 0.0, 0.0]
    Q:  [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
    R:  [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
    Qf: [10.0, 10.0, 10.0, 5.0, 5.0, 5.0]
    u_min: [-1.5, -1.5, -1.5, -1.0, -1.0, -1.0]
    u_max: [ 1.5,  1.5,  1.5,  1.0,  1.0,  1.0]
  - name: rover
    dynamics: double_integrator
    x0:   [1.8, -3.0, 0.0, 1.0]
    goal: [1.8,  3.0, 0.0, 1.0]
    Q:  [1.0, 1.0, 0.5, 0.5]
    R:  [2.0, 2.0]
    Qf: [10.0, 10.0, 1.0, 1.0]
    u_min: [-1.0, -1.0]
    u_max: [ 1.0,  1.0]
    x_min: [-.inf, -.inf, -1.5, -1.5]
    x_max: [ .inf,  .inf,  1.5,  1.5]
couplings:
  - type: proximity
    agents: [cf1, cf2]
    d_prox: 0.8
    weight: 10.0
constraints:
  - type: min_distance
    agents: [cf1, cf2]
    distance: 0.7
  - type: obstacle
    center: [1.5, -0.45, 1.0]
    radius: 0.4
    agents: all
  - type: halfplane          # z >= 0.9
    normal: [0.0, 0.0, 1.0]
    offset: 0.9
    agents: [cf1, cf2]
