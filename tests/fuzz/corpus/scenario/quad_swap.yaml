# The paper's first Crazyflie experiment: two quadcopters at the same height
# swap places. Kinematic 6D model, dt 0.2 s; receding horizon 1 s (5 steps).
name: quad_swap
dt: 0.2
horizon: 25
integrator: rk4
agents:
  - name: cf1
    dynamics: quadrotor6d
    x0:   [0.0, 1.0, 2.0, 0.0, 0.0, 0.0]
    goal: [1.5, 0.0, 2.0, 0.0, 0.0, 0.0]
    Q:  [1.0, 1.0, 0.2, 1.0, 1.0, 1.0]   # altitude changes are cheap
    R:  [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
    Qf: [10.0, 10.0, 10.0, 5.0, 5.0, 5.0]
  - name: cf2
    dynamics: quadrotor6d
    x0:   [1.5, 0.0, 2.0, 0.0, 0.0, 0.0]
    goal: [0.0, 1.0, 2.0, 0.0, 0.0, 0.0]
    Q:  [1.0, 1.0, 0.2, 1.0, 1.0, 1.0]   # altitude changes are cheap
    R:  [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
    Qf: [10.0, 10.0, 10.0, 5.0, 5.0, 5.0]
couplings:
  - type: proximity
    agents: all
    d_prox: 0.6
    weight: 100.0
mpc:
  horizon_steps: 5     # 1 s
  rate: 20.0           # replans per second, as on the Crazyflies
