# The library defaults before issue 9 (docs/detection.md §7), as overrides of today's defaults:
#   sonarmap map DATASET -o OUT -c configs/pre_issue9_defaults.yaml
# Source A's raw-unit floor (30, for 8-bit sonars only), detection before 2 x 2 percentile pooling,
# log-odds sum of overlapping returns, silent beams free to the maximum range, no loss limit, no
# elevation attribution (on by default since docs/detection.md §8). Kept to reproduce the older
# figures and as the baseline of the tests script.lakebed_quality and script.lakebed_full.
preprocess:
  detector: floor
  floor_threshold: 30
  detect_before_pooling: true
  pooling: percentile
model:
  combination: log_odds_sum
  silent_beams: max_range
integrator:
  max_free_log_odds_per_frame: 0
  elevation_attribution: false
