name: n1_ilqgames_maxit_certified
dt: 0.1
horizon: 30
integrator: rk4
agents:
- name: a0
  dynamics: double_integrator
  x0: [5.644092732707815, -5.315129452709519, -1.7162739731006338, 1.2604270503059862]
  goal: [-6.760591139162929, 3.7948374568006287, 0.0, 0.0]
  Q: [1.0, 1.0, 0.1, 0.1]
  R: [1.0, 1.0]
  Qf: [20.0, 20.0, 1.0, 1.0]
- name: a1
  dynamics: bicycle
  x0: [8.869797526912874, 1.9689920959489462, -2.976229531545202, 2.12938317357062]
  goal: [-9.028505262764101, -1.0180033214975763, -2.976229531545202, 2.12938317357062]
  Q: [1.0, 0.5, 0.0, 1.0]
  R: [5.0, 1.0]
  Qf: [10.0, 10.0, 0.0, 2.0]
  params: {wheelbase: 2.0}
- name: a2
  dynamics: bicycle
  x0: [2.7838208339983748, 8.147348286045045, -1.9577480885445735, 2.12938317357062]
  goal: [-3.70349017773264, -7.772586637237464, -1.9577480885445735, 0.0]
  Q: [0.5, 1.0, 0.0, 1.0]
  R: [5.0, 1.0]
  Qf: [20.0, 20.0, 0.0, 5.0]
  params: {wheelbase: 2.0}
- name: a3
  dynamics: bicycle
  x0: [-6.7381640806441965, 4.941121048241767, -0.45871538058618416, 2.12938317357062]
  goal: [8.019335654370586, -2.346867711142266, -0.45871538058618416, 0.0]
  Q: [1.0, 0.5, 0.0, 1.0]
  R: [20.0, 1.0]
  Qf: [5.0, 5.0, 0.0, 5.0]
  params: {wheelbase: 2.5}
- name: a4
  dynamics: unicycle
  x0: [-8.084153879752476, -2.2003301803998867, 0.1910892050194311, 2.12938317357062]
  goal: [8.321514734394558, 0.973339293129515, 0.1910892050194311, 0.0]
  Q: [0.5, 1.0, 0.0, 1.0]
  R: [2.0, 1.0]
  Qf: [5.0, 5.0, 0.0, 2.0]
- name: a5
  dynamics: bicycle
  x0: [-1.6244455084463967, -9.006738241684754, 1.3605426749233005, 2.12938317357062]
  goal: [2.1938362285881783, 8.885225915319893, 1.3605426749233005, 2.12938317357062]
  Q: [0.5, 1.0, 0.0, 1.0]
  R: [20.0, 1.0]
  Qf: [10.0, 10.0, 0.0, 5.0]
  params: {wheelbase: 2.5}
couplings:
- type: proximity
  agents: [a0, a1]
  d_prox: 1.5
  weight: {a0: 20.0, a1: 40.0}
- type: proximity
  agents: [a0, a2]
  d_prox: 1.5
  weight: {a0: 200.0, a2: 100.0}
- type: proximity
  agents: [a0, a3]
  d_prox: 1.5
  weight: {a0: 20.0, a3: 60.0}
- type: proximity
  agents: [a0, a4]
  d_prox: 1.5
  weight: {a0: 200.0, a4: 600.0}
- type: proximity
  agents: [a0, a5]
  d_prox: 1.5
  weight: {a0: 20.0, a5: 40.0}
- type: proximity
  agents: [a1, a2]
  d_prox: 1.5
  weight: {a1: 20.0, a2: 40.0}
- type: proximity
  agents: [a1, a3]
  d_prox: 1.5
  weight: {a1: 20.0, a3: 4.0}
- type: proximity
  agents: [a1, a4]
  d_prox: 1.5
  weight: {a1: 200.0, a4: 40.0}
- type: proximity
  agents: [a1, a5]
  d_prox: 1.5
  weight: {a1: 100.0, a5: 50.0}
- type: proximity
  agents: [a2, a3]
  d_prox: 1.5
  weight: {a2: 200.0, a3: 600.0}
- type: proximity
  agents: [a2, a4]
  d_prox: 1.5
  weight: {a2: 200.0, a4: 40.0}
- type: proximity
  agents: [a2, a5]
  d_prox: 1.5
  weight: {a2: 20.0, a5: 60.0}
- type: proximity
  agents: [a3, a4]
  d_prox: 1.5
  weight: {a3: 20.0, a4: 60.0}
- type: proximity
  agents: [a3, a5]
  d_prox: 1.5
  weight: {a3: 50.0, a5: 150.0}
- type: proximity
  agents: [a4, a5]
  d_prox: 1.5
  weight: {a4: 100.0, a5: 20.0}
