# The return detector's optional steps as chosen leave-one-frame-out on the annotated real DIDSON
# frames (docs/detection.md §9), as overrides of today's defaults:
#   sonarmap detect IMAGE --sonar S.yaml -c configs/didson_first_return.yaml -o MASK.png
#   sonarmap map DATASET -o OUT -c configs/didson_first_return.yaml
# It places each beam's first return on the echo's bright core (as the DIDSON annotators did) and
# drops small groups of returns and a near field noisier than the far range. NOT the default: on the
# simulated lakebed it costs recall (0.672 -> 0.520, §9), because a seabed's long echo loses its whole
# rising part. Every parameter is in noise sigmas or intensity ratios: 8- and 16-bit images alike.
preprocess:
  threshold_sigmas: 4.0
  envelope_from_farther_bands: false
  echo_onset_fraction: 0.9
  echo_gap_rows: 2
  min_echo_pixels: 8
