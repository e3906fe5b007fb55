name: p7_ilqgames_feedback_6unicycles
dt: 0.1
horizon: 50
integrator: euler
agents:
- name: a0
  dynamics: unicycle
  x0: [3.4970513778380994, -2.9762120991995835, 2.386953249079612, 1.4972358764006835]
  goal: [-3.1855765352079235, 3.307462613090891, 2.386953249079612, 1.4972358764006835]
  Q: [1.0, 0.5, 0.0, 1.0]
  R: [5.0, 1.0]
  Qf: [20.0, 20.0, 0.0, 5.0]
- name: a1
  dynamics: unicycle
  x0: [4.379393791521114, -1.5108216275373894, 2.6124359007808926, 1.4972358764006835]
  goal: [-3.464129389213242, 3.075951811429674, 2.6124359007808926, 0.0]
  Q: [1.0, 1.0, 0.0, 1.0]
  R: [2.0, 1.0]
  Qf: [5.0, 5.0, 0.0, 5.0]
- name: a2
  dynamics: unicycle
  x0: [2.947843269067955, 4.860603986350563, -2.3056242381091243, 1.4972358764006835]
  goal: [-4.53812633187506, -3.423545011688682, -2.3056242381091243, 1.4972358764006835]
  Q: [0.5, 0.5, 0.0, 1.0]
  R: [2.0, 1.0]
  Qf: [5.0, 5.0, 0.0, 10.0]
- name: a3
  dynamics: unicycle
  x0: [-4.373234349706632, 3.5854692799196552, -0.5602981420408173, 1.4972358764006835]
  goal: [5.1312072994432265, -2.3772842246652193, -0.5602981420408173, 0.0]
  Q: [0.5, 1.0, 0.0, 1.0]
  R: [2.0, 1.0]
  Qf: [20.0, 20.0, 0.0, 10.0]
- name: a4
  dynamics: unicycle
  x0: [-5.028228535231873, 0.07440909697683724, 0.11795653022399713, 1.4972358764006835]
  goal: [4.871561622135578, 1.2476002075860504, 0.11795653022399713, 0.0]
  Q: [0.5, 1.0, 0.0, 1.0]
  R: [5.0, 1.0]
  Qf: [20.0, 20.0, 0.0, 5.0]
- name: a5
  dynamics: unicycle
  x0: [-3.554268729326264, -4.356489932555461, 0.8470261351766255, 1.4972358764006835]
  goal: [3.886463492574712, 4.062909333668128, 0.8470261351766255, 1.4972358764006835]
  Q: [1.0, 1.0, 0.0, 1.0]
  R: [5.0, 1.0]
  Qf: [5.0, 5.0, 0.0, 2.0]
couplings:
- type: proximity
  agents: [a0, a1]
  d_prox: 2.4
  weight: 20.0
- type: proximity
  agents: [a0, a2]
  d_prox: 2.4
  weight: 200.0
- type: proximity
  agents: [a0, a3]
  d_prox: 2.4
  weight: 200.0
- type: proximity
  agents: [a0, a4]
  d_prox: 2.4
  weight: 100.0
- type: proximity
  agents: [a0, a5]
  d_prox: 2.4
  weight: 200.0
- type: proximity
  agents: [a1, a2]
  d_prox: 2.4
  weight: 100.0
- type: proximity
  agents: [a1, a3]
  d_prox: 2.4
  weight: 100.0
- type: proximity
  agents: [a1, a4]
  d_prox: 2.4
  weight: 50.0
- type: proximity
  agents: [a1, a5]
  d_prox: 2.4
  weight: 50.0
- type: proximity
  agents: [a2, a3]
  d_prox: 2.4
  weight: 50.0
- type: proximity
  agents: [a2, a4]
  d_prox: 2.4
  weight: 100.0
- type: proximity
  agents: [a2, a5]
  d_prox: 2.4
  weight: 200.0
- type: proximity
  agents: [a3, a4]
  d_prox: 2.4
  weight: 50.0
- type: proximity
  agents: [a3, a5]
  d_prox: 2.4
  weight: 50.0
- type: proximity
  agents: [a4, a5]
  d_prox: 2.4
  weight: 200.0
