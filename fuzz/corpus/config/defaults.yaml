# sonarmap mapping configuration (`sonarmap map DATASET -o OUT -c THIS.yaml`).
# Every section and key is optional; an absent key keeps the default shown here. Unknown keys
# are errors. Units: lengths in metres (_m), angles in degrees (_deg), times in seconds (_s).
# [A x.y] / [B x-y] cite the equations of the two source documents (see the project SPEC).
preprocess:                             # image preprocessing [A ch. 4]
  downsample: 2                         # pooling factor k: k x k blocks of intensities become one, before detection [A 4.2]; 1 = no pooling
  pooling: average                      # average | percentile | max; average (default) halves the speckle's spread before detection; A prefers percentile
  percentile: 80.0                      # percentile of percentile pooling, in [0, 100] (A: 80th)
  detect_before_pooling: false          # true: detect at the sonar's resolution, then pool the returns; false: pool the intensities, then detect (docs/detection.md)
  detector: noise_floor                 # noise_floor: thresholds from each frame's noise statistics (docs/detection.md) | floor: raw flooring [A 4.1]
  threshold_sigmas: 3.0                 # noise_floor: threshold in robust noise sigmas above the band's median (4.12 = Pfa 1e-4 for Rayleigh noise)
  band_rows: 16                         # noise_floor: rows (after pooling) per range band of the noise statistics
  max_band_ratio: 1.1                   # noise_floor: largest threshold ratio between adjacent bands (lower envelope: returns filling a band are not noise)
  min_neighbours: 1                     # noise_floor: of its 8 neighbours, how many must also exceed the threshold (noise spikes are isolated, echoes extended)
  envelope_from_farther_bands: true     # noise_floor: true: farther bands bound a band's threshold too (envelope both ways); false: only nearer ones (a noisier near field keeps its threshold)
  echo_onset_fraction: 0.0              # noise_floor: an echo along a beam starts where its excess over the noise reaches this fraction of its peak (its rising edge is dropped); 0 = off
  echo_gap_rows: 2                      # noise_floor: largest gap (rows after pooling) inside one echo along a beam, for echo_onset_fraction
  min_echo_pixels: 0                    # noise_floor: smallest 8-connected group of returns kept (pixels after pooling); 0 = off
  floor_threshold: 30.0                 # floor: intensities below it are not returns (raw units: depends on the bit depth and gain)
model:                                  # inverse sensor model, 3-D B-spline [A ch. 5] or learned [B III.D]
  kind: tensor                          # tensor (source A: detection + B-spline tensor, the keys below) | learned (source B: learned_model_file + forward_projection)
  learned_model_file: ""                # kind learned: the model of `sonarmap calibrate -o` (relative: to this file's directory); its image size must be the sonar's
  mode: no_carving                      # no_carving | carving; A found no carving better on real data [A 5.4]
  lambda: 0.5                           # probability scaling in [0, 1] [A 5.26]; 0.5 bounds one return to +-1.1 log-odds
  sigma_range_m: 0.0                    # range sigma, m; <= 0: one range bin of the preprocessed image
  sigma_azimuth_deg: 0.0                # azimuth sigma, degrees; <= 0: the mean beam spacing
  sigma_elevation_deg: 0.0              # elevation sigma, degrees; <= 0: aperture / 6 (+-3 sigma = aperture)
  elevation_levels: 11                  # layers of the probability tensor over the aperture (A: 11)
  combination: max                      # max | log_odds_sum: overlapping returns in one tensor cell (max: one frame is one observation, B; A: sum)
  probability_epsilon: 1e-06            # P is kept in [eps, 1 - eps] before log-odds (unscaled no-carving reaches 1)
  intensity_weighted: false             # true: lambda_i = lambda * min(1, I / intensity_reference) per return
  intensity_reference: 0.0              # intensity of full weight; <= 0: full scale of the sonar's bit depth
  first_return_free_log_odds: 4.0       # log-odds subtracted in front of each beam's first return (no echo from any elevation there; ours); 0 = source A's model
  silent_beams: max_last_return         # median_last_return | max_last_return | max_range | none: how far a beam without returns is free (median / max: of the other beams' last returns; max_range: a dropout carves the FOV)
integrator:                             # voxel update [A Algorithm 1]
  free_space: up_to_last_return         # none | whole_fov | up_to_last_return: which FOV voxels get the free-space compensation [A 6.4]
  free_space_log_odds: 0.3              # compensation subtracted per frame (log-odds); ~1/4 of one return (+1.1), ~15 empty frames to free
  max_free_log_odds_per_frame: 4.0      # an occupied voxel loses at most this per frame (log-odds; 0 = no limit): 4 = one missed echo cannot flip a clamped voxel
  elevation_attribution: true           # true: share each return's evidence along its elevation arc by the map's belief (ours, docs/integration.md; on since docs/detection.md 8)
  elevation_attribution_exponent: 4.0   # gamma of the weights (p / mean p)^gamma; 0 (and detection probability 0) = source A's model
  elevation_attribution_max_weight: 4.0 # a voxel gets at most this multiple of source A's evidence (>= 1)
  elevation_attribution_detection_probability: 0.0 # explaining away (0 = off, P_d in [0, 1]): a voxel whose arc-mates are believed occupied gets less (docs/detection.md 8.5)
forward_projection:                     # model.kind learned: pixels spread over the unresolved angle, Elfes update [B 4-4]
  unresolved_half_width_deg: 0.0        # kind learned: spread of each pixel over its unresolved angle, +-degrees; <= 0: half the sonar's aperture (B: 7)
  unresolved_step_deg: 0.5              # kind learned: spread sample spacing, degrees (B's code: 0.5)
  unresolved: elevation                 # elevation | azimuth: which angle the image does not resolve (azimuth: a vertical sonar described unrolled)
  selection: separate_maxima            # separate_maxima (B) | max_likelihood_ratio: the likelihoods a cell keeps when several pixels reach it
  probability_floor: 0.0001             # likelihoods are raised to this before the Elfes update [B 4-4] (B: 1e-4)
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
mapper:                                 # streaming mapper: queues, pose wait, memory bound (docs/engine.md)
  queue_capacity: 8                     # frames per sensor that may wait for poses or integration; beyond: overload
  overload: drop_oldest                 # drop_oldest (drop and count the oldest waiting frame) | block (the producer waits; sonarmap map always blocks)
  max_pose_wait_s: 2.0                  # s of stream time a frame waits for the pose after it before it is dropped and counted
  pose_history_s: 60.0                  # s of poses kept behind the newest one; 0 keeps all
  max_block_distance_from_vehicle_m: 0.0 # m, blocks farther from the vehicle are evicted (saved and reloaded with a block store); 0 = no memory bound
esdf:                                   # distance field of `sonarmap map --esdf`; its flags override (docs/esdf_planning.md)
  max_distance_m: 5.0                   # m, distances are computed up to this (beyond: +/- this); bounds every wave
  max_negative_distance_m: 0.5          # m, inside obstacles and unknown space only this deep (beyond: -this; the sign is exact); the planner needs only the sign there
  unknown_is_occupied: true             # unknown (never observed) space counts as an obstacle: no plan through water nobody saw
  track_radius_m: 1.0                   # m, voxels this close to the vehicle's track are free (the vehicle was there; frees the blind zone)
  local_radius_m: 0.0                   # m, > 0: each frame updates only changed blocks this close to the vehicle (the rest before writing); 0 = everywhere
sensors: {}                             # per-sensor overrides, e.g.
#   sensors:
#     vertical:                       # a sensors[].id of dataset.yaml
#       model: {sigma_elevation_deg: 2}   # any keys of model, preprocess, integrator, forward_projection
