name: p5_ilqgames_cold_2bicycles
dt: 0.1
horizon: 30
integrator: rk4
agents:
- name: a0
  dynamics: bicycle
  x0: [4.791866195881959e-07, 8.065435116213827, -1.5707963565010834, 2.0]
  goal: [-4.938654185718574e-16, -8.06543435896302, -1.5707963565010834, 0.0]
  Q: [1.0, 0.5, 0.0, 1.0]
  R: [20.0, 1.0]
  Qf: [20.0, 20.0, 0.0, 10.0]
  params: {wheelbase: 2.7}
- name: a1
  dynamics: bicycle
  x0: [5.851535467821761e-07, -8.065435199648118, 1.5707963630702841, 2.0]
  goal: [1.4815962557155721e-15, 8.06543435896302, 1.5707963630702841, 0.0]
  Q: [1.0, 0.5, 0.0, 1.0]
  R: [20.0, 1.0]
  Qf: [20.0, 20.0, 0.0, 10.0]
  params: {wheelbase: 2.0}
couplings:
- type: proximity
  agents: [a0, a1]
  d_prox: 2.0
  weight: {a0: 20.0, a1: 4.0}
