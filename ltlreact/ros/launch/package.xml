<?xml version="1.0"?>
<!-- ltlreact's launch files as a ROS 1 package, so that roslaunch finds the nodes
     (docs/ros.md, "The launch file"): put this folder on ROS_PACKAGE_PATH. -->
<package format="2">
  <name>ltlreact_ros</name>
  <version>0.1.0</version>
  <description>ltlreact's manager as a ROS 1 node, and simulated robots (pip-installed ltlreact)</description>
  <maintainer email="ltlreact@example.org">ltlreact</maintainer>
  <license>MIT</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
</package>
