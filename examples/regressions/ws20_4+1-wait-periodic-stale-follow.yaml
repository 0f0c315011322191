# Found by the issue-16 fourth round (docs/findings.md): ltlreact fuzz
#   examples/scalability/ws20_4+1.yaml --jobs 2 --keep-going (the defaults: wait, both
#   schedule classes, 100 examples, seed 0; r1-w8-g000004.yaml).
# A periodic schedule: every 34 steps intrusion1 is set and its intruder walks
# (7, 13) -> (8, 13) -> (7, 13) -> (6, 13) -> (7, 13) -> (8, 13) -> (7, 13) -> (7, 14)
# in eight steps, then stands at (7, 14) for the rest of the period (intruders of
# the other regions walk too; b1_1 goes low twice at the start).
# Under wait omega1 (ugv1_1) re-plans only at the end of each suffix loop, at a step
# of the period when the intruder is at (7, 13); the plan's follow target is that
# cell, which ugv1_1 reaches ~30 steps later, when the intruder has long moved on to
# (7, 14): follow1 (near intrusion1) is never true in the loop (steps 113..180)
# while b1_1 & intrusion1 holds throughout: follow1 violated. Under preempt the
# group re-plans at the location changes and catches the intruder: satisfied.
# Not a bug of the toolkit: the schedule changes forever (no A2), and wait's
# guarantee for recurrence queries (docs/theory.md, "Without A2") does not hold for
# a proposition bound to a moving location. Open: a limitation of wait.
# Counterexample found by: ltlreact fuzz examples/scalability/ws20_4+1.yaml --seed 0 --policy wait --schedules both
# Replay: ltlreact simulate examples/scalability/ws20_4+1.yaml --events examples/regressions/ws20_4+1-wait-periodic-stale-follow.yaml --policy wait --steps 500 --out run
# Why it fails (monitor):
#   follow1 violated: (b1_1 & intrusion1) holds at every step of the loop (steps 113..180), but F follow1 fails at step 113: follow1 is never visited in the loop (steps 113..180)
events:
- step: 2
  set: {b1_1: false}
- step: 5
  set: {b1_1: false}
- step: 8
  set: {intrusion1: true}
- step: 9
  location:
    intrusion1: [7, 13]
- step: 10
  location:
    intrusion1: [8, 13]
- step: 11
  location:
    intrusion1: [7, 13]
- step: 12
  location:
    intrusion1: [6, 13]
- step: 13
  location:
    intrusion1: [7, 13]
- step: 14
  location:
    intrusion1: [8, 13]
- step: 15
  location:
    intrusion1: [7, 13]
- step: 16
  location:
    intrusion1: [7, 14]
- step: 17
  location:
    intrusion2: [16, 10]
- step: 18
  location:
    intrusion2: [15, 10]
- step: 19
  location:
    intrusion2: [15, 11]
- step: 20
  location:
    intrusion2: [15, 12]
- step: 21
  location:
    intrusion2: [15, 11]
- step: 22
  location:
    intrusion2: [15, 10]
- step: 23
  location:
    intrusion2: [16, 10]
- step: 24
  location:
    intrusion2: [16, 11]
- step: 25
  location:
    intrusion3: [3, 6]
- step: 26
  location:
    intrusion3: [4, 6]
- step: 27
  location:
    intrusion3: [3, 6]
- step: 28
  location:
    intrusion3: [4, 6]
- step: 29
  location:
    intrusion3: [3, 6]
- step: 30
  location:
    intrusion3: [4, 6]
- step: 31
  location:
    intrusion3: [3, 6]
- step: 32
  location:
    intrusion3: [3, 7]
- step: 33
  location:
    intrusion4: [17, 7]
- step: 34
  location:
    intrusion4: [17, 8]
- step: 35
  location:
    intrusion4: [17, 7]
- step: 36
  location:
    intrusion4: [18, 7]
repeat: {start: 8, period: 34}
