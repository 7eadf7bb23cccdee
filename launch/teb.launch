<launch>
  <!-- The UGV's local trajectory: teb_node optimises a timed elastic band over the next metres of
       /ugv/global_path (planner.launch) from /ugv/odometry, clear of /map/costmap's obstacles,
       and publishes /ugv/local_trajectory (poses stamped with their planned times) at 5 Hz.
       pure_pursuit.launch path:=/ugv/local_trajectory follows it. Parameters: config/teb.yaml. -->
  <arg name="config" default="$(find snow_nav)/config/teb.yaml"/>
  <node pkg="snow_nav" type="teb_node" name="teb" output="screen">
    <rosparam command="load" file="$(arg config)"/>
  </node>
</launch>
