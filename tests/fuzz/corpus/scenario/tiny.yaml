dt: 0.1
horizon: 5
agents:
  - {name: a, dynamics: unicycle, x0: [0, 0, 0, 1], goal: [1, 0, 0, 1], Q: [1, 1, 0, 1], R: [1, 1]}
  - {name: b, dynamics: double_integrator, x0: [1, 0, -1, 0], goal: [0, 0, -1, 0], Q: [1, 1, 1, 1], R: [1, 1]}
couplings:
  - {type: proximity, agents: all, d_prox: 1.0, weight: {a: 10, b: 5}}
