# The max combination with elevation attribution (gamma 4): the best lakebed map measured.
model: {combination: max}
integrator: {elevation_attribution: true, elevation_attribution_exponent: 4}
