"""Vectorised map queries equal the C++ point queries and a plain reference built from the voxel arrays."""
import os

import numpy as np
import pytest

import sonarmap


@pytest.fixture(scope="module")
def cli_map(lakebed_map):
    return sonarmap.load_map(os.path.join(lakebed_map, "map.vdb"))


def query_points(m, n=4000, seed=3):
    """Observed voxel centres, random points inside the observed box, and points far outside it."""
    rng = np.random.default_rng(seed)
    lo, hi = m.summary()["observed_box"]
    inside = rng.uniform(lo, hi, size=(n, 3))
    outside = rng.uniform(-1000, 1000, size=(200, 3)) + 5000.0
    centres = m.voxels()["centre"]
    return np.concatenate([centres[rng.integers(0, len(centres), n)], inside, outside])


def test_vectorised_probability_equals_the_point_query(cli_map):
    pts = query_points(cli_map)
    got = cli_map.probability(pts)
    assert got.shape == (len(pts),) and got.dtype == np.float64
    want = np.array([cli_map.probability_at(*p) for p in pts])
    np.testing.assert_array_equal(got, want)
    assert (got == 0.5).any() and (got != 0.5).any()


def encode(index):
    """One int64 key per voxel index (|index| < 2^20 on every axis)."""
    i = np.asarray(index, dtype=np.int64) + (1 << 20)
    assert (i >= 0).all() and (i < (1 << 21)).all()
    return (i[..., 0] << 42) | (i[..., 1] << 21) | i[..., 2]


def test_queries_equal_a_reference_from_the_voxel_arrays(cli_map):
    """Reference in plain NumPy: look floor(p / s) up among voxels()' indices, logistic by hand."""
    v = cli_map.voxels()
    keys = encode(v["index"])
    order = np.argsort(keys)
    sorted_keys = keys[order]
    pts = query_points(cli_map)
    q = encode(np.floor(pts / cli_map.voxel_size).astype(np.int64))
    pos = np.minimum(np.searchsorted(sorted_keys, q), len(keys) - 1)
    found = sorted_keys[pos] == q
    assert found.any() and not found.all()
    l = np.where(found, v["log_odds"][order][pos], np.float32(0))
    n = np.where(found, v["observations"][order][pos], 0)
    np.testing.assert_array_equal(cli_map.log_odds(pts), l)
    np.testing.assert_array_equal(cli_map.observations(pts), n)
    want_p = np.where(n > 0, 1.0 / (1.0 + np.exp(-l.astype(np.float64))), 0.5)
    np.testing.assert_allclose(cli_map.probability(pts), want_p, rtol=1e-15, atol=1e-15)
    tau = np.float32(cli_map.occupied_log_odds)
    want_c = np.full(len(pts), int(sonarmap.Occupancy.UNKNOWN), dtype=np.uint8)
    want_c[(n > 0) & (l >= tau)] = int(sonarmap.Occupancy.OCCUPIED)
    want_c[(n > 0) & (l <= -tau)] = int(sonarmap.Occupancy.FREE)
    np.testing.assert_array_equal(cli_map.classify(pts), want_c)
    assert (want_c == int(sonarmap.Occupancy.OCCUPIED)).any() and (want_c == int(sonarmap.Occupancy.FREE)).any()
    np.testing.assert_array_equal(cli_map.voxel_index(pts), np.floor(pts / cli_map.voxel_size).astype(np.int64))


def test_query_shapes_follow_the_points(cli_map):
    c = cli_map.voxels()["centre"][:12]
    grid = c.reshape(3, 4, 3)
    assert cli_map.probability(grid).shape == (3, 4)
    np.testing.assert_array_equal(cli_map.probability(grid).ravel(), cli_map.probability(c))
    assert cli_map.probability(c[0]).shape == ()
    assert float(cli_map.probability(c[0])) == cli_map.probability_at(*c[0])
    # float32 and Fortran-ordered points are converted once, with the same answers.
    np.testing.assert_array_equal(cli_map.classify(np.asfortranarray(c)), cli_map.classify(c))
    np.testing.assert_array_equal(cli_map.observations(c.astype(np.float32).astype(np.float64)),
                                  cli_map.observations(c.astype(np.float32)))


def test_occupied_voxels_and_counts(cli_map):
    v, occ = cli_map.voxels(), cli_map.occupied_voxels()
    assert len(occ["log_odds"]) == cli_map.count_occupied() > 0
    assert len(v["log_odds"]) == cli_map.count_observed() == cli_map.summary()["observed"]
    assert (occ["log_odds"] >= cli_map.occupied_log_odds).all()
    np.testing.assert_allclose(v["centre"], (v["index"] + 0.5) * cli_map.voxel_size, rtol=0, atol=1e-12)
    assert (cli_map.classify(occ["centre"]) == int(sonarmap.Occupancy.OCCUPIED)).all()
