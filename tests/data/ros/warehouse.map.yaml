# The warehouse example (examples/warehouse/spec.yaml) recorded on ROS.
version: 1
time_step: 0.5
transform: {origin: [0.0, 0.0], resolution: 1.0}
robots:
  r1: {topic: /r1/pose}
  r2: {topic: /r2/pose}
  r3: {topic: /r3/pose}
sensors:
  b1: {topic: /r1/battery_ok}
  b2: {topic: /r2/battery_ok}
  b3: {topic: /r3/battery_ok}
  i1: {topic: /production/item1}
  i2: {topic: /production/item2}
  i3: {topic: /production/item3}
  d1: {topic: /storage/deliver1}
  d2: {topic: /storage/deliver2}
  d3: {topic: /storage/deliver3}
