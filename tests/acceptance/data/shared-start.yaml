# Acceptance-suite spec that `ltlreact check` rejects: the ground robots
# alpha and beta start on one cell (the UAV over them is allowed).
version: 1
name: acceptance-shared-start
workspace: {grid: {size: [4, 4]}}
robots:
  alpha: {start: [1, 1], layer: ground}
  beta: {start: [1, 1], layer: ground}
  drone: {start: [1, 1], motion: 8, layer: air}
propositions:
  p: {cells: [[3, 3]], robots: [alpha, beta]}
  q: {cells: [[0, 3]], robots: [drone]}
sensors: {s: true}
queries:
  - {name: q1, when: s, then: "F p"}
  - {name: q2, when: s, then: "F q"}
