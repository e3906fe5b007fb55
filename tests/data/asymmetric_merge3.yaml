# Not a potential game: each driver weighs the others differently (a cautious
# truck, an assertive car, a middling bicycle). For `bench montecarlo`.
name: asymmetric_merge3
dt: 0.1
horizon: 40
agents:
  - name: truck
    dynamics: unicycle
    x0:   [-7.0, 0.5, 0.0, 2.0]
    goal: [7.0, 0.0, 0.0, 2.0]
    Q:  [0.5, 1.0, 0.0, 1.0]
    R:  [2.0, 1.0]
  - name: car
    dynamics: unicycle
    x0:   [-6.0, -3.0, 0.5, 2.0]
    goal: [7.0, 0.0, 0.0, 2.0]
    Q:  [0.5, 1.0, 0.0, 1.0]
    R:  [1.0, 1.0]
  - name: cyclist
    dynamics: double_integrator
    x0:   [0.0, -6.0, 0.0, 1.5]
    goal: [0.0, 6.0, 0.0, 1.5]
    Q:  [1.0, 0.2, 0.5, 0.5]
    R:  [1.0, 1.0]
couplings:
  - type: proximity
    agents: all
    d_prox: 2.0
    weight: {truck: 150.0, car: 40.0, cyclist: 90.0}
solver:
  max_iterations: 60
  tolerance: 1.0e-6
