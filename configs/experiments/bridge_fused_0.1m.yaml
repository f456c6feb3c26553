# Bridge, tuned for the two-sonar fusion (measured in docs/experiments.md; tuned on this scene, so it
# may over-fit): max combination of overlapping returns (B's rule, SPEC 4.2 option) bounds one frame's
# evidence to +1.1, and dP = 1.0 lets a sonar's free-space evidence cancel the other sonar's smear.
# 16-bit images: floor threshold 30 * 257.
preprocess: {detector: floor, floor_threshold: 7710}
model: {combination: max}
integrator: {free_space_log_odds: 1.0}
map: {voxel_size_m: 0.1}
