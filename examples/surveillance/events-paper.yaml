# The paper's literal environment trace of Example III.2 and Sec. IV-A: an
# intruder is seen at step 47 and lost at step 72; r3's battery runs low at
# step 78. The cells where the intruder is seen are reconstructed (Fig. 4 is
# not available): it comes in through the open corner (0, 10).
# Step 72 follows the paper: r2 "assumes that the intruder is lost". The
# environment model has no "lost" response, so the simulator and the monitor
# report this event as outside the assumption of Theorem III.3 (the verdict
# is still computed, and it is satisfied).
#
# Difference from the bundled events.yaml (what `ltlreact run` uses): there
# the step-72 event is left out and the intruder is lost through the model's
# own response (a UGV next to it for one step), so that run breaks no
# assumption. Run this trace with
#   ltlreact run examples/surveillance/spec.yaml --events examples/surveillance/events-paper.yaml
# or `ltlreact simulate ... --events examples/surveillance/events-paper.yaml`.
events:
  - {step: 47, set: {intrusion: true}, location: {intrusion: [0, 10]}}
  - {step: 60, location: {intrusion: [0, 9]}}
  - {step: 72, set: {intrusion: false}, location: {intrusion: null}}
  - {step: 78, set: {b3: false}}
