# examples/surveillance/spec.yaml on a live ROS 1 graph (tests/test_ros_live.py):
# the topics of surveillance.map.yaml, a fast time step, the node's own topics.
version: 1
time_step: 0.1                 # seconds per step (fast, for the test)
transform:
  origin: [-2.5, -2.5]         # world x, y of the centre of cell [0, 0]
  resolution: 0.5              # metres per cell
  rotation: 30.0               # degrees
robots:
  r1: {topic: /r1/pose}
  r2: {topic: /r2/pose, type: nav_msgs/Odometry}
  r3: {topic: /r3/pose, type: geometry_msgs/PoseStamped, waypoints: /r3/goals}
sensors:
  b1: {topic: /r1/battery_ok}
  b2: {topic: /r2/battery_ok}
  b3: {topic: /r3/battery_ok}
  intrusion: {topic: /uav/intrusion}
locations:
  intrusion: {topic: /uav/intruder_position, timeout: 1.0}   # republished every step
node:
  frame_id: map
  status: /ltlreact/status
  plans: /ltlreact/plans
  arrival_timeout: 5.0
