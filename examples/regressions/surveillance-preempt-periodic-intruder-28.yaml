# Found by the issue-16 re-run of Theorem III.3's campaigns (docs/findings.md, third
# round): ltlreact fuzz examples/surveillance/spec.yaml --examples 100 --jobs 2
#   --policy preempt --schedules periodic --keep-going (seed 0; r1-w1-g000022.yaml).
# An admissible periodic schedule: under preempt omega1 re-plans at every change the
# period brings and never completes its patrol suffix, so p2 is never visited
# in the loop while psi_1 holds throughout: phi1 violated (the preempt starvation of
# docs/findings.md). Satisfied under wait. Open: a limitation of preempt.
# Counterexample found by: ltlreact fuzz examples/surveillance/spec.yaml --seed 0 --policy preempt --schedules periodic
# Replay: ltlreact simulate examples/surveillance/spec.yaml --events examples/regressions/surveillance-preempt-periodic-intruder-28.yaml --policy preempt --steps 500 --out run
# Why it fails (monitor):
#   phi1 violated: ((b1 & b2) | ((b1 | b2) & !intrusion)) holds at every step of the loop (steps 59..114), but (F p1 & F p2 & F p3 & F p4) fails at step 59: p2 is never visited in the loop (steps 59..114)
events:
- step: 1
  set: {b3: false}
- step: 2
  set: {intrusion: true}
  location:
    intrusion: [0, 10]
repeat: {start: 2, period: 28}
