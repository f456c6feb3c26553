"""Map a sonarmap dataset from Python, plot a horizontal slice and query the map along a line.

    python3 map_dataset.py [DATASET] [--out DIR] [--frames N]

Without DATASET the built-in lakebed scenario is simulated into DIR first (N frames).
"""
import argparse
import os

import numpy as np

import sonarmap

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("dataset", nargs="?", help="dataset directory (default: simulate the lakebed)")
parser.add_argument("--out", default="python_example_out", help="output directory")
parser.add_argument("--frames", type=int, default=10, help="frames to simulate when no dataset is given")
args = parser.parse_args()
os.makedirs(args.out, exist_ok=True)

# 1. Load a dataset (simulate one first if none is given).
if args.dataset is None:
    args.dataset = os.path.join(args.out, "lakebed")
    sonarmap.simulate_dataset("lakebed", args.dataset, frames=args.frames)
dataset = sonarmap.read_dataset(args.dataset)
print(dataset)

# 2. Map it, frame by frame: what `sonarmap map` does (sonarmap.run_mapping does it in one call).
config = sonarmap.MappingConfig()  # the documented defaults; or sonarmap.load_mapping_config(path)
occupancy = sonarmap.OccupancyMap(config.map)
integrators = {s.id: sonarmap.TensorIntegrator(config.integrator_for(s.id)) for s in dataset.sensors}
for frame in dataset.frames:
    sonar = dataset.sensor(frame.sensor)
    world_from_robot = dataset.poses.at(frame.time + config.navigation.clock_offset_s, config.navigation.max_pose_gap_s)
    image = sonarmap.read_png(dataset.image_path(frame))  # uint8 or uint16, rows = range bins
    integrators[frame.sensor].integrate(occupancy, sonar, world_from_robot * sonar.mounting, image)
occupancy.save(os.path.join(args.out, "map.vdb"))
summary = occupancy.summary()
print(f"{summary['observed']} observed voxels, {summary['occupied']} occupied")

# 3. A horizontal slice through the occupied voxels' median height.
occupied = occupancy.occupied_voxels()
z = float(np.median(occupied["centre"][:, 2]))
lo, hi = summary["observed_box"]
s = occupancy.voxel_size
xs = np.arange(lo[0] + s / 2, hi[0], s)
ys = np.arange(lo[1] + s / 2, hi[1], s)
grid = np.stack(np.meshgrid(xs, ys, [z], indexing="xy"), axis=-1)[:, :, 0, :]  # (ny, nx, 3)
probability = occupancy.probability(grid)  # (ny, nx), 0.5 where unknown
try:
    import matplotlib

    matplotlib.use("Agg")  # headless
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 6))
    im = ax.imshow(probability, origin="lower", extent=(xs[0], xs[-1], ys[0], ys[-1]), cmap="RdYlBu_r", vmin=0, vmax=1)
    fig.colorbar(im, label="occupancy probability")
    ax.set(xlabel="x (m)", ylabel="y (m)", title=f"slice at z = {z:.2f} m")
    fig.savefig(os.path.join(args.out, "slice.png"), dpi=100)
    print("slice →", os.path.join(args.out, "slice.png"))
except ImportError:
    print("matplotlib is not installed: no plot (the slice is", probability.shape, "values)")

# 4. Query the map along a line at the slice height: from below the first sonar position, through
#    the occupied voxel nearest the occupied voxels' median position, and as far again beyond it.
sonar_position = (dataset.poses.at(dataset.frames[0].time) * dataset.sensors[0].mounting).position
start = np.array([sonar_position[0], sonar_position[1], z])
centres = occupied["centre"]
target = centres[np.argmin(np.linalg.norm(centres - np.median(centres, axis=0), axis=1))]
line = start + np.linspace(0.0, 2.0, 801)[:, None] * (target - start)
p_line = occupancy.probability(line)
hits = np.flatnonzero(occupancy.classify(line) == int(sonarmap.Occupancy.OCCUPIED))
distance = np.linalg.norm(line - start, axis=1)
print(f"line of {distance[-1]:.1f} m: probability {p_line.min():.3f} … {p_line.max():.3f};",
      f"first occupied voxel at {distance[hits[0]]:.2f} m" if len(hits) else "no occupied voxel on it")
