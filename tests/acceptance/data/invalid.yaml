# Acceptance-suite spec that `ltlreact check` rejects: r1's key 'motoin' is
# a typo of 'motion', and phi names an undeclared proposition.
version: 1
name: acceptance-invalid
workspace: {grid: {size: [3, 3]}}
robots:
  r1: {start: [0, 0], motoin: 4}
propositions:
  p: {cells: [[2, 2]], robots: [r1]}
sensors: {s: true}
queries:
  - {name: q1, when: s, then: "F p & F nowhere"}
