# Acceptance-suite spec on a roadmap graph: two robots on distinct nodes.
version: 1
name: acceptance-graph
workspace:
  graph:
    nodes: [dock, hall, lab, store, office]
    edges:
      - [dock, hall, 1]
      - [hall, lab, 2]
      - [hall, store, 1]
      - [store, office, 2]
      - [lab, office, 1]
robots:
  r1: {start: dock}
  r2: {start: store}
propositions:
  at_lab: {cells: [lab], robots: [r1, r2]}
  at_office: {cells: [office], robots: [r1, r2]}
  at_dock: {cells: [dock], robots: [r1]}
sensors:
  busy: false
queries:
  - {name: rounds, when: "!busy", then: "F at_lab & F at_office"}
  - {name: park, when: "busy", then: "F at_dock"}
