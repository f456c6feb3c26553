"""The distance field against brute force over the map's voxels; planned paths keep their clearance."""
import numpy as np
import pytest

import sonarmap


@pytest.fixture(scope="module")
def example_map():
    sonar, image, _ = sonarmap.example_image()
    cfg = sonarmap.OccupancyMapConfig()
    cfg.voxel_size = 0.2
    m = sonarmap.OccupancyMap(cfg)
    stats = sonarmap.TensorIntegrator().integrate(m, sonar, sonarmap.Pose.from_roll_pitch_yaw([0, 0, 1], pitch=0.35), image)
    assert m.count_occupied() > 0
    return m, stats


def test_distances_equal_brute_force(example_map):
    m, _ = example_map
    cfg = sonarmap.EsdfConfig()
    cfg.unknown_is_occupied = False  # obstacles = the occupied voxels only, so brute force is simple
    cfg.max_distance = 2.0
    esdf = sonarmap.EsdfMap(m, cfg)
    esdf.rebuild()
    s = m.voxel_size
    obstacles = m.occupied_voxels()["centre"]
    v = m.voxels()
    rng = np.random.default_rng(2)
    free = v["centre"][(v["log_odds"] < m.occupied_log_odds)]
    queries = free[rng.integers(0, len(free), 300)]
    d = np.sqrt(((queries[:, None, :] - obstacles[None, :, :]) ** 2).sum(axis=2)).min(axis=1)
    want = np.minimum(d - s / 2, cfg.max_distance)
    got = esdf.distance(queries)
    # Parent propagation never reports less than the true distance (its parent is a real obstacle
    # voxel) and is exact almost everywhere; measured here: 299 of 300 equal, one 0.09 m above
    # (less than a voxel), a known limit of FIESTA-style propagation over 26 neighbours.
    assert (got >= want - 1e-9).all()
    assert (got <= want + s + 1e-9).all()
    assert (want > 0).all() and (want < cfg.max_distance).any()
    assert (esdf.distance(obstacles[:50]) < 0).all()


def test_incremental_update_from_touched_blocks_equals_rebuild(example_map):
    m, stats = example_map
    assert stats["touched_blocks"].shape[1] == 3 and len(stats["touched_blocks"]) == m.block_count
    a, b = sonarmap.EsdfMap(m), sonarmap.EsdfMap(m)
    a.rebuild()
    b.update(stats["touched_blocks"])
    pts = m.voxels()["centre"][::97]
    np.testing.assert_array_equal(a.distance(pts), b.distance(pts))


def test_local_radius_defers_far_blocks_and_flush_processes_them(example_map):
    m, stats = example_map
    cfg = sonarmap.EsdfConfig()
    cfg.local_radius = 1.0
    e = sonarmap.EsdfMap(m, cfg)
    touched = stats["touched_blocks"]
    far = e.update(touched, vehicle=[500.0, 500.0, 500.0])  # no block within reach: all wait
    assert far["blocks_deferred"] == len(touched) == e.pending_blocks
    assert far["blocks_checked"] == 0 and far["pending_scanned"] == 0  # nothing pending near the vehicle
    near = e.update(np.zeros((0, 3), dtype=np.int64), vehicle=m.voxels()["centre"][0])
    assert 0 < near["pending_scanned"] <= len(touched)  # only the pending blocks around the vehicle are looked at
    assert near["blocks_checked"] > 0 and e.pending_blocks == len(touched) - near["blocks_checked"]
    flushed = e.flush_pending()
    assert flushed["blocks_checked"] == len(touched) - near["blocks_checked"] and e.pending_blocks == 0
    full = sonarmap.EsdfMap(m, sonarmap.EsdfConfig())
    full.rebuild()
    pts = m.voxels()["centre"][::97]
    np.testing.assert_array_equal(e.distance(pts), full.distance(pts))


def test_planned_path_keeps_its_clearance(example_map):
    m, _ = example_map
    cfg = sonarmap.EsdfConfig()
    cfg.unknown_is_occupied = False
    esdf = sonarmap.EsdfMap(m, cfg)
    esdf.rebuild()
    pc = sonarmap.PlannerConfig()
    pc.radius, pc.margin = 0.3, 0.2
    free = m.voxels()["centre"]
    ok = free[esdf.distance(free) >= 1.0]
    start, goal = ok[np.argmin(ok[:, 1])], ok[np.argmax(ok[:, 1])]
    r = sonarmap.plan_path(esdf, start, goal, pc)
    assert r["success"], r["message"]
    path = r["path"]
    np.testing.assert_array_equal(path[0], start)
    np.testing.assert_array_equal(path[-1], goal)
    assert r["length"] >= r["straight_line_length"] - 1e-9
    seg = np.concatenate([p + np.linspace(0, 1, 50)[:, None] * (q - p) for p, q in zip(path[:-1], path[1:])])
    assert esdf.distance(seg).min() >= pc.radius + pc.margin
    with pytest.raises(ValueError, match="start"):
        sonarmap.plan_path(esdf, m.occupied_voxels()["centre"][0], goal, pc)  # inside an obstacle


def test_mapping_config_carries_the_esdf_section():
    cfg = sonarmap.MappingConfig.from_yaml("esdf: {max_distance_m: 3.5, unknown_is_occupied: false}\n")
    assert cfg.esdf.max_distance == 3.5 and not cfg.esdf.unknown_is_occupied
    assert cfg.esdf.track_radius == sonarmap.EsdfConfig().track_radius  # the rest stays at the defaults
    assert "esdf:" in cfg.to_yaml() and "max_distance_m: 3.5" in cfg.to_yaml()
    with pytest.raises(RuntimeError, match=r"esdf.max_distance_m"):
        sonarmap.MappingConfig.from_yaml("esdf: {max_distance_m: -1}\n")


def test_negative_side_is_capped_at_max_negative_distance(example_map):
    m, _ = example_map
    assert sonarmap.EsdfConfig().max_negative_distance == 0.5
    cfg = sonarmap.EsdfConfig()
    cfg.max_negative_distance = 0.3  # unknown space is an obstacle (the default)
    esdf = sonarmap.EsdfMap(m, cfg)
    esdf.rebuild()
    d = esdf.distance(m.voxels()["centre"])
    assert d.min() >= -0.3 - 1e-9 and d.max() <= cfg.max_distance + 1e-9
    # Outside the blocks: the unknown class's extreme, the cap (as deep unknown voxels inside them).
    assert esdf.distance(np.array([[1e3, 1e3, 1e3]]))[0] == pytest.approx(-0.3)
    parsed = sonarmap.MappingConfig.from_yaml("esdf: {max_negative_distance_m: 0.3}\n")
    assert parsed.esdf.max_negative_distance == 0.3
    with pytest.raises(RuntimeError, match=r"esdf.max_negative_distance_m"):
        sonarmap.MappingConfig.from_yaml("esdf: {max_negative_distance_m: 0}\n")
