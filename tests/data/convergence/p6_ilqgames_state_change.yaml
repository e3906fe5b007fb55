name: p6_ilqgames_state_change
dt: 0.1
horizon: 50
integrator: rk4
agents:
- name: a0
  dynamics: bicycle
  x0: [0.20117654744545482, 7.985963381305173, -1.5345932549288623, 1.7251748164441905]
  goal: [0.7783771282279026, -7.9504850277854695, -1.5345932549288623, 1.7251748164441905]
  Q: [0.5, 1.0, 0.0, 1.0]
  R: [5.0, 1.0]
  Qf: [20.0, 20.0, 0.0, 5.0]
  params: {wheelbase: 2.7}
- name: a1
  dynamics: unicycle
  x0: [-4.850110639203322, 5.6544389017129495, -0.9307094382753783, 1.7251748164441905]
  goal: [4.027530781166695, -6.2669967538265725, -0.9307094382753783, 0.0]
  Q: [0.5, 0.5, 0.0, 1.0]
  R: [5.0, 1.0]
  Qf: [5.0, 5.0, 0.0, 5.0]
- name: a2
  dynamics: double_integrator
  x0: [-7.339761044712166, -3.697304209770179, 1.3572975286918374, 1.0648810102073738]
  goal: [5.33780204080161, 6.249001519144692, 0.0, 0.0]
  Q: [1.0, 0.5, 0.1, 0.1]
  R: [2.0, 2.0]
  Qf: [10.0, 10.0, 1.0, 1.0]
- name: a3
  dynamics: bicycle
  x0: [-0.09566847230274453, -8.052993269194976, 1.6001932650801833, 1.7251748164441905]
  goal: [-0.5686971361800874, 8.03345732655579, 1.6001932650801833, 1.7251748164441905]
  Q: [1.0, 1.0, 0.0, 1.0]
  R: [20.0, 1.0]
  Qf: [5.0, 5.0, 0.0, 10.0]
  params: {wheelbase: 2.7}
- name: a4
  dynamics: double_integrator
  x0: [7.016674917479074, -0.3961527888859367, -1.7250155784160988, -0.02343931558340357]
  goal: [-7.003320638397516, -0.586654894735812, 0.0, 0.0]
  Q: [0.5, 0.5, 0.1, 0.1]
  R: [0.5, 0.5]
  Qf: [10.0, 10.0, 1.0, 1.0]
couplings:
- type: proximity
  agents: [a0, a1]
  d_prox: 1.5
  weight: {a0: 20.0, a1: 4.0}
- type: proximity
  agents: [a0, a2]
  d_prox: 1.5
  weight: {a0: 200.0, a2: 400.0}
- type: proximity
  agents: [a0, a3]
  d_prox: 1.5
  weight: {a0: 20.0, a3: 4.0}
- type: proximity
  agents: [a0, a4]
  d_prox: 1.5
  weight: {a0: 50.0, a4: 150.0}
- type: proximity
  agents: [a1, a2]
  d_prox: 1.5
  weight: {a1: 100.0, a2: 50.0}
- type: proximity
  agents: [a1, a3]
  d_prox: 1.5
  weight: {a1: 20.0, a3: 4.0}
- type: proximity
  agents: [a1, a4]
  d_prox: 1.5
  weight: {a1: 200.0, a4: 100.0}
- type: proximity
  agents: [a2, a3]
  d_prox: 1.5
  weight: {a2: 50.0, a3: 100.0}
- type: proximity
  agents: [a2, a4]
  d_prox: 1.5
  weight: {a2: 200.0, a4: 600.0}
- type: proximity
  agents: [a3, a4]
  d_prox: 1.5
  weight: {a3: 200.0, a4: 100.0}
