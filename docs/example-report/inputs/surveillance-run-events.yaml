# the sensor events of the run, as an event file (docs/spec-format.md)
events:
- step: 47
  set: {intrusion: true}
  location:
    intrusion: [0, 10]
- step: 60
  location:
    intrusion: [0, 9]
- step: 78
  set: {b3: false}
