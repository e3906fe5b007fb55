# Unseen-style constrained test scenario (not shipped): a unicycle and a
# double integrator pass head-on through a gap between two posts (2-entry
# obstacles) with a hard separation; a second unicycle meets a 3-entry
# obstacle, read as a disc in xy; a quadrotor skirts the upper post (a
# cylinder for it) under a wall.
name: gap_mixed4
dt: 0.25
horizon: 20
integrator: euler
agents:
  - name: east
    dynamics: unicycle
    x0:   [-4.0, 0.4, 0.0, 1.5]
    goal: [ 4.0, 0.4, 0.0, 1.5]
    Q:  [1.0, 1.0, 0.0, 1.0]
    R:  [1.0, 1.0]
    Qf: [10.0, 10.0, 0.0, 5.0]
    u_min: [-1.0, -2.0]
    u_max: [ 1.0,  2.0]
    x_min: [-.inf, -.inf, -.inf, 0.0]
    x_max: [ .inf,  .inf,  .inf, 2.0]
  - name: west
    dynamics: double_integrator
    x0:   [ 4.0, -0.4, -1.5, 0.0]
    goal: [-4.0, -0.4, -1.5, 0.0]
    Q:  [1.0, 1.0, 0.5, 0.5]
    R:  [1.0, 1.0]
    Qf: [10.0, 10.0, 1.0, 1.0]
    u_min: [-2.0, -2.0]
    u_max: [ 2.0,  2.0]
  - name: south
    dynamics: unicycle
    x0:   [-2.5, -4.0, 1.5708, 0.45]
    goal: [-2.5, -1.8, 1.5708, 0.45]
    Q:  [1.0, 1.0, 0.0, 1.0]
    R:  [2.0, 1.0]
    Qf: [10.0, 10.0, 0.0, 5.0]
    u_min: [-.inf, -1.0]
    u_max: [ .inf,  1.0]
    x_min: [-.inf, -.inf, -.inf, 0.0]
    x_max: [ .inf,  .inf,  .inf, 1.5]
  - name: drone
    dynamics: quadrotor6d
    x0:   [-4.0, 2.4, 1.0, 0.0, 0.0, 0.0]
    goal: [ 4.0, 2.4, 1.0, 0.0, 0.0, 0.0]
    Q:  [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
    R:  [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
    Qf: [10.0, 10.0, 10.0, 5.0, 5.0, 5.0]
    u_min: [-6.0, -6.0, -1.0, -1.0, -1.0, -1.0]
    u_max: [ 6.0,  6.0,  1.0,  1.0,  1.0,  1.0]
couplings:
  - type: proximity
    agents: all
    d_prox: 1.5
    weight: 0.5
constraints:
  - type: min_distance
    agents: all
    distance: 1.0
  - type: obstacle           # upper post: a cylinder for the drone
    center: [0.0, 2.0]
    radius: 1.0
    agents: all
  - type: obstacle           # lower post
    center: [0.0, -2.0]
    radius: 1.0
    agents: [east, west, south]
  - type: obstacle           # 3 entries: a disc in xy for the planar agents
    center: [-1.9, -2.6, 0.0]
    radius: 0.65
    agents: [south, west]
  - type: halfplane          # y <= 3.1
    normal: [0.0, -1.0]
    offset: -3.1
    agents: [drone]
