# Acceptance-suite spec that `ltlreact check` rejects as unsatisfiable: phi
# asks r1 to visit p and never to be there.
version: 1
name: acceptance-unsat
workspace: {grid: {size: [3, 3]}}
robots:
  r1: {start: [0, 0]}
propositions:
  p: {cells: [[2, 2]], robots: [r1]}
sensors: {s: true}
queries:
  - {name: q1, when: s, then: "F p & G !p"}
