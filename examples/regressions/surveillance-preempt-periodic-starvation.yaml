# Counterexample (found by `ltlreact fuzz examples/surveillance/spec.yaml --seed 0 --policy preempt
# --schedules periodic --examples 100 --jobs 2`, shrunk by Hypothesis; docs/findings.md).
# An intruder is seen at the entry (0, 10) at step 1, and again every 19 steps, forever (a new
# sighting while it is still seen is a no-op; after a UGV followed it the sensor is back to
# normal, and the next period sets it again at the same cell: admissible).
# Replay: ltlreact simulate examples/surveillance/spec.yaml
#           --events examples/regressions/surveillance-preempt-periodic-starvation.yaml
#           --policy preempt --steps 500 --out RUN
# Under --policy preempt, omega1 = {r1, r2} re-plans at every toggle of intrusion (phi3 on,
# off), every 3 to 16 steps, each time from scratch; its suffix (30-34 steps) is never
# completed, and the loop never visits p2 = (9, 9) although psi_1 = b1 & b2 holds at every
# step: phi1 is violated. No deadlock, no collision: the plans are cut, not blocked.
# Under --policy wait (the paper's) every suffix is completed before it is replaced, and the
# same schedule satisfies Phi (lasso of about 4000 steps: --steps 20000).
events:
- step: 1
  set: {intrusion: true}
  location:
    intrusion: [0, 10]
repeat: {start: 1, period: 19}
