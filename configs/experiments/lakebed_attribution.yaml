# Elevation attribution from the map (integrator.elevation_attribution, docs/integration.md), gamma 4.
integrator: {elevation_attribution: true, elevation_attribution_exponent: 4}
