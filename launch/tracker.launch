<launch>
  <!-- UGV tracking from the air: tracker_node detects the UGV in the UAV's camera (YOLOv5-format
       ONNX model), takes its pose from the depth image (Algorithm 1, robust version), puts it in
       odom through TF (needs odom -> uav/base_link, e.g. from ekf.launch, and the static camera
       mounts) and filters it: /ugv/odometry, TF odom -> ugv/base_link, /ugv/tracking (Bool,
       false = lost), /ugv/tracker/debug. Parameters: config/tracker.yaml. -->
  <arg name="rgb" default="/uav/camera/rgb/image_raw"/>
  <arg name="depth" default="/uav/camera/depth/image_raw"/>
  <arg name="camera_info" default="/uav/camera/rgb/camera_info"/>
  <arg name="trajectory" default="/ugv/local_trajectory"/>  <!-- the trajectory the UGV is sent: its direction of travel (forward or backing up) helps hold the heading -->
  <arg name="config" default="$(find snow_nav)/config/tracker.yaml"/>
  <arg name="model" default="$(find snow_nav)/models/ugv_yolov5n.onnx"/>
  <arg name="threads" default="2"/>
  <arg name="respawn" default="false"/>  <!-- restart the node if it dies (mission.launch) -->
  <node pkg="snow_nav" type="tracker_node" name="tracker" output="screen" respawn="$(arg respawn)">
    <rosparam command="load" file="$(arg config)"/>
    <param name="model" value="$(arg model)"/>
    <param name="threads" value="$(arg threads)"/>
    <remap from="rgb" to="$(arg rgb)"/>
    <remap from="depth" to="$(arg depth)"/>
    <remap from="camera_info" to="$(arg camera_info)"/>
    <remap from="trajectory" to="$(arg trajectory)"/>
  </node>
</launch>
