# Six unicycles on a 10 m circle swap to the antipodal points: every path
# crosses the centre, so the solver must break a near-symmetric deadlock.
name: roundabout6
dt: 0.1
horizon: 80
integrator: rk4
agents:
  - name: robot1
    dynamics: unicycle
    x0:   [10.0000, 0.0000, -3.1416, 2.5]
    goal: [-10.0000, -0.0000, -3.1416, 0.0]
    Q:  [0.5, 0.5, 0.0, 1.0]
    R:  [2.0, 1.0]
    Qf: [20.0, 20.0, 0.0, 5.0]
  - name: robot2
    dynamics: unicycle
    x0:   [4.5609, 8.8993, -2.0444, 2.5]
    goal: [-4.5609, -8.8993, -2.0444, 0.0]
    Q:  [0.5, 0.5, 0.0, 1.0]
    R:  [2.0, 1.0]
    Qf: [20.0, 20.0, 0.0, 5.0]
  - name: robot3
    dynamics: unicycle
    x0:   [-5.8396, 8.1178, -0.9472, 2.5]
    goal: [5.8396, -8.1178, -0.9472, 0.0]
    Q:  [0.5, 0.5, 0.0, 1.0]
    R:  [2.0, 1.0]
    Qf: [20.0, 20.0, 0.0, 5.0]
  - name: robot4
    dynamics: unicycle
    x0:   [-9.8877, -1.4944, 0.1500, 2.5]
    goal: [9.8877, 1.4944, 0.1500, 0.0]
    Q:  [0.5, 0.5, 0.0, 1.0]
    R:  [2.0, 1.0]
    Qf: [20.0, 20.0, 0.0, 5.0]
  - name: robot5
    dynamics: unicycle
    x0:   [-3.1798, -9.4810, 1.2472, 2.5]
    goal: [3.1798, 9.4810, 1.2472, 0.0]
    Q:  [0.5, 0.5, 0.0, 1.0]
    R:  [2.0, 1.0]
    Qf: [20.0, 20.0, 0.0, 5.0]
  - name: robot6
    dynamics: unicycle
    x0:   [6.9871, -7.1540, 2.3444, 2.5]
    goal: [-6.9871, 7.1540, 2.3444, 0.0]
    Q:  [0.5, 0.5, 0.0, 1.0]
    R:  [2.0, 1.0]
    Qf: [20.0, 20.0, 0.0, 5.0]
couplings:
  - type: proximity
    agents: all
    d_prox: 2.0
    weight: 100.0
