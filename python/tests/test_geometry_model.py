"""Geometry against closed forms; the sensor model's tensor against `sonarmap tensor`; preprocessing."""
import json
import math
import os

import numpy as np
import pytest

import sonarmap
from conftest import run_cli


def test_pose_composition_inverse_and_matrix():
    a = sonarmap.Pose.from_roll_pitch_yaw([1, 2, 3], roll=0.1, pitch=-0.2, yaw=0.7)
    b = sonarmap.Pose.from_roll_pitch_yaw([-1, 0.5, 0], yaw=-1.2)
    np.testing.assert_allclose((a * b).matrix(), a.matrix() @ b.matrix(), atol=1e-12)
    np.testing.assert_allclose((a * a.inverse()).matrix(), np.eye(4), atol=1e-12)
    np.testing.assert_allclose(sonarmap.Pose.from_matrix(a.matrix()).matrix(), a.matrix(), atol=1e-12)
    np.testing.assert_allclose(a.roll_pitch_yaw, (0.1, -0.2, 0.7), atol=1e-12)
    pts = np.random.default_rng(1).normal(size=(5, 3))
    np.testing.assert_allclose(a * pts, pts @ a.rotation_matrix.T + a.position, atol=1e-12)
    # R = Rz(yaw) Ry(pitch) Rx(roll); in ENU a positive pitch tilts the boresight (x) down.
    down = sonarmap.Pose.from_roll_pitch_yaw([0, 0, 0], pitch=0.5)
    fwd = down * np.array([1.0, 0, 0])
    np.testing.assert_allclose(fwd, [math.cos(0.5), 0, -math.sin(0.5)], atol=1e-12)
    with pytest.raises(ValueError):
        sonarmap.Pose.from_matrix(np.diag([2.0, 1, 1, 1]))


def test_pose_interpolation_and_record():
    a = sonarmap.Pose.from_roll_pitch_yaw([0, 0, 0], yaw=0.0)
    b = sonarmap.Pose.from_roll_pitch_yaw([2, 4, -2], yaw=1.0)
    mid = sonarmap.Pose.interpolate(a, b, 0.25)
    np.testing.assert_allclose(mid.position, [0.5, 1.0, -0.5], atol=1e-12)
    np.testing.assert_allclose(mid.roll_pitch_yaw, (0, 0, 0.25), atol=1e-12)  # slerp about one axis
    rec = sonarmap.PoseRecord([10.0, 12.0], [a, b])
    assert len(rec) == 2 and rec.start_time == 10.0 and rec.end_time == 12.0
    np.testing.assert_allclose(rec.at(10.5).matrix(), mid.matrix(), atol=1e-12)
    with pytest.raises(sonarmap.PoseLookupError):
        rec.at(11.0, max_gap=1.0)  # the samples around it are 2 s apart
    with pytest.raises(ValueError):
        sonarmap.PoseRecord([1.0, 1.0], [a, b])


def test_sonar_bearing_table_and_projection():
    fov, beams = math.radians(60), 8
    s = sonarmap.SonarDescription.uniform("s", beams, fov, 100, 0.5, 10.5, math.radians(12))
    spacing = fov / beams
    np.testing.assert_allclose(s.bearings, -fov / 2 + spacing * (np.arange(beams) + 0.5), atol=1e-12)
    np.testing.assert_allclose(s.azimuth_to_beam(s.bearings), np.arange(beams), atol=1e-9)
    np.testing.assert_allclose(s.beam_to_azimuth([0.5, 3.25]), -fov / 2 + spacing * np.array([1.0, 3.75]), atol=1e-12)
    assert s.field_of_view == pytest.approx(fov) and s.bin_size == pytest.approx(0.1)
    np.testing.assert_allclose(s.bin_centres[:2], [0.55, 0.65])
    np.testing.assert_allclose(s.range_to_bin([0.55, 10.45]), [0, 99], atol=1e-9)
    # A sonar 1 m above the floor pitched 30° down sees the floor at 2 m on its centre beam (README).
    pose = sonarmap.Pose.from_roll_pitch_yaw([0, 0, 1], pitch=math.radians(30))
    floor_point = np.array([[math.sqrt(3), 0, 0]])
    rae = s.project(floor_point, pose)
    np.testing.assert_allclose(rae[0], [2.0, 0.0, 0.0], atol=1e-12)
    r, az, el = 5.0, 0.2, -0.1
    p = sonarmap.from_spherical([r, az, el])
    np.testing.assert_allclose(p, [r * math.cos(az) * math.cos(el), r * math.sin(az) * math.cos(el), r * math.sin(el)])
    np.testing.assert_allclose(sonarmap.to_spherical(p), [r, az, el], atol=1e-12)
    inside = s.in_field_of_view(np.array([[5, 0, 0], [5, 5, 0], [0.2, 0, 0], [5, 0, 1.0]]))
    assert inside.tolist() == [True, False, False, False]
    assert s.downsampled(2).beams == 4 and s.downsampled(2).range_bins == 50


def test_tensor_equals_the_clis_tensor(tmp_path):
    out = tmp_path / "t.npy"
    run_cli("tensor", "--example", "-o", out)
    want = np.load(out)
    axes = json.loads((tmp_path / "t.json").read_text())
    sonar, image, _ = sonarmap.example_image()
    t = sonarmap.image_tensor(sonar, image)
    np.testing.assert_array_equal(t.values, want)
    assert list(t.shape) == axes["shape"]
    np.testing.assert_array_equal(t.ranges, axes["axes"]["range_bin_centres_m"])
    np.testing.assert_array_equal(t.azimuths, axes["axes"]["beam_azimuths_rad"])
    np.testing.assert_array_equal(t.elevations, axes["axes"]["elevation_levels_rad"])
    assert t.returns == axes["returns"]
    # The same tensor from the preprocessed image and the pooled sonar, by every scheme.
    pre = sonarmap.preprocess_image(image)
    for scheme in (sonarmap.TensorScheme.SEPARABLE, sonarmap.TensorScheme.DIRECT):
        t2 = sonarmap.build_probability_tensor(sonar.downsampled(2), pre, sonarmap.SensorModelConfig(), scheme)
        np.testing.assert_allclose(t2.values, want, atol=1e-5)
    assert t.interpolate(1.0, 2.0, 3.0) == t.values[1, 2, 3]


def test_preprocessing_against_numpy():
    rng = np.random.default_rng(5)
    img = rng.integers(0, 256, size=(9, 7)).astype(np.uint8)
    floored = sonarmap.floor_image(img, 100)
    np.testing.assert_array_equal(floored, np.where(img < 100, 0, img).astype(np.float32))
    pooled = sonarmap.pool_image(img, 3, sonarmap.PoolingMode.PERCENTILE, 80.0)
    assert pooled.shape == (3, 3)
    ref = np.array([[np.percentile(img[3 * r:3 * r + 3, 3 * c:3 * c + 3], 80) for c in range(3)] for r in range(3)])
    np.testing.assert_allclose(pooled, ref.astype(np.float32), rtol=1e-6)
    cfg = sonarmap.PreprocessConfig()
    cfg.detection.detector, cfg.detection.floor_threshold, cfg.detection.min_neighbours = sonarmap.DetectorKind.FLOOR, 100, 0
    cfg.downsample = 1
    np.testing.assert_array_equal(sonarmap.detect_returns(img, cfg), img >= 100)
    np.testing.assert_allclose(sonarmap.logistic(sonarmap.logit([0.2, 0.7])), [0.2, 0.7])


def test_noise_floor_detection_equals_the_cli_detect_mask(lakebed, tmp_path):
    """detect_returns with the noise-floor detector gives `sonarmap detect`'s mask pixel for pixel."""
    dataset = sonarmap.read_dataset(lakebed)
    image_path = dataset.image_path(dataset.frames[0])
    cfg_path = tmp_path / "noise_floor.yaml"
    cfg_path.write_text("preprocess:\n  detector: noise_floor\n  downsample: 1\n")
    mask_path = tmp_path / "mask.png"
    run_cli("detect", image_path, "--sonar", os.path.join(lakebed, "dataset.yaml"), "-c", cfg_path, "-o", mask_path)
    cfg = sonarmap.load_mapping_config(str(cfg_path)).integrator.preprocess
    assert cfg.detection.detector == sonarmap.DetectorKind.NOISE_FLOOR
    ours = sonarmap.detect_returns(sonarmap.read_png(image_path), cfg)
    cli = sonarmap.read_png(str(mask_path)) > 0
    assert 0 < cli.sum() < cli.size  # a mask with returns and background, not a trivial one
    np.testing.assert_array_equal(ours > 0, cli)
