<launch>
  <!-- The Otsu baseline segmenter (what the paper says fails on snow), for comparison. -->
  <arg name="image" default="/uav/camera/rgb/image_raw"/>
  <arg name="polarity" default="dark"/>
  <node pkg="snow_nav" type="otsu_node" name="otsu_segmentation" output="screen">
    <param name="polarity" value="$(arg polarity)"/>
    <remap from="image" to="$(arg image)"/>
  </node>
</launch>
