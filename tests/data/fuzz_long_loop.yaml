# A spec whose closed loop repeats only after more than 500 steps (issue 16): three robots
# patrol round trips of 14, 18 and 22 steps in three groups, so the joint state repeats only
# every lcm(14, 18, 22) = 1386 steps; two of them answer a sensor (a battery, an alarm).
# Fuzzing it with the defaults must still conclude (per-part lassos, docs/theory.md).
version: 1
name: fuzz-long-loop
workspace: {grid: {size: [12, 12]}}
robots:
  r1: {start: [0, 0], motion: 4, layer: ground}
  r2: {start: [11, 0], motion: 4, layer: air}
  r3: {start: [0, 11], motion: 4, layer: sea}
propositions:
  a1: {cells: [[0, 0]], robots: [r1]}
  a2: {cells: [[0, 7]], robots: [r1]}
  dock: {cells: [[2, 2]], robots: [r1]}
  b1: {cells: [[11, 0]], robots: [r2]}
  b2: {cells: [[11, 9]], robots: [r2]}
  gate: {cells: [[8, 3]], robots: [r2]}
  c1: {cells: [[0, 11]], robots: [r3]}
  c2: {cells: [[11, 11]], robots: [r3]}
sensors:
  low: false
  alarm: false
queries:
  - {name: patrol1, when: "!low", then: "F a1 & F a2"}
  - {name: charge1, when: "low", then: "F dock"}
  - {name: patrol2, when: "!alarm", then: "F b1 & F b2"}
  - {name: guard2, when: "alarm", then: "F gate"}
  - {name: patrol3, when: "true", then: "F c1 & F c2"}
environment:
  low:
    normal: false
    response: [{prop: dock, robots: [r1], stay: 2}]
  alarm:
    normal: false
    response: [{prop: gate, stay: 1}]
