"""A `sonarmap map` run reproduced frame by frame through Python gives the identical map."""
import os

import numpy as np

import sonarmap
from conftest import assert_same_map, map_python, run_cli


def test_frame_by_frame_python_loop_reproduces_the_cli_map(lakebed, lakebed_map):
    cli_map = sonarmap.load_map(os.path.join(lakebed_map, "map.vdb"))
    py_map = map_python(lakebed, sonarmap.MappingConfig())
    assert cli_map.count_occupied() > 0  # a map with something in it, not two empty ones
    assert_same_map(py_map, cli_map)


def test_run_mapping_reproduces_the_cli_map_and_its_outputs(lakebed, lakebed_map, tmp_path):
    dataset = sonarmap.read_dataset(lakebed)
    config = sonarmap.MappingConfig()
    result = sonarmap.run_mapping(dataset, config)
    assert len(result.frames) == len(dataset.frames) == 3
    assert_same_map(result.map, sonarmap.load_map(os.path.join(lakebed_map, "map.vdb")))
    sonarmap.write_mapping_outputs(result, dataset, config, str(tmp_path), voxels_csv=False)
    assert "voxels.csv" not in os.listdir(tmp_path)
    assert sorted(os.listdir(tmp_path)) == sorted(f for f in os.listdir(lakebed_map) if f != "voxels.csv")
    # The occupied-voxel export is the same file byte for byte.
    with open(tmp_path / "occupied.ply", "rb") as a, open(os.path.join(lakebed_map, "occupied.ply"), "rb") as b:
        assert a.read() == b.read()
    report = sonarmap.mapping_report(result, dataset, config)
    assert report["map"]["occupied_voxels"] == result.map.count_occupied()


def test_two_sonars_with_a_config_file(tmp_path):
    """The bridge (a horizontal and a vertical sonar, each with its mounting) through a config file."""
    ds, out = tmp_path / "bridge", tmp_path / "out"
    cfg = tmp_path / "config.yaml"
    cfg.write_text("map:\n  voxel_size_m: 0.5\n")
    run_cli("simulate", "bridge", "-o", ds, "--frames", 2, "--quiet")
    run_cli("map", ds, "-o", out, "-c", cfg, "--quiet")
    config = sonarmap.load_mapping_config(str(cfg))
    assert config.map.voxel_size == 0.5
    dataset = sonarmap.read_dataset(str(ds))
    assert len(dataset.sensors) == 2
    assert len({f.sensor for f in dataset.frames}) == 2
    py_map = map_python(str(ds), config)
    assert py_map.count_observed() > 0
    assert_same_map(py_map, sonarmap.load_map(str(out / "map.vdb")))

    # The MultiSensorIntegrator is what the pipeline runs: the same map again.
    msc = sonarmap.MultiSensorConfig()
    msc.map = config.map
    multi = sonarmap.MultiSensorIntegrator(msc, [sonarmap.SensorSetup(s, config.integrator_for(s.id)) for s in dataset.sensors])
    for f in dataset.frames:
        pose = dataset.poses.at(f.time, config.navigation.max_pose_gap_s)
        multi.integrate(multi.sensor_index(f.sensor), pose, sonarmap.read_png(dataset.image_path(f)))
    assert_same_map(multi.fused_map(), py_map)
    centres = py_map.voxels()["centre"]
    np.testing.assert_array_equal(multi.fused_probability(centres), py_map.probability(centres))
