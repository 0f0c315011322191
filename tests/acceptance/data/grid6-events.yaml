# The alarm goes off at step 12; it returns to normal when g1 is home
# (the environment's response), after which the patrol resumes.
events:
  - {step: 12, set: {alarm: true}}
