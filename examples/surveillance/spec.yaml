# Persistent surveillance: the case study of Sec. II-D / IV-A and Table I of
# Singh & Saha, "An Online Planning Framework for Multi-Robot Systems with LTL
# Specification".
#
# RECONSTRUCTED: Fig. 1b (the 11x11 grid) is not available, so the obstacle
# layout and the cells of p1..p10 below are a plausible layout made up from the
# text: four UGV patrol points p1..p4 near the corners, three UAV patrol points
# p5..p7, charging pads p8 (r1), p9 (r2), p10 (r3), and the open corners (0,10)
# and (10,0) as the intruder's entry/exit points. Everything else (robots,
# motions, costs, Pi^i, sensors, queries) is as in the paper. The stay counts
# of the environment responses (3 steps to charge, 1 to follow) are assumptions.
version: 1
name: persistent-surveillance
workspace:
  grid:
    size: [11, 11]
    # first line is the top row y = 10; '#' is an obstacle
    map: |
      ...........
      .##...##...
      .##...##...
      ...........
      ....###....
      ....###....
      ....###....
      ...........
      ..##...##..
      ..##...##..
      ...........
robots:
  r1: {start: p8, motion: 4, move_cost: 1, stay_cost: 0, layer: ground}   # UGV
  r2: {start: p9, motion: 4, move_cost: 1, stay_cost: 0, layer: ground}   # UGV
  r3: {start: p10, motion: 8, move_cost: 1, stay_cost: 1, layer: air}    # UAV
propositions:
  # patrolling points of the UGVs
  p1: {cells: [[3, 9]], robots: [r1, r2]}
  p2: {cells: [[9, 9]], robots: [r1, r2]}
  p3: {cells: [[9, 1]], robots: [r1, r2]}
  p4: {cells: [[1, 1]], robots: [r1, r2]}
  # patrolling points of the UAV
  p5: {cells: [[5, 9]], robots: [r3]}
  p6: {cells: [[2, 5]], robots: [r3]}
  p7: {cells: [[8, 5]], robots: [r3]}
  # charging locations
  p8: {cells: [[4, 0]], robots: [r1]}
  p9: {cells: [[6, 0]], robots: [r2]}
  p10: {cells: [[5, 3]], robots: [r3]}
  # next to where the intruder was last seen
  follow: {near_sensor: intrusion, robots: [r1, r2]}
sensors:
  b1: true          # battery of r1 is fine
  b2: true
  b3: true
  intrusion: false  # an intruder is seen (with its cell) by the UAV
queries:
  - {name: phi1, when: "(b1 & b2) | ((b1 | b2) & !intrusion)", then: "F p1 & F p2 & F p3 & F p4"}
  - {name: phi2, when: "b3", then: "F p5 & F p6 & F p7"}
  - {name: phi3, when: "(b1 | b2) & intrusion", then: "F follow"}
  - {name: phi4, when: "!b1", then: "F p8"}
  - {name: phi5, when: "!b2", then: "F p9"}
  - {name: phi6, when: "!b3", then: "F p10"}
environment:
  b1:
    normal: true
    response: [{prop: p8, robots: [r1], stay: 3}]   # r1 charges at p8
  b2:
    normal: true
    response: [{prop: p9, robots: [r2], stay: 3}]
  b3:
    normal: true
    response: [{prop: p10, robots: [r3], stay: 3}]
  intrusion:
    normal: false
    response: [{prop: follow, stay: 1}]             # a UGV reaches the intruder
    location:
      entries: [[0, 10], [10, 0]]                   # the open corners of Fig. 1b
      moves: 4
events: events.yaml
