<!-- sonarmap_node, the occupancy server (ros/README.md).
     Live sonar:  roslaunch sonarmap sonarmap.launch sonar_file:=/path/fls.yaml image_topic:=/sonar/image
     A bag:       roslaunch sonarmap sonarmap.launch sonar_file:=... image_topic:=... &  rosbag play BAG
     The mapping parameters have the names of `sonarmap config \-\-defaults`; put them in config_file
     (the same YAML as `sonarmap map -c`) or under the node as parameters. -->
<launch>
  <arg name="sonar_file" doc="sensor YAML of the sonar (dataset.yaml's sensors[] entry format)"/>
  <arg name="image_topic" default="/sonar/image"/>
  <arg name="image_type" default="image" doc="image (sensor_msgs/Image, polar) | projected (marine_acoustic_msgs/ProjectedSonarImage)"/>
  <arg name="frame_id" default="" doc="header.frame_id the images carry; empty accepts any"/>
  <arg name="config_file" default="" doc="mapping config YAML (sonarmap config --defaults)"/>
  <arg name="pose_source" default="tf" doc="tf | pose_stamped | odometry"/>
  <arg name="pose_topic" default="/pose"/>
  <arg name="world_frame" default="world"/>
  <arg name="vehicle_frame" default="base_link"/>
  <arg name="mounting_from_tf" default="false"/>
  <arg name="map_path" default="$(env HOME)/sonarmap_map.vdb"/>
  <arg name="esdf_enabled" default="false" doc="keep the ESDF after every frame: ~esdf_slice and the ~plan service"/>
  <arg name="esdf_slice_z" default="0.0" doc="height of ~esdf_slice (world, m)"/>
  <arg name="plan_radius" default="0.5" doc="the vehicle's radius for ~plan (m)"/>

  <node pkg="sonarmap" type="sonarmap_node" name="sonarmap_node" output="screen" required="true">
    <param name="config_file" value="$(arg config_file)"/>
    <rosparam subst_value="true">
      sonars:
        - {sonar_file: "$(arg sonar_file)", topic: "$(arg image_topic)", type: "$(arg image_type)", frame_id: "$(arg frame_id)"}
    </rosparam>
    <param name="pose_source" value="$(arg pose_source)"/>
    <param name="pose_topic" value="$(arg pose_topic)"/>
    <param name="world_frame" value="$(arg world_frame)"/>
    <param name="vehicle_frame" value="$(arg vehicle_frame)"/>
    <param name="mounting_from_tf" value="$(arg mounting_from_tf)"/>
    <param name="map_path" value="$(arg map_path)"/>
    <param name="esdf_enabled" value="$(arg esdf_enabled)"/>
    <param name="esdf_slice_z_m" value="$(arg esdf_slice_z)"/>
    <param name="plan/radius_m" value="$(arg plan_radius)"/>
  </node>
</launch>
