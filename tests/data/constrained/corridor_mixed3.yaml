# Unseen-style constrained test scenario (not shipped): a car (unicycle) and a
# walker (double integrator) pass head-on in a walled corridor, offset by less
# than their hard separation, above a post (disc obstacle) that squeezes the
# walker; a quadrotor flies along the corridor and is held back by the wall it
# would like to cross. Planar distances (xy) throughout, the quadrotor's too.
name: corridor_mixed3
dt: 0.2
horizon: 25
integrator: rk4
agents:
  - name: car
    dynamics: unicycle
    x0:   [-5.0, 0.4, 0.0, 2.0]
    goal: [ 5.0, 0.4, 0.0, 2.0]
    Q:  [1.0, 1.0, 0.0, 1.0]
    R:  [1.0, 1.0]
    Qf: [10.0, 10.0, 0.0, 5.0]
    u_min: [-1.0, -1.5]
    u_max: [ 1.0,  1.5]
    x_min: [-.inf, -.inf, -.inf, 0.0]
    x_max: [ .inf,  .inf,  .inf, 2.5]
  - name: walker
    dynamics: double_integrator
    x0:   [ 5.0, -0.4, 0.0, 0.0]
    goal: [-5.0, -0.4, 0.0, 0.0]
    Q:  [1.0, 1.0, 0.2, 0.2]
    R:  [1.0, 1.0]
    Qf: [10.0, 10.0, 1.0, 1.0]
    u_min: [-1.5, -1.5]
    u_max: [ 1.5,  1.5]
    x_min: [-.inf, -.inf, -2.5, -2.5]
    x_max: [ .inf,  .inf,  2.5,  2.5]
  - name: drone
    dynamics: quadrotor6d
    x0:   [-4.0, 2.2, 1.0, 0.0, 0.0, 0.0]
    goal: [ 4.0, 2.8, 1.0, 0.0, 0.0, 0.0]
    Q:  [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
    R:  [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
    Qf: [10.0, 10.0, 10.0, 5.0, 5.0, 5.0]
    u_min: [-6.0, -6.0, -1.0, -1.0, -1.0, -1.0]
    u_max: [ 6.0,  6.0,  1.0,  1.0,  1.0,  1.0]
    x_min: [-.inf, -.inf, 0.5, -.inf, -.inf, -.inf]
couplings:
  - type: proximity
    agents: [car, walker]
    d_prox: 2.0
    weight: 2.0
constraints:
  - type: min_distance
    agents: all
    distance: 1.5
  - type: obstacle
    center: [0.0, -1.3]
    radius: 0.8
    agents: [walker, car]
  - type: halfplane          # y <= 2.5
    normal: [0.0, -1.0]
    offset: -2.5
    agents: all
  - type: halfplane          # y >= -2.5
    normal: [0.0, 2.0]       # not unit: the loader normalizes it
    offset: -2.5
    agents: all
