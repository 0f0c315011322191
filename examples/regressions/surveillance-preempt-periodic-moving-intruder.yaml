# Found by the issue-16 re-run of Theorem III.3's campaigns (docs/findings.md, third
# round): ltlreact fuzz examples/surveillance/spec.yaml --examples 100 --jobs 2
#   --policy preempt --schedules periodic --keep-going (seed 0; r1-w1-g000020.yaml).
# An admissible periodic schedule: under preempt omega1 re-plans at every change the
# period brings and never completes its patrol suffix, so p2 is never visited
# in the loop while psi_1 holds throughout: phi1 violated (the preempt starvation of
# docs/findings.md). Satisfied under wait. Open: a limitation of preempt.
# Counterexample found by: ltlreact fuzz examples/surveillance/spec.yaml --seed 0 --policy preempt --schedules periodic
# Replay: ltlreact simulate examples/surveillance/spec.yaml --events examples/regressions/surveillance-preempt-periodic-moving-intruder.yaml --policy preempt --steps 500 --out run
# Why it fails (monitor):
#   phi1 violated: ((b1 & b2) | ((b1 | b2) & !intrusion)) holds at every step of the loop (steps 101..324), but (F p1 & F p2 & F p3 & F p4) fails at step 101: p2 is never visited in the loop (steps 101..324)
events:
- step: 15
  set: {intrusion: true}
  location:
    intrusion: [0, 10]
- step: 48
  location:
    intrusion: [0, 9]
- step: 81
  location:
    intrusion: [0, 10]
- step: 87
  location:
    intrusion: [0, 9]
- step: 88
  location:
    intrusion: [0, 10]
- step: 89
  location:
    intrusion: [0, 9]
- step: 90
  location:
    intrusion: [0, 10]
- step: 91
  location:
    intrusion: [0, 9]
- step: 92
  location:
    intrusion: [0, 10]
- step: 101
  set: {intrusion: true}
repeat: {start: 87, period: 16}
