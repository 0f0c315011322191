# Found by the issue-16 fourth round of Theorem III.3's campaigns (docs/findings.md):
# ltlreact fuzz examples/surveillance/spec.yaml --examples 100 --jobs 2
#   --policy preempt --schedules periodic --keep-going (seed 0; r1-w2-g000009.yaml).
# b3 low once at step 2, then an intruder seen at (0, 10) every 23 steps.
# Under preempt omega1 re-plans at every change the period brings and never completes
# its patrol suffix, so p2 is never visited in the loop while psi_1 holds throughout:
# phi1 violated (the preempt starvation of docs/findings.md). Satisfied under wait.
# Open: a limitation of preempt.
# Counterexample found by: ltlreact fuzz examples/surveillance/spec.yaml --seed 0 --policy preempt --schedules periodic
# Replay: ltlreact simulate examples/surveillance/spec.yaml --events examples/regressions/surveillance-preempt-periodic-b3-intruder-23.yaml --policy preempt --steps 500 --out run
# Why it fails (monitor):
#   phi1 violated: ((b1 & b2) | ((b1 | b2) & !intrusion)) holds at every step of the loop (steps 52..373), but (F p1 & F p2 & F p3 & F p4) fails at step 52: p2 is never visited in the loop (steps 52..373)
events:
- step: 2
  set: {b3: false}
- step: 28
  set: {intrusion: true}
  location:
    intrusion: [0, 10]
repeat: {start: 8, period: 23}
