# A one-robot spec whose formula is over 20 syntax nodes, so Spot's translation runs in a
# limited child process: with daemonic planner workers every plan of it failed (issue 13).
name: one-robot-large
workspace: {grid: {size: [5, 5]}}
robots: {r1: {start: [0, 0]}}
propositions:
  a: {cells: [[0, 4]], robots: [r1]}
  b: {cells: [[4, 4]], robots: [r1]}
  c: {cells: [[4, 0]], robots: [r1]}
  d: {cells: [[2, 2]], robots: [r1]}
sensors: {s: true}
queries:
  - {name: q1, when: s, then: "F a & F b & F c & F d & G(a -> X(!a U b))"}
