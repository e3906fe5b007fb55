# The paper's simulation study: three unicycles reach one intersection at
# about the same time (t ~ 4 s at 2 m/s), must negotiate it, and stop at
# their goals on the far side.
name: intersection3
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
  - name: car2            # westbound
    dynamics: unicycle
    x0:   [8.0, 0.0, 3.1416, 2.0]
    goal: [-8.0, 0.0, 3.1416, 0.0]
    Q:  [1.0, 1.0, 0.0, 1.0]
    R:  [1.0, 1.0]
    Qf: [10.0, 10.0, 0.0, 10.0]
  - name: car3            # north-east diagonal
    dynamics: unicycle
    x0:   [-5.66, -5.66, 0.7854, 2.0]
    goal: [5.66, 5.66, 0.7854, 0.0]
    Q:  [1.0, 1.0, 0.0, 1.0]
    R:  [1.0, 1.0]
    Qf: [10.0, 10.0, 0.0, 10.0]
couplings:
  - type: proximity
    agents: all
    d_prox: 2.4
    weight: 100.0
solver:
  max_iterations: 100
  tolerance: 1.0e-6
mpc:
  horizon_steps: 10
