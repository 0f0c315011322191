# Regression (found by `ltlreact fuzz examples/surveillance/spec.yaml --schedules finite`,
# shrunk by Hypothesis to one event; docs/findings.md): r1's battery runs low at step 1.
# Replay: ltlreact simulate examples/surveillance/spec.yaml
#           --events examples/regressions/surveillance-swap-deadlock.yaml --policy wait --out RUN
# The group omega1 = {r1, r2} re-plans Phi_redc = FG(F p1 & F p2 & F p3 & F p4) & FG(F p8)
# (phi1 and phi4 active). The optimal joint plan makes r1 and r2 swap cells (2,3) <-> (3,3)
# in one joint step; the dispatcher refuses the swap (edge conflict), the group waits
# forever (logged `deadlock` at step 45), and the trace's loop never visits p1 or p8:
# phi1 and phi4 are violated although the environment respects the assumption.
# The same happens under --policy preempt (event at step 5 there) and with the event
# repeated forever (repeat: {start: 1, period: 1}).
events:
- step: 1
  set: {b1: false}
