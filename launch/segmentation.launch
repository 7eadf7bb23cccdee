<launch>
  <!-- Road segmentation: segmentation_node runs the road U-Net (ONNX Runtime) on the camera and
       publishes /uav/road_mask (mono8, 255 = road, the camera's header), and with overlay:=true
       /uav/road_mask/overlay for rviz / image_view. Parameters: config/segmentation.yaml. -->
  <arg name="image" default="/uav/camera/rgb/image_raw"/>
  <arg name="config" default="$(find snow_nav)/config/segmentation.yaml"/>
  <arg name="model" default="$(find snow_nav)/models/road_unet.onnx"/>
  <arg name="threads" default="2"/>
  <arg name="respawn" default="false"/>  <!-- restart the node if it dies (mission.launch) -->
  <arg name="overlay" default="false"/>
  <node pkg="snow_nav" type="segmentation_node" name="segmentation" output="screen" respawn="$(arg respawn)">
    <rosparam command="load" file="$(arg config)"/>
    <param name="model" value="$(arg model)"/>
    <param name="threads" value="$(arg threads)"/>
    <param name="overlay" value="$(arg overlay)"/>
    <remap from="image" to="$(arg image)"/>
    <remap from="road_mask" to="/uav/road_mask"/>
    <remap from="road_mask/overlay" to="/uav/road_mask/overlay"/>
  </node>
</launch>
