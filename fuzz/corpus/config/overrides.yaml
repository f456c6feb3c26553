map: {voxel_size_m: 0.2, block_size: 8}
model: {elevation_levels: 5, lambda: 0.4}
navigation: {clock_offset_s: 0.5}
fusion: {mode: per_sensor_layers}
sensors:
  v:
    model: {sigma_elevation_deg: 2}
