# Acceptance-suite spec: a 6x6 grid, two ground robots and one UAV. The UAV
# starts on the cell of a ground robot (other layer: allowed); starts are
# distinct within each layer. Three queries; the UAV's phi has more than 20
# syntax nodes, so Spot's translation of it runs in a limited child process
# of a planner worker (docs/spec-format.md, Limits).
version: 1
name: acceptance-grid6
workspace:
  grid:
    size: [6, 6]
    # first line is the top row y = 5
    map: |
      ......
      .#..#.
      ......
      ..##..
      ......
      ......
robots:
  g1: {start: home1, motion: 4, move_cost: 1, stay_cost: 0, layer: ground}
  g2: {start: home2, motion: 4, move_cost: 1, stay_cost: 0, layer: ground}
  u1: {start: [0, 0], motion: 8, move_cost: 1, stay_cost: 1, layer: air}
propositions:
  home1: {cells: [[0, 0]], robots: [g1]}
  home2: {cells: [[5, 0]], robots: [g2]}
  k1: {cells: [[0, 5]], robots: [g1, g2]}
  k2: {cells: [[5, 5]], robots: [g1, g2]}
  a: {cells: [[0, 3]], robots: [u1]}
  b: {cells: [[5, 3]], robots: [u1]}
  c: {cells: [[3, 5]], robots: [u1]}
  d: {cells: [[2, 0]], robots: [u1]}
sensors:
  alarm: false
  ok: true
queries:
  - {name: patrol, when: "!alarm", then: "F k1 & F k2"}
  - {name: respond, when: "alarm", then: "F home1 & F home2"}
  - {name: survey, when: "ok", then: "F a & F b & F c & F d & G(a -> X(!a U b))"}
environment:
  alarm:
    normal: false
    response: [{prop: home1, robots: [g1], stay: 1}]
events: grid6-events.yaml
