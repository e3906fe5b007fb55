# An unprotected left turn at a 4-way intersection of two 2-lane roads
# (lanes 3.5 m wide, right-hand traffic, the box is [-3.5, 3.5]^2): `ego`
# comes from the south and turns left into the westbound lane, `oncoming`
# comes from the north and goes straight, and `pedestrian` walks north on the
# crosswalk across the west leg, the road `ego` turns into. The cars are
# kinematic bicycles (4.5 x 1.8 m); each keeps its route's lane, the road's
# edges (hard, and softly 0.3 m inside them) and |a|, |a_lat| <= 3 m/s^2.
# `oncoming` has the right of way: slowing down costs it eight times what it
# costs `ego` (the lanes' weight_speed), so at the equilibrium `ego` waits
# for it in the box, then turns behind the pedestrian.
# Goals are regions: `ego` is done when it is in the westbound lane (only its
# goal's y is weighed), `oncoming` only keeps its lane (x), `pedestrian`
# stops on the far kerb (y = 5).
name: left_turn_pedestrian
dt: 0.1
horizon: 80
integrator: rk4
map:
  lanes:
    - {id: 1, centre: [[1.75, -40], [1.75, -3.5]], width: 3.5, successors: [2, 8], speed_limit: 8.3}   # south leg, northbound
    - id: 2                                                  # left turn: a quarter circle about the box's corner (-3.5, -3.5)
      centre: [[1.75, -3.5], [1.571, -2.141], [1.047, -0.875], [0.212, 0.212], [-0.875, 1.047], [-2.141, 1.571], [-3.5, 1.75]]
      width: 3.5
      successors: [3]
    - {id: 3, centre: [[-3.5, 1.75], [-50, 1.75]], width: 3.5, speed_limit: 8.3}    # west leg, westbound
    - {id: 4, centre: [[-1.75, 40], [-1.75, 3.5]], width: 3.5, successors: [5], speed_limit: 8.3}    # north leg, southbound
    - {id: 5, centre: [[-1.75, 3.5], [-1.75, -3.5]], width: 3.5, successors: [6]}    # straight through, southbound
    - {id: 6, centre: [[-1.75, -3.5], [-1.75, -50]], width: 3.5, speed_limit: 8.3}  # south leg, southbound
    - {id: 7, centre: [[-6.0, -6.0], [-6.0, 6.0]], width: 3.0}                        # the crosswalk on the west leg
    - {id: 8, centre: [[1.75, -3.5], [1.75, 3.5]], width: 3.5, successors: [9]}      # straight through, northbound
    - {id: 9, centre: [[1.75, 3.5], [1.75, 40]], width: 3.5, speed_limit: 8.3}       # north leg, northbound
    - {id: 10, centre: [[40, 1.75], [3.5, 1.75]], width: 3.5, successors: [11], speed_limit: 8.3}   # east leg, westbound
    - {id: 11, centre: [[3.5, 1.75], [-3.5, 1.75]], width: 3.5, successors: [3]}     # straight through, westbound
    - {id: 12, centre: [[-40, -1.75], [-3.5, -1.75]], width: 3.5, successors: [13], speed_limit: 8.3}  # west leg, eastbound
    - {id: 13, centre: [[-3.5, -1.75], [3.5, -1.75]], width: 3.5, successors: [14]}  # straight through, eastbound
    - {id: 14, centre: [[3.5, -1.75], [40, -1.75]], width: 3.5, speed_limit: 8.3}    # east leg, eastbound
agents:
  - name: ego
    dynamics: bicycle
    params: {wheelbase: 2.7}
    x0:   [1.75, -14.0, 1.5708, 4.5]
    goal: [0.0, 1.75, 0.0, 0.0]          # the westbound lane: only y is weighed
    Q:  [0.0, 0.0, 0.0, 0.0]
    R:  [4.0, 1.0]
    Qf: [0.0, 0.001, 0.0, 0.0]
    u_min: [-0.6, -4.0]                  # steering rad, acceleration m/s^2
    u_max: [ 0.6,  3.0]
    x_min: [-.inf, -.inf, -.inf, 0.0]    # no reversing
    route: [1, 2, 3]
    costs:
      - {type: lane, nominal_speed: 4.5, weight_lateral: 2, weight_heading: 4, weight_speed: 0.5}
      - {type: road, length: 4.5, width: 1.8, margin: 0.3, weight: 100}
      - {type: acceleration_limits, longitudinal_max: 3, lateral_max: 3, speed_min: 0, weight: 20}
  - name: oncoming
    dynamics: bicycle
    params: {wheelbase: 2.7}
    x0:   [-1.75, 26.0, -1.5708, 6.0]
    goal: [-1.75, 0.0, 0.0, 0.0]         # its lane: only x is weighed
    Q:  [0.1, 0.0, 0.0, 0.0]
    R:  [4.0, 1.0]
    u_min: [-0.6, -4.0]
    u_max: [ 0.6,  3.0]
    x_min: [-.inf, -.inf, -.inf, 0.0]
    route: [4, 5, 6]
    costs:
      - {type: lane, nominal_speed: 6.0, weight_lateral: 2, weight_heading: 4, weight_speed: 4}
      - {type: road, length: 4.5, width: 1.8, margin: 0.3, weight: 100}
      - {type: acceleration_limits, longitudinal_max: 3, lateral_max: 3, speed_min: 0, weight: 20}
  - name: pedestrian
    dynamics: unicycle
    x0:   [-6.0, -5.0, 1.5708, 1.2]
    goal: [-6.0, 5.0, 1.5708, 0.0]       # the far kerb, at rest: y (and the speed) weighed
    Q:  [0.0, 0.5, 0.0, 3.0]
    R:  [1.0, 2.0]
    Qf: [0.0, 20.0, 0.0, 10.0]
    u_min: [-2.0, -2.0]                  # turn rate rad/s, acceleration m/s^2
    u_max: [ 2.0,  1.0]
    route: [7]
    costs:
      - {type: lane, nominal_speed: 1.4, weight_lateral: 1, weight_heading: 1, weight_speed: 0}
      - {type: road, width: 0.6, margin: 0.2, weight: 100}
      - {type: soft_bound, state: 3, min: 0.0, max: 1.5, weight: 100}   # walking speed, forwards
couplings:
  - {type: footprint_proximity, agents: [ego, oncoming], length: 4.5, width: 1.8, d_prox: 1.0, weight: 200}
  - {type: footprint_proximity, agents: [ego, pedestrian], length: [4.5, 0.5], width: [1.8, 0.5], d_prox: 1.5, weight: 200}
  - {type: footprint_proximity, agents: [oncoming, pedestrian], length: [4.5, 0.5], width: [1.8, 0.5], d_prox: 1.5, weight: 200}
constraints:
  - {type: road, agents: [ego, oncoming], length: 4.5, width: 1.8}
  - {type: road, agents: [pedestrian], width: 0.6}
solver:
  max_iterations: 200
mpc:
  horizon_steps: 30
