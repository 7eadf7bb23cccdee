<launch>
  <!-- The UGV's global planner: planner_node plans with OMPL's RRT* in the Reeds-Shepp state
       space on /map/costmap (mapper.launch), from /ugv/odometry (tracker.launch) to goals on
       /move_base_simple/goal (rviz's 2D Nav Goal) or /ugv/goal, publishes /ugv/global_path and
       re-plans at once when /map/updates blocks the path. Parameters: config/planner.yaml. -->
  <arg name="config" default="$(find snow_nav)/config/planner.yaml"/>
  <node pkg="snow_nav" type="planner_node" name="planner" output="screen">
    <rosparam command="load" file="$(arg config)"/>
  </node>
</launch>
