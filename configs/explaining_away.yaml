# Elevation attribution with explaining away (docs/detection.md §8.5), an option, not the default:
# a return counts as "at least one voxel of its elevation arc reflected", so a voxel whose arc-mates
# are believed occupied gets less of it and one whose arc-mates were found free gets more. Measured:
# lower phantom rate at equal recall on every scene tried (harbour 23.1 -> 21.5 % at recall 0.80, 5 of 8
# objects instead of 2), but the harbour's recall at the map's threshold falls to 0.805 (defaults 0.870).
#   sonarmap map DATASET -o OUT -c configs/explaining_away.yaml
integrator:
  elevation_attribution_exponent: 2
  elevation_attribution_max_weight: 8
  elevation_attribution_detection_probability: 0.3
