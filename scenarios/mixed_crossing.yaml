# A street crossing with mixed dynamics: a car (kinematic bicycle) and a
# delivery robot (unicycle) drive east and west while two pedestrians
# (double integrators) cross; the walkers keep a wider berth from the car
# (3 m) than from the robot (1.5 m). A full-matrix Q shows that format.
name: mixed_crossing
dt: 0.1
horizon: 60
integrator: rk4
agents:
  - name: car
    dynamics: bicycle
    params: {wheelbase: 2.7}
    x0:   [-12.0, -1.5, 0.0, 4.0]
    goal: [ 12.0, -1.5, 0.0, 0.0]
    Q:  [0.2, 2.0, 1.0, 1.0]
    R:  [20.0, 1.0]
    Qf: [5.0, 10.0, 5.0, 2.0]
    # pilqr mpc --noise-model input: a tenth of --noise on the steering (rad),
    # all of it on the acceleration (m/s^2); docs/mpc.md, "Noise per entry".
    noise_scale: {input: [0.1, 1.0]}
  - name: robot
    dynamics: unicycle
    x0:   [10.0, 1.5, 3.1416, 2.0]
    goal: [-8.0, 1.5, 3.1416, 0.0]
    Q:  [0.5, 1.0, 0.0, 1.0]
    R:  [1.0, 1.0]
    Qf: [5.0, 5.0, 0.0, 2.0]
  - name: walker_south
    dynamics: double_integrator
    x0:   [0.5, -5.0, 0.0, 1.4]
    goal: [0.5,  5.0, 0.0, 0.0]
    Q:  [[1.0, 0.2, 0.0, 0.0],
         [0.2, 1.0, 0.0, 0.0],
         [0.0, 0.0, 1.0, 0.0],
         [0.0, 0.0, 0.0, 1.0]]
    R:  [2.0, 2.0]
    Qf: [5.0, 5.0, 1.0, 1.0]
  - name: walker_north
    dynamics: double_integrator
    x0:   [-0.5,  5.0, 0.0, -1.4]
    goal: [-0.5, -5.0, 0.0, 0.0]
    Q:  [1.0, 1.0, 1.0, 1.0]
    R:  [2.0, 2.0]
    Qf: [5.0, 5.0, 1.0, 1.0]
couplings:
  - type: proximity
    agents: [car, robot]
    d_prox: 3.0
    weight: 100.0
  - type: proximity
    agents: [car, walker_south, walker_north]
    d_prox: 3.0
    weight: 150.0
  - type: proximity
    agents: [robot, walker_south, walker_north]
    d_prox: 1.5
    weight: 100.0
