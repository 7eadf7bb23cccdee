<launch>
  <!-- Semantic mapping (and, with explore:=true, frontier exploration) from the UAV.
       mapper_node integrates the depth image and the road mask (segmentation.launch) into an
       OctoMap through TF (odom <- camera: ekf.launch and the static camera mounts) and publishes
       /map/semantic_grid, /map/costmap (latched), /map/updates (changed cells) and
       /map/octomap_cloud; it writes the OctoMap to save_path (.bt) on shutdown.
       explorer_node sends the UAV to the cheapest frontier on /uav/setpoint and reports
       /explore/done. Parameters of both: config/mapper.yaml.
       roslaunch snow_nav mapper.launch save_path:=/tmp/map.bt -->
  <arg name="depth" default="/uav/camera/depth/image_raw"/>
  <arg name="mask" default="/uav/road_mask"/>
  <arg name="camera_info" default="/uav/camera/rgb/camera_info"/>
  <arg name="odometry" default="/uav/odometry/filtered"/>
  <arg name="config" default="$(find snow_nav)/config/mapper.yaml"/>
  <arg name="use_mask" default="true"/>
  <arg name="save_path" default=""/>
  <arg name="explore" default="true"/>
  <arg name="setpoint" default="/uav/setpoint"/>  <!-- where the explorer's goals go (mission.launch: /explore/setpoint, for mission_node) -->
  <node pkg="snow_nav" type="mapper_node" name="mapper" output="screen">
    <rosparam command="load" file="$(arg config)"/>
    <param name="node/use_mask" value="$(arg use_mask)"/>
    <param name="node/save_path" value="$(arg save_path)"/>
    <remap from="depth" to="$(arg depth)"/>
    <remap from="mask" to="$(arg mask)"/>
    <remap from="camera_info" to="$(arg camera_info)"/>
  </node>
  <node if="$(arg explore)" pkg="snow_nav" type="explorer_node" name="explorer" output="screen">
    <rosparam command="load" file="$(arg config)"/>
    <remap from="odometry" to="$(arg odometry)"/>
    <remap from="/uav/setpoint" to="$(arg setpoint)"/>
  </node>
</launch>
