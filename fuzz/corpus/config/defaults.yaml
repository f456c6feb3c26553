# sonarmap mapping configuration (`sonarmap map DATASET -o OUT -c THIS.yaml`).
# Every section and key is optional; an absent key keeps the default shown here. Unknown keys
# are errors. Units: lengths in metres (_m), angles in degrees (_deg), times in seconds (_s).
# [A x.y] / [B x-y] cite the equations of the two source documents (see the project SPEC).
preprocess:                             # image preprocessing [A ch. 4]
  floor_threshold: 30.0                 # intensities below it become 0 [A 4.1]; 0 keeps every pixel (raw intensity units; 30 suits 8-bit, 16-bit needs ~7700)
  downsample: 2                         # pooling factor k: k x k pixel blocks become one [A 4.2]; 1 = no pooling (2: measured best, docs/experiments.md)
  pooling: percentile                   # percentile | average | max; A prefers percentile pooling
  percentile: 80.0                      # percentile of percentile pooling, in [0, 100] (A: 80th)
model:                                  # inverse sensor model, 3-D B-spline [A ch. 5]
  mode: no_carving                      # no_carving | carving; A found no carving better on real data [A 5.4]
  lambda: 0.5                           # probability scaling in [0, 1] [A 5.26]; 0.5 bounds one return to +-1.1 log-odds
  sigma_range_m: 0.0                    # range sigma, m; <= 0: one range bin of the preprocessed image
  sigma_azimuth_deg: 0.0                # azimuth sigma, degrees; <= 0: the mean beam spacing
  sigma_elevation_deg: 0.0              # elevation sigma, degrees; <= 0: aperture / 6 (+-3 sigma = aperture)
  elevation_levels: 11                  # layers of the probability tensor over the aperture (A: 11)
  combination: log_odds_sum             # log_odds_sum | max: overlapping returns in one tensor cell (A: sum)
  probability_epsilon: 1e-06            # P is kept in [eps, 1 - eps] before log-odds (unscaled no-carving reaches 1)
  intensity_weighted: false             # true: lambda_i = lambda * min(1, I / intensity_reference) per return
  intensity_reference: 0.0              # intensity of full weight; <= 0: full scale of the sonar's bit depth
  first_return_free_log_odds: 4.0       # log-odds subtracted in front of each beam's first return (no echo from any elevation there; ours); 0 = source A's model
integrator:                             # voxel update [A Algorithm 1]
  free_space: up_to_last_return         # none | whole_fov | up_to_last_return: which FOV voxels get the free-space compensation [A 6.4]
  free_space_log_odds: 0.3              # compensation subtracted per frame (log-odds); ~1/4 of one return (+1.1), ~15 empty frames to free
  elevation_attribution: false          # true: share each return's evidence along its elevation arc by the map's belief (ours, docs/integration.md)
  elevation_attribution_exponent: 1.0   # gamma of the weights (p / mean p)^gamma; 0 = source A's model
  elevation_attribution_max_weight: 2.0 # a voxel gets at most this multiple of source A's evidence (>= 1)
map:                                    # occupancy map [A 6.1, 6.8]
  voxel_size_m: 0.1                     # voxel edge, m
  block_size: 16                        # voxels per block edge, a power of two (memory is allocated per block)
  clamp_low: 0.01                       # lower clamp in probability [A 6.1] (0.01 = log-odds -4.595)
  clamp_high: 0.99                      # upper clamp in probability [A 6.1] (0.99 = log-odds +4.595)
  occupancy_threshold: 0.75             # tau in occupancy space [A 6.8]; occupied if l >= logit(1/2 + lambda (tau - 1/2))
  threshold_lambda: 0.5                 # lambda of that threshold; if absent from a file: model.lambda
navigation:                             # pose lookup per frame (SPEC §6)
  clock_offset_s: 0.0                   # s, added to sonar frame times to get navigation time (source B needed one)
  max_pose_gap_s: 1.0                   # s, a frame between pose samples further apart than this is an error
fusion:                                 # several sonars (SPEC §5)
  mode: shared_map                      # shared_map (every sensor updates one map) | per_sensor_layers (one map per sensor, fused by the opinion pool [B 4-6])
sensors: {}                             # per-sensor overrides, e.g.
#   sensors:
#     vertical:                       # a sensors[].id of dataset.yaml
#       model: {sigma_elevation_deg: 2}   # any keys of model, preprocess, integrator
