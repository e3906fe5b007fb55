name: p4_constrained_3agents
dt: 0.1
horizon: 30
integrator: euler
agents:
- name: a0
  dynamics: bicycle
  x0: [4.731261261751239, 5.637876361155969, -2.349103983643887, 1.6482535447815247]
  goal: [-5.570217649837756, -4.810733657568785, -2.349103983643887, 0.0]
  Q: [0.5, 1.0, 0.0, 1.0]
  R: [20.0, 1.0]
  Qf: [10.0, 10.0, 0.0, 2.0]
  params: {wheelbase: 2.5}
  x_min: [-.inf, -.inf, -.inf, 0.0]
  x_max: [.inf, .inf, .inf, 4.0]
- name: a1
  dynamics: unicycle
  x0: [-6.0340644780326045, -0.2273757135569918, 0.1818395707589715, 1.6482535447815247]
  goal: [5.720284008626148, 1.933904005070159, 0.1818395707589715, 1.6482535447815247]
  Q: [0.5, 0.5, 0.0, 1.0]
  R: [5.0, 1.0]
  Qf: [5.0, 5.0, 0.0, 2.0]
  x_min: [-.inf, -.inf, -.inf, 0.0]
  x_max: [.inf, .inf, .inf, 4.0]
- name: a2
  dynamics: double_integrator
  x0: [2.252877383379631, -5.4753980356773155, -0.40531069739408315, 1.5976429471138989]
  goal: [-0.6297280466930137, 5.887179523409377, 0.0, 0.0]
  Q: [0.5, 2.0, 0.1, 0.1]
  R: [0.5, 0.5]
  Qf: [5.0, 5.0, 1.0, 1.0]
  x_min: [-.inf, -.inf, -3.0, -3.0]
  x_max: [.inf, .inf, 3.0, 3.0]
couplings:
- type: proximity
  agents: [a0, a1]
  d_prox: 1.5
  weight: 100.0
- type: proximity
  agents: [a0, a2]
  d_prox: 1.5
  weight: 20.0
- type: proximity
  agents: [a1, a2]
  d_prox: 1.5
  weight: 100.0
constraints:
- {type: min_distance, agents: all, distance: 1.006}
- type: obstacle
  center: [-0.37727052631724, -0.6531962225024615]
  radius: 0.7362336051352818
  agents: all
