"""Errors arrive as Python exceptions with the CLI's messages; dtypes, strides and no-copy views."""
import os

import numpy as np
import pytest

import sonarmap
from conftest import cli_error, run_cli


def test_missing_map_file_message_is_the_clis(tmp_path):
    missing = str(tmp_path / "nope.vdb")
    with pytest.raises(RuntimeError) as e:
        sonarmap.load_map(missing)
    assert str(e.value) == cli_error("info", missing)


def test_missing_dataset_message_is_the_clis(tmp_path):
    missing = str(tmp_path / "nothing")
    with pytest.raises((ValueError, RuntimeError)) as e:
        sonarmap.read_dataset(missing)
    assert str(e.value) == cli_error("map", missing, "-o", tmp_path / "out")


def test_bad_config_key_message_is_the_clis(tmp_path):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text("map:\n  voxel_sise_m: 0.2\n")
    with pytest.raises((ValueError, RuntimeError)) as e:
        sonarmap.load_mapping_config(str(cfg))
    assert str(e.value) == cli_error("config", "--check", cfg)
    assert "voxel_sise_m" in str(e.value) and "bad.yaml" in str(e.value)
    with pytest.raises(RuntimeError, match=r"<string> \(line 1\): map.voxel_size_m"):
        sonarmap.MappingConfig.from_yaml("map:\n  voxel_size_m: -1\n")


def test_pose_lookup_outside_the_record(lakebed):
    ds = sonarmap.read_dataset(lakebed)
    with pytest.raises(sonarmap.PoseLookupError):
        ds.poses.at(ds.poses.end_time + 100.0)
    assert issubclass(sonarmap.PoseLookupError, RuntimeError)


def test_image_of_the_wrong_size_or_dtype():
    sonar, image, _ = sonarmap.example_image()
    m = sonarmap.OccupancyMap()
    integrator = sonarmap.TensorIntegrator()
    with pytest.raises(ValueError, match="range bins|beams|match|size"):
        integrator.integrate(m, sonar, sonarmap.Pose(), image[:-3])
    with pytest.raises(TypeError, match="int64"):
        integrator.integrate(m, sonar, sonarmap.Pose(), image.astype(np.int64))
    with pytest.raises(ValueError, match="2-D"):
        integrator.integrate(m, sonar, sonarmap.Pose(), image[None])
    with pytest.raises(ValueError, match="last axis"):
        m.probability(np.zeros((4, 2)))
    bad = sonarmap.OccupancyMapConfig()
    bad.voxel_size = 0
    with pytest.raises(ValueError, match="map.voxel_size_m"):
        sonarmap.OccupancyMap(bad)


def integrate_example(image):
    sonar, _, _ = sonarmap.example_image()
    m = sonarmap.OccupancyMap()
    sonarmap.TensorIntegrator().integrate(m, sonar, sonarmap.Pose.from_roll_pitch_yaw([0, 0, 1], pitch=0.35), image)
    return m


def test_dtypes_and_strided_images_give_the_same_map():
    _, image, _ = sonarmap.example_image()
    assert image.dtype == np.uint8
    reference = integrate_example(image)
    assert reference.count_occupied() > 0
    variants = {
        "uint16": image.astype(np.uint16),
        "float32": image.astype(np.float32),
        "float64": image.astype(np.float64),
        "fortran": np.asfortranarray(image),
        "strided": np.repeat(image, 2, axis=1)[:, ::2],  # a non-contiguous view
        "transposed twice": np.ascontiguousarray(image.T).T,
    }
    assert not variants["strided"].flags.c_contiguous
    for name, img in variants.items():
        assert integrate_example(img).checksum() == reference.checksum(), name


def test_png_round_trip_keeps_the_bit_depth(tmp_path):
    img16 = (np.arange(6 * 5, dtype=np.uint16).reshape(6, 5) * 2000)
    sonarmap.write_png(str(tmp_path / "a.png"), img16, 16)
    back = sonarmap.read_png(str(tmp_path / "a.png"))
    assert back.dtype == np.uint16
    np.testing.assert_array_equal(back, img16)
    sonarmap.write_png(str(tmp_path / "b.png"), img16 // 257, 8)
    back8 = sonarmap.read_png(str(tmp_path / "b.png"))
    assert back8.dtype == np.uint8
    np.testing.assert_array_equal(back8, img16 // 257)
    with pytest.raises(RuntimeError, match="c.png"):
        sonarmap.read_png(str(tmp_path / "c.png"))


def test_results_are_views_not_copies():
    sonar, image, _ = sonarmap.example_image()
    t = sonarmap.image_tensor(sonar, image)
    a, b = t.values, t.values
    assert a.dtype == np.float32 and a.shape == t.shape
    assert not a.flags.owndata and np.shares_memory(a, b)  # both view the tensor's own storage
    a[0, 0, 0] += 1.0
    assert b[0, 0, 0] == a[0, 0, 0]
    pre = sonarmap.preprocess_image(image)
    assert pre.dtype == np.float32 and not pre.flags.owndata and pre.base is not None
    del t
    assert np.isfinite(a).all()  # the view keeps the tensor alive


def test_map_file_save_load_export(tmp_path):
    _, image, _ = sonarmap.example_image()
    m = integrate_example(image)
    path = str(tmp_path / "m.vdb")
    m.save(path)
    back = sonarmap.OccupancyMap.load(path)
    assert back.checksum() == m.checksum()
    for fmt, name in (("csv", "m.csv"), ("ply", "m.ply"), ("octomap", "m.bt"), ("vdb", "v.vdb")):
        m.export(str(tmp_path / name), fmt)
        assert os.path.getsize(tmp_path / name) > 0
    lines = (tmp_path / "m.csv").read_text().splitlines()
    assert lines[0] == "x,y,z,log_odds,probability" and len(lines) - 1 == m.count_observed()
    info = run_cli("info", path).stdout
    assert str(m.count_occupied()) in info
    with pytest.raises(ValueError):
        m.export(str(tmp_path / "x.foo"), "foo")
