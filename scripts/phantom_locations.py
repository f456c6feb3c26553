#!/usr/bin/env python3
"""Where a map's phantom voxels are (docs/detection.md §7.2): samples the occupied voxels, classifies
them against the dataset's truth like `sonarmap evaluate` (phantom: outside every solid and > 1 m from
every surface) and prints percentiles of their height, distance, log-odds and observation count,
next to those of the surface voxels, and an x-y histogram.

    PYTHONPATH=build/python python3 scripts/phantom_locations.py OUT/map.vdb DATASET [SAMPLES]
"""
import sys

import numpy as np
import sonarmap

m = sonarmap.load_map(sys.argv[1])
scene = sonarmap.load_scene(sys.argv[2] + "/ground_truth/scene.yaml")
n = int(sys.argv[3]) if len(sys.argv) > 3 else 200000
v = m.occupied_voxels()
idx = np.random.default_rng(0).choice(len(v["centre"]), min(len(v["centre"]), n), replace=False)
c, lo, obs = v["centre"][idx], v["log_odds"][idx], v["observations"][idx]
d, inside = scene.distance_to_surface(c), scene.inside_solid(c)
ph, surf = (~inside) & (d > 1.0), (~inside) & (d <= 0.3)
q = [5, 25, 50, 75, 95]
print(f"{len(c)} occupied voxels sampled, {ph.mean():.4f} phantom, {surf.mean():.4f} surface")
print("phantom z percentiles", q, np.percentile(c[ph, 2], q).round(2), " distance", np.percentile(d[ph], q).round(2))
print("phantom log-odds p10/50/90", np.percentile(lo[ph], [10, 50, 90]).round(2), " observations", np.percentile(obs[ph], [10, 50, 90]))
print("surface log-odds p10/50/90", np.percentile(lo[surf], [10, 50, 90]).round(2), " observations", np.percentile(obs[surf], [10, 50, 90]))
h, xe, ye = np.histogram2d(c[ph, 0], c[ph, 1], bins=[12, 8])
print(f"phantoms per cell: rows x {xe[0]:.1f} .. {xe[-1]:.1f} m, columns y {ye[0]:.1f} .. {ye[-1]:.1f} m")
print(h.astype(int))
