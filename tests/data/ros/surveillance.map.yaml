# The surveillance example (examples/surveillance/spec.yaml) recorded on ROS:
# three robots publishing geometry_msgs/PoseStamped, Boolean battery and
# intrusion sensors, and the intruder's position from the UAV's detector.
version: 1
time_step: 1.0                 # seconds per trace step
clock: header                  # a message's header.stamp (bag time if it has none)
transform:
  origin: [-2.5, -2.5]         # world x, y of the centre of cell [0, 0]
  resolution: 0.5              # metres per cell
  rotation: 30.0               # degrees: the grid's x axis, counter-clockwise from world x
robots:
  r1: {topic: /r1/pose}
  r2: {topic: /r2/pose}
  r3: {topic: /r3/pose, type: geometry_msgs/PoseStamped}
sensors:
  b1: {topic: /r1/battery_ok}
  b2: {topic: /r2/battery_ok}
  b3: {topic: /r3/battery_ok}
  intrusion: {topic: /uav/intrusion}
locations:
  intrusion: {topic: /uav/intruder_position}   # valid for one time step after each message
