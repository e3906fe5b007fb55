# The equilibria audit's game 10 (scripts/equilibria_audit.py --seed 2027 --only 10): a2's straight path runs
# through the obstacle, and its lowest equilibrium passes the obstacle on the side the pairs' classes and the
# perturbed starts never reached (tests/test_equilibria.cpp, ObstacleSides).
name: obstacle_side3
dt: 0.1
horizon: 40
integrator: rk4
agents:
- name: a0
  dynamics: bicycle
  x0:
  - 3.625
  - 3.718
  - -2.3126
  - 2.521
  goal:
  - -3.388
  - -3.935
  - -2.3126
  - 0.0
  Q:
  - 1.0
  - 1.0
  - 0.0
  - 0.5
  R:
  - 4.0
  - 1.0
  Qf:
  - 10.0
  - 10.0
  - 0.0
  - 10.0
  params:
    wheelbase: 1.5
  u_min:
  - -0.6
  - -3.0
  u_max:
  - 0.6
  - 3.0
  x_min:
  - -.inf
  - -.inf
  - -.inf
  - 0.0
  x_max:
  - .inf
  - .inf
  - .inf
  - 4.0
- name: a1
  dynamics: unicycle
  x0:
  - 1.399
  - 5.001
  - -1.9336
  - 2.167
  goal:
  - -2.272
  - -4.669
  - -1.9336
  - 0.0
  Q:
  - 1.0
  - 1.0
  - 0.0
  - 0.5
  R:
  - 1.0
  - 1.0
  Qf:
  - 10.0
  - 10.0
  - 0.0
  - 10.0
  u_min:
  - -1.5
  - -3.0
  u_max:
  - 1.5
  - 3.0
  x_min:
  - -.inf
  - -.inf
  - -.inf
  - 0.0
  x_max:
  - .inf
  - .inf
  - .inf
  - 4.0
- name: a2
  dynamics: bicycle
  x0:
  - -1.47
  - 4.981
  - -1.1898
  - 2.436
  goal:
  - 2.375
  - -4.618
  - -1.1898
  - 0.0
  Q:
  - 1.0
  - 1.0
  - 0.0
  - 0.5
  R:
  - 4.0
  - 1.0
  Qf:
  - 10.0
  - 10.0
  - 0.0
  - 10.0
  params:
    wheelbase: 1.5
  u_min:
  - -0.6
  - -3.0
  u_max:
  - 0.6
  - 3.0
  x_min:
  - -.inf
  - -.inf
  - -.inf
  - 0.0
  x_max:
  - .inf
  - .inf
  - .inf
  - 4.0
couplings:
- type: proximity
  agents: all
  d_prox: 2.077
  weight: 44.2
constraints:
- type: obstacle
  center:
  - 0.885
  - -0.935
  radius: 0.458
  agents: all
- type: min_distance
  agents: all
  distance: 0.8
