name: asym37_ilqgames_maxit_certified
dt: 0.1
horizon: 50
integrator: rk4
agents:
- name: a0
  dynamics: double_integrator
  x0: [4.4399252037049175, -7.352467296756738, -1.1364026515355337, 2.1256640946383407]
  goal: [-3.6478664989648673, 7.775910311346273, 0.0, 0.0]
  Q: [0.5, 2.0, 0.1, 0.1]
  R: [0.5, 0.5]
  Qf: [20.0, 20.0, 1.0, 1.0]
- name: a1
  dynamics: bicycle
  x0: [7.540049891564765, 0.22673164844335367, -3.0383514271403125, 2.410364874796268]
  goal: [-7.426369280456617, -1.323933124437156, -3.0383514271403125, 2.410364874796268]
  Q: [0.5, 0.5, 0.0, 1.0]
  R: [20.0, 1.0]
  Qf: [5.0, 5.0, 0.0, 10.0]
  params: {wheelbase: 2.0}
- name: a2
  dynamics: double_integrator
  x0: [3.3284802445229356, 7.15502644353764, -1.121574966805437, -2.133524882321978]
  goal: [-4.0067469465220205, -6.798467698859708, 0.0, 0.0]
  Q: [2.0, 2.0, 0.1, 0.1]
  R: [0.5, 0.5]
  Qf: [5.0, 5.0, 1.0, 1.0]
- name: a3
  dynamics: double_integrator
  x0: [-5.417775024523427, 6.17527107170025, 1.894076983765774, -1.4907485399021443]
  goal: [7.275430677760077, -3.8150186734058487, 0.0, 0.0]
  Q: [1.0, 1.0, 0.1, 0.1]
  R: [0.5, 0.5]
  Qf: [20.0, 20.0, 1.0, 1.0]
- name: a4
  dynamics: bicycle
  x0: [-8.345505310667704, -3.3783934263470323, 0.22106212767601766, 2.410364874796268]
  goal: [8.98852258300295, 0.5171680659260112, 0.22106212767601766, 0.0]
  Q: [0.5, 0.5, 0.0, 1.0]
  R: [20.0, 1.0]
  Qf: [20.0, 20.0, 0.0, 10.0]
  params: {wheelbase: 2.7}
- name: a5
  dynamics: double_integrator
  x0: [-5.968923225827584, -5.1822227386939765, 1.905042833916652, 1.476709392735903]
  goal: [6.506748923823428, 4.488395641159938, 0.0, 0.0]
  Q: [0.5, 2.0, 0.1, 0.1]
  R: [1.0, 1.0]
  Qf: [20.0, 20.0, 1.0, 1.0]
couplings:
- type: proximity
  agents: [a0, a1]
  d_prox: 2.4
  weight: {a0: 20.0, a1: 40.0}
- type: proximity
  agents: [a0, a2]
  d_prox: 2.4
  weight: {a0: 100.0, a2: 50.0}
- type: proximity
  agents: [a0, a3]
  d_prox: 2.4
  weight: {a0: 200.0, a3: 100.0}
- type: proximity
  agents: [a0, a4]
  d_prox: 2.4
  weight: {a0: 50.0, a4: 100.0}
- type: proximity
  agents: [a0, a5]
  d_prox: 2.4
  weight: {a0: 20.0, a5: 60.0}
- type: proximity
  agents: [a1, a2]
  d_prox: 2.4
  weight: {a1: 200.0, a2: 40.0}
- type: proximity
  agents: [a1, a3]
  d_prox: 2.4
  weight: {a1: 20.0, a3: 40.0}
- type: proximity
  agents: [a1, a4]
  d_prox: 2.4
  weight: {a1: 50.0, a4: 10.0}
- type: proximity
  agents: [a1, a5]
  d_prox: 2.4
  weight: {a1: 200.0, a5: 100.0}
- type: proximity
  agents: [a2, a3]
  d_prox: 2.4
  weight: {a2: 100.0, a3: 200.0}
- type: proximity
  agents: [a2, a4]
  d_prox: 2.4
  weight: {a2: 20.0, a4: 4.0}
- type: proximity
  agents: [a2, a5]
  d_prox: 2.4
  weight: {a2: 50.0, a5: 10.0}
- type: proximity
  agents: [a3, a4]
  d_prox: 2.4
  weight: {a3: 50.0, a4: 25.0}
- type: proximity
  agents: [a3, a5]
  d_prox: 2.4
  weight: {a3: 100.0, a5: 300.0}
- type: proximity
  agents: [a4, a5]
  d_prox: 2.4
  weight: {a4: 20.0, a5: 10.0}
