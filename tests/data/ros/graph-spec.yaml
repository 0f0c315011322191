# A two-node graph workspace: bags map poses to grid cells only, so its map file is refused.
version: 1
workspace:
  graph:
    nodes: [a, b]
    edges: [[a, b, 1]]
robots:
  r1: {start: a, motion: graph}
propositions:
  pa: {cells: [a], robots: [r1]}
sensors:
  s: false
queries:
  - {name: q, when: "s", then: "F pa"}
