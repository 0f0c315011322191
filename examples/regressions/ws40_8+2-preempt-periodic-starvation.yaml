# Found by the issue-16 fourth round of Theorem III.3's campaigns (docs/findings.md):
# ltlreact fuzz examples/scalability/ws40_8+2.yaml --examples 40 --jobs 2
#   --policy preempt --schedules both --keep-going (seed 0; r1-w3-g000004.yaml).
# A periodic schedule at Table III scale (40x40, 8 UGVs + 2 UAVs): intruders moving
# in four regions and batteries going low, repeated every 45 steps from step 33.
# Under preempt omega1 (ugv1_1, ugv1_2) re-plans at every change of intrusion1 the
# period brings and never completes its patrol suffix, so a1_3 is never visited in
# the loop while psi_1 holds throughout: patrol1 violated (the preempt starvation of
# docs/findings.md, on a Table III row). Satisfied under wait. Open: a limitation of
# preempt. The joint lasso under preempt is 30,726 steps (composed from the parts'
# own lassos); under wait the parts' joint period is beyond 100,000 steps, so the run
# closes on its parts (lasso_kind "parts"), which `ltlreact fuzz` judges part by part.
# Counterexample found by: ltlreact fuzz examples/scalability/ws40_8+2.yaml --seed 0 --policy preempt --schedules both
# Replay: ltlreact simulate examples/scalability/ws40_8+2.yaml --events examples/regressions/ws40_8+2-preempt-periodic-starvation.yaml --policy preempt --steps 500 --out run
# Why it fails (monitor):
#   patrol1 violated: ((b1_1 & b1_2) | ((b1_1 | b1_2) & !intrusion1)) holds at every step of the loop (steps 125..214), but (F a1_1 & F a1_2 & F a1_3 & F a1_4) fails at step 125: a1_3 is never visited in the loop (steps 125..214)
events:
- step: 1
  set: {intrusion1: true}
- step: 17
  set: {b4_1: false}
- step: 31
  set: {bu1: false}
- step: 33
  location:
    intrusion1: [13, 31]
- step: 34
  location:
    intrusion1: [14, 31]
- step: 35
  location:
    intrusion1: [14, 30]
- step: 36
  location:
    intrusion1: [14, 31]
- step: 37
  location:
    intrusion1: [14, 30]
- step: 38
  location:
    intrusion1: [14, 31]
- step: 39
  location:
    intrusion1: [13, 31]
- step: 40
  location:
    intrusion1: [12, 31]
- step: 41
  location:
    intrusion2: [27, 37]
- step: 42
  location:
    intrusion2: [28, 37]
- step: 43
  location:
    intrusion3: [17, 12]
- step: 44
  location:
    intrusion3: [17, 13]
- step: 45
  location:
    intrusion3: [17, 12]
- step: 46
  location:
    intrusion3: [17, 13]
- step: 47
  location:
    intrusion3: [17, 12]
- step: 48
  location:
    intrusion3: [17, 13]
- step: 49
  location:
    intrusion4: [26, 6]
- step: 50
  location:
    intrusion4: [26, 7]
- step: 51
  location:
    intrusion4: [25, 7]
- step: 52
  location:
    intrusion4: [26, 7]
- step: 53
  location:
    intrusion4: [26, 6]
- step: 54
  location:
    intrusion4: [26, 7]
- step: 60
  set: {intrusion3: true}
- step: 61
  set: {bu2: false}
- step: 64
  set: {b3_1: false}
repeat: {start: 33, period: 45}
