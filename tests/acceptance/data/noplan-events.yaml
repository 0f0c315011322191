events:
  - {step: 3, set: {intrusion: true}, location: {intrusion: [0, 2]}}
  - {step: 4, location: {intrusion: [1, 1]}}
