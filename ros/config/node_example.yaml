# Example private parameters of sonarmap_node (`rosparam load node_example.yaml /sonarmap_node`).
# The mapping sections use the names of `sonarmap config --defaults` (the YAML of `sonarmap map -c`).
sonars:
  - {sonar_file: /path/to/fls.yaml, topic: /sonar/image, type: image, frame_id: fls}
pose_source: tf          # tf | pose_stamped | odometry
world_frame: world
vehicle_frame: base_link
map_path: sonarmap_map.vdb
map: {voxel_size_m: 0.1}
mapper: {queue_capacity: 8, max_pose_wait_s: 2.0}
