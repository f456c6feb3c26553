"""The simulator and the metrics through Python equal `sonarmap simulate` and `sonarmap evaluate`."""
import json
import os
import threading

import numpy as np

import sonarmap
from conftest import run_cli


def test_simulate_dataset_equals_the_cli(tmp_path, lakebed):
    summary = sonarmap.simulate_dataset("lakebed", str(tmp_path / "py"), frames=3)
    assert summary["frames"] == 3
    for name in ("poses.csv", "frames.csv", "dataset.yaml"):
        assert (tmp_path / "py" / name).read_bytes() == open(os.path.join(lakebed, name), "rb").read(), name
    ds = sonarmap.read_dataset(str(tmp_path / "py"))
    for f in ds.frames:
        np.testing.assert_array_equal(sonarmap.read_png(ds.image_path(f)), sonarmap.read_png(os.path.join(lakebed, f.image)))
    assert "lakebed" in sonarmap.builtin_scenario_names()


def test_render_is_deterministic_and_sees_the_floor(lakebed):
    scene = sonarmap.load_scene(os.path.join(lakebed, "ground_truth", "scene.yaml"))
    ds = sonarmap.read_dataset(lakebed)
    sonar = ds.sensors[0]
    pose = ds.poses.at(ds.frames[0].time) * sonar.mounting
    simulator = sonarmap.SonarSimulator(scene)
    a, b = simulator.render(sonar, pose, 7), simulator.render(sonar, pose, 7)
    assert a.shape == (sonar.range_bins, sonar.beams)
    np.testing.assert_array_equal(a, b)
    assert sonarmap.SonarSimulator(scene).render_intensity(sonar, pose).max() > 0


def test_evaluate_map_equals_the_cli(lakebed, lakebed_map, tmp_path):
    run_cli("evaluate", lakebed_map, "--ground-truth", lakebed, "--json", tmp_path / "e.json")
    want = json.loads((tmp_path / "e.json").read_text())
    m = sonarmap.load_map(os.path.join(lakebed_map, "map.vdb"))
    scene = sonarmap.load_scene(os.path.join(lakebed, "ground_truth", "scene.yaml"))
    ds = sonarmap.read_dataset(lakebed)
    frames = [sonarmap.FrameView(ds.sensor(f.sensor), ds.poses.at(f.time) * ds.sensor(f.sensor).mounting) for f in ds.frames]
    got = sonarmap.evaluate_map(m, scene, frames)
    for section in ("headline", "classes", "recall"):
        assert got[section] == want[section], section
    assert got["classes"]["occupied"] > 0
    pts = m.occupied_voxels()["centre"][:50]
    assert (scene.distance_to_surface(pts) >= 0).all()


def test_analytic_ground_truth_distances():
    truth = sonarmap.AnalyticGroundTruth()
    truth.add_plane([0, 0, 0], [0, 0, 1]).add_vertical_cylinder(5, 0, 1.0, -1, 3, "pylon")
    d = truth.distance_to_surface(np.array([[0, 0, 2.0], [5, 3, 2.0], [20, 0, -0.5]]))
    np.testing.assert_allclose(d, [2.0, 2.0, 0.5])
    assert truth.inside_solid(np.array([[0, 0, -1.0], [5, 0, 2.0], [0, 0, 1.0]])).tolist() == [True, True, False]
    assert [o.name for o in truth.objects()] == ["pylon"]


def test_integration_releases_the_gil():
    """While one thread integrates a large frame, the main thread keeps running Python code."""
    sonar = sonarmap.SonarDescription.uniform("big", 512, np.radians(60), 720, 0.5, 10.0, np.radians(12))
    image = np.zeros((720, 512), dtype=np.uint8)
    image[400:420, :] = 200  # a floor-like band of returns
    cfg = sonarmap.TensorIntegratorConfig()
    cfg.preprocess.downsample = 1
    integrator, m = sonarmap.TensorIntegrator(cfg), sonarmap.OccupancyMap()
    started = threading.Event()

    def work():
        started.set()
        integrator.integrate(m, sonar, sonarmap.Pose(), image)

    t = threading.Thread(target=work)
    t.start()
    started.wait()
    spins = 0
    while t.is_alive():
        spins += 1
    t.join()
    assert m.count_observed() > 0
    # Holding the GIL through the call would leave the main thread only the few switch points
    # before and after it; released, it spins for the whole (≥ 50 ms) integration.
    assert spins > 1000, spins
