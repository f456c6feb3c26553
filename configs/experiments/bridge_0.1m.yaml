# Bridge map at 0.1 m cubic voxels. Both sonars are 16-bit: the default floor threshold (30, for 8-bit
# images) scaled to 16 bits, 30 * 257 = 7710 (the figures in docs/experiments.md; `detector: noise_floor` needs no number,
# docs/detection.md). Everything else: the defaults.
preprocess: {detector: floor, floor_threshold: 7710}
map: {voxel_size_m: 0.1}
