"""Shared fixtures of the sonarmap Python tests.

The tests run against the module in the build tree (run_pytest.sh sets PYTHONPATH) and compare the
bindings with the `sonarmap` command line ($SONARMAP_CLI) built from the same sources: the CLI is
the independent reference for the Python route through the library.
"""
import os
import subprocess

import numpy as np
import pytest

import sonarmap


def cli_path():
    path = os.environ.get("SONARMAP_CLI")
    if not path or not os.path.exists(path):
        pytest.skip("SONARMAP_CLI does not name the sonarmap program")
    return path


def run_cli(*args, check=True):
    """Runs `sonarmap ARGS`; returns the CompletedProcess (text)."""
    return subprocess.run([cli_path(), *map(str, args)], capture_output=True, text=True, check=check)


def cli_error(*args):
    """The message the CLI prints for a failing command, without its 'sonarmap: error: ' prefix."""
    r = run_cli(*args, check=False)
    assert r.returncode != 0, f"sonarmap {' '.join(map(str, args))} succeeded"
    line = r.stderr.strip().splitlines()[-1]
    prefix = "sonarmap: error: "
    assert line.startswith(prefix), r.stderr
    return line[len(prefix):]


@pytest.fixture(scope="session")
def cli():
    return run_cli


@pytest.fixture(scope="session")
def lakebed(tmp_path_factory):
    """A 3-frame simulated lakebed dataset (written by the CLI)."""
    d = tmp_path_factory.mktemp("lakebed") / "ds"
    run_cli("simulate", "lakebed", "-o", d, "--frames", 3, "--quiet")
    return str(d)


@pytest.fixture(scope="session")
def lakebed_map(lakebed, tmp_path_factory):
    """`sonarmap map` of the lakebed dataset with the defaults: the output directory."""
    out = tmp_path_factory.mktemp("lakebed_map") / "out"
    run_cli("map", lakebed, "-o", out, "--quiet")
    return str(out)


def map_python(dataset_dir, config):
    """The `sonarmap map` loop written out in Python, frame by frame: read the PNG, look the vehicle
    pose up at the navigation time, compose it with the sensor's mounting, integrate."""
    dataset = sonarmap.read_dataset(dataset_dir)
    integrators = {s.id: sonarmap.TensorIntegrator(config.integrator_for(s.id)) for s in dataset.sensors}
    sensors = {s.id: s for s in dataset.sensors}
    result = sonarmap.OccupancyMap(config.map)
    nav = config.navigation
    for frame in dataset.frames:
        sonar = sensors[frame.sensor]
        world_from_robot = dataset.poses.at(frame.time + nav.clock_offset_s, nav.max_pose_gap_s)
        image = sonarmap.read_png(dataset.image_path(frame))
        integrators[frame.sensor].integrate(result, sonar, world_from_robot * sonar.mounting, image)
    return result


def assert_same_map(a, b):
    """Bit-identical maps: same parameters, blocks and voxels (the map file's data checksum) and
    the same voxel arrays."""
    assert a.voxel_size == b.voxel_size and a.block_size == b.block_size
    assert a.block_count == b.block_count
    va, vb = a.voxels(), b.voxels()
    for key in ("index", "log_odds", "observations"):
        np.testing.assert_array_equal(va[key], vb[key], err_msg=key)
    assert a.checksum() == b.checksum()
