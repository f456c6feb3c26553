# The defaults proposed by issue 9 (docs/detection.md §7), as overrides of today's library defaults:
#   sonarmap map DATASET -o OUT -c configs/issue9_defaults.yaml
# Chosen on the lakebed (30 frames) and the bridge (20 frames, 0.5 m); validated without change on
# the harbour and the real Oculus pings. No parameter is in raw units, so the same file works on 8-
# and 16-bit sonars. None of issue 9's targets is met with it (docs/detection.md §7.3).
preprocess:
  detector: noise_floor          # thresholds from each frame's own noise (no raw units)
  threshold_sigmas: 3            # robust noise sigmas above the band's median, on the pooled image
  max_band_ratio: 1.1            # 1.05 kept 60-65 % of the real Oculus pixels (its gain curve)
  min_neighbours: 1              # a return needs one of its 8 neighbours above the threshold too
  detect_before_pooling: false   # pool the intensities first, then detect (issue 9)
  pooling: average               # 2 x 2 average: halves the speckle's spread before detection
model:
  combination: max               # overlapping returns: max (source B), not the sum (source A)
  silent_beams: median_last_return   # a beam without a return is free only up to where this frame detects
integrator:
  max_free_log_odds_per_frame: 4 # one frame cannot flip a voxel at the occupied clamp to free
