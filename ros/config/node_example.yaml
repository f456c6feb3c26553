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
esdf_enabled: true       # keep the ESDF (section esdf below): ~esdf_slice, ~plan
esdf_slice_z_m: -2.0     # height of ~esdf_slice (world, m)
esdf: {max_distance_m: 5.0, unknown_is_occupied: true}
plan: {radius_m: 0.5, margin_m: 0.2}
