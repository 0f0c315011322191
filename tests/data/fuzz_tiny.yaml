# A one-robot spec for the fuzzing tests: patrol p1/home while no alarm, go to p2 on an alarm
# (the alarm returns to normal once r1 has been at p2).
version: 1
name: fuzz-tiny
workspace: {grid: {size: [4, 3]}}
robots:
  r1: {start: [0, 0], motion: 4}
propositions:
  home: {cells: [[0, 0]], robots: [r1]}
  p1: {cells: [[3, 0]], robots: [r1]}
  p2: {cells: [[3, 2]], robots: [r1]}
sensors:
  alarm: false
queries:
  - {name: patrol, when: "!alarm", then: "F p1 & F home"}
  - {name: respond, when: "alarm", then: "F p2"}
environment:
  alarm:
    normal: false
    response: [{prop: p2, stay: 1}]
