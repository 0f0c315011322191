# Acceptance-suite spec whose closed loop meets a group with no plan: the
# intruder enters at (0, 2) (follow is then (0, 3), reachable) and moves
# diagonally (moves: 8) into (1, 1), whose four neighbours are racks, so
# follow has no free cell and F follow has no plan (noplan-events.yaml).
version: 1
name: acceptance-noplan
workspace:
  grid:
    size: [4, 4]
    # first line is the top row y = 3
    map: |
      ....
      .#..
      #.#.
      .#..
robots:
  r1: {start: [3, 3], motion: 4}
propositions:
  home: {cells: [[3, 3]], robots: [r1]}
  far: {cells: [[3, 0]], robots: [r1]}
  follow: {near_sensor: intrusion, robots: [r1]}
sensors:
  intrusion: {initial: false, location: null}
queries:
  - {name: patrol, when: "!intrusion", then: "F home & F far"}
  - {name: chase, when: "intrusion", then: "F follow"}
environment:
  intrusion:
    normal: false
    response: [{prop: follow, stay: 1}]
    location:
      entries: [[0, 2]]
      moves: 8
events: noplan-events.yaml
