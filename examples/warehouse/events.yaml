# The environment trace of Appendix B: item 2 is produced at step 10, delivery
# of item 1 is asked at step 20, item 3 is produced at step 79 and item 1 at
# step 96. (The sensors return to normal through the robots' responses; the
# simulator does that, so the trace lists only the environment's changes.)
events:
  - {step: 10, set: {i2: true}}
  - {step: 20, set: {d1: true}}
  - {step: 79, set: {i3: true}}
  - {step: 96, set: {i1: true}}
