# Acceptance-suite spec that the closed loop cannot satisfy: phi asks r1 and
# r2 (one layer) to be on the meeting cell at the same step. The planner has
# no collision constraint, so check and plan accept it; the dispatcher keeps
# the robots on distinct cells, so p & q never holds and the monitor finds
# Phi violated on every trace (docs/closed-loop.md, "What the dispatcher
# guarantees"): run exits 1 and fuzz finds a counterexample at once.
version: 1
name: acceptance-meet
workspace: {grid: {size: [4, 3]}}
robots:
  r1: {start: [0, 0]}
  r2: {start: [3, 0]}
propositions:
  p: {cells: [[1, 1]], robots: [r1]}
  q: {cells: [[1, 1]], robots: [r2]}
sensors: {s: true}
queries:
  - {name: meet, when: s, then: "F(p & q)"}
