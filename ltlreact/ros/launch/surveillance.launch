<!-- ltlreact ros on the surveillance example, with simulated robots (docs/ros.md).
     ROS_PACKAGE_PATH must hold this folder (the ltlreact_ros package), ltlreact must be on PATH:
       roslaunch ltlreact_ros surveillance.launch spec:=$PWD/examples/surveillance/spec.yaml \
           map:=$PWD/tests/data/ros/surveillance-live.map.yaml out:=/tmp/ltlreact-run
     The sensors come from their topics (the map file's `sensors:`); stop with Ctrl-C: the
     node writes OUT/trace.jsonl, which ltlreact monitor checks (docs/ros.md). -->
<launch>
  <arg name="spec" doc="spec file (absolute path)"/>
  <arg name="map" doc="map file: topics, transform, time step (absolute path)"/>
  <arg name="out" default="/tmp/ltlreact-run" doc="run directory the node writes"/>
  <arg name="policy" default="wait" doc="re-planning policy: wait or preempt"/>
  <arg name="simulated" default="true" doc="start the simulated robots"/>
  <arg name="node_args" default="" doc="more options of ltlreact ros (e.g. --steps 500)"/>

  <node name="ltlreact" pkg="ltlreact_ros" type="ltlreact_node" output="screen" required="true"
        args="$(arg spec) --map $(arg map) --out $(arg out) --policy $(arg policy) $(arg node_args)"/>
  <node if="$(arg simulated)" name="ltlreact_simrobot" pkg="ltlreact_ros" type="ltlreact_simrobot"
        output="screen" args="$(arg spec) --map $(arg map)"/>
</launch>
