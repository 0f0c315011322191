# The environment trace of Example III.2 and Sec. IV-A, made to honour the
# spec's environment model (the assumption of Theorem III.3): an intruder is
# seen at step 47 and moves at step 60; r3's battery runs low at step 78. The
# cells where the intruder is seen are reconstructed (Fig. 4 is not
# available): it comes in through the open corner (0, 10), an entry of the
# model, and moves one cell, to (0, 9).
#
# Difference from the paper's literal trace (events-paper.yaml): the paper
# sets intrusion back to false at step 72, when r2 "assumes that the intruder
# is lost". The model has no such change: intrusion returns to normal (false)
# only through its response, a UGV next to the intruder (`follow`) for one
# step. So there is no event at step 72 here: the intruder is lost when r1 or
# r2 reaches it, and the simulator sets intrusion to false itself (a
# `response-complete` record in events.jsonl; step 78 under --policy wait,
# 75 under --policy preempt when this was written). Its location stays where
# it was last seen, which no active query reads once intrusion is false; a
# `location: null` event is left out, since at a fixed step it could come
# before the response and leave the intruder unfollowable. With these events
# `ltlreact run` logs no assumption break under either policy.
events:
  - {step: 47, set: {intrusion: true}, location: {intrusion: [0, 10]}}
  - {step: 60, location: {intrusion: [0, 9]}}
  - {step: 78, set: {b3: false}}
