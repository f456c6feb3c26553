"""sonarmap.Mapper, the streaming engine, from Python: the same map as `sonarmap map` when fed the
same data, change notifications that name the blocks that changed, drops that are counted, and
queries while frames are integrated on the Mapper's threads."""
import os
import sys
import threading

import numpy as np
import pytest

import sonarmap
from conftest import assert_same_map


def blocking_config():
    """What `sonarmap map` sets for a recorded dataset: never drop a frame, keep every pose."""
    config = sonarmap.MappingConfig()
    config.mapper.overload = sonarmap.OverloadPolicy.BLOCK
    config.mapper.pose_history_s = 0.0
    return config


def feed(mapper, dataset, config):
    """Every pose first, then every frame in frames.csv order: the batch order of `sonarmap map`."""
    for sample in dataset.poses.samples:
        mapper.push_pose(sample.time, sample.pose)
    for frame in dataset.frames:
        mapper.push_frame(frame.sensor, frame.time, sonarmap.read_png(dataset.image_path(frame)))
    mapper.finish()


def test_mapper_reproduces_the_cli_map_and_notifies_every_frame(lakebed, lakebed_map):
    dataset = sonarmap.read_dataset(lakebed)
    config = blocking_config()
    mapper = sonarmap.Mapper(config, dataset.sensors)
    updates = []
    mapper.set_frame_callback(updates.append)
    feed(mapper, dataset, config)

    assert_same_map(mapper.snapshot(), sonarmap.load_map(os.path.join(lakebed_map, "map.vdb")))
    assert [u["sequence"] for u in updates] == list(range(len(dataset.frames)))
    stats = mapper.stats()
    assert stats["sensors"][0]["applied"] == len(dataset.frames)
    assert stats["sensors"][0]["dropped_overload"] == 0
    assert stats["latency"]["count"] == len(dataset.frames)

    # The notified blocks are exactly the map's blocks (every block was changed by some frame) …
    notified = {tuple(b) for u in updates for b in u["changed_blocks"]}
    voxels = mapper.snapshot().voxels()
    assert notified == {tuple(b) for b in voxels["index"] // mapper.snapshot().block_size}
    # … and take_changed_blocks hands the same set out once.
    assert {tuple(b) for b in mapper.take_changed_blocks()} == notified
    assert len(mapper.take_changed_blocks()) == 0


def test_vectorised_queries_equal_the_snapshot(lakebed):
    dataset = sonarmap.read_dataset(lakebed)
    config = blocking_config()
    mapper = sonarmap.Mapper(config, dataset.sensors)
    feed(mapper, dataset, config)
    snap = mapper.snapshot()
    centres = snap.voxels()["centre"]
    np.testing.assert_array_equal(mapper.probability(centres), snap.probability(centres))
    np.testing.assert_array_equal(mapper.classify(centres), snap.classify(centres))
    grid = centres[:12].reshape(3, 4, 3)
    assert mapper.log_odds(grid).shape == (3, 4)
    # Rays straight down onto occupied columns, against the brute-force first occupied voxel below.
    v = snap.voxels()
    occupied = v["index"][snap.classify(v["centre"]) == int(sonarmap.Occupancy.OCCUPIED)]
    assert len(occupied) > 0
    for column_xy in occupied[:: max(1, len(occupied) // 20), :2]:
        column = occupied[(occupied[:, 0] == column_xy[0]) & (occupied[:, 1] == column_xy[1])]
        top = column[:, 2].max()
        origin = (np.array([column_xy[0], column_xy[1], top + 20]) + 0.5) * snap.voxel_size
        hit = mapper.raycast(origin, np.array([0.0, 0.0, -1.0]), 50.0)
        assert hit is not None
        assert tuple(hit[0]) == (column_xy[0], column_xy[1], top)
        assert hit[1] == pytest.approx(19.5 * snap.voxel_size)
    assert mapper.raycast(origin, np.array([0.0, 0.0, 1.0]), 50.0) is None  # nothing above the map


def test_overload_drops_the_oldest_and_counts_it(lakebed):
    dataset = sonarmap.read_dataset(lakebed)
    config = sonarmap.MappingConfig()
    config.mapper.queue_capacity = 1
    mapper = sonarmap.Mapper(config, dataset.sensors)
    # No pose yet: every frame waits, and each new one pushes the one before out of the queue.
    for frame in dataset.frames:
        mapper.push_frame(frame.sensor, frame.time, sonarmap.read_png(dataset.image_path(frame)))
    mapper.wait_idle()
    s = mapper.stats()["sensors"][0]
    assert s["pushed"] == len(dataset.frames)
    assert s["dropped_overload"] == len(dataset.frames) - 1
    assert s["queued"] == 1
    mapper.finish()  # the last frame never got a pose
    assert mapper.stats()["sensors"][0]["dropped_pose_timeout"] == 1
    assert mapper.snapshot().block_count == 0


def test_bad_input_raises_with_the_library_message(lakebed):
    dataset = sonarmap.read_dataset(lakebed)
    mapper = sonarmap.Mapper(sonarmap.MappingConfig(), dataset.sensors)
    frame = dataset.frames[0]
    image = sonarmap.read_png(dataset.image_path(frame))
    with pytest.raises(ValueError, match="nosuch"):
        mapper.push_frame("nosuch", frame.time, image)
    with pytest.raises(ValueError):
        mapper.push_frame(frame.sensor, frame.time, image[:-1])  # one range bin short
    with pytest.raises(ValueError):
        mapper.push_pose(float("nan"), dataset.poses.samples[0].pose)
    with pytest.raises(ValueError):
        mapper.push_pose(0.0, [0, 0, 0], [2.0, 0, 0, 0])  # not a unit quaternion
    assert mapper.stats()["sensors"][0]["rejected"] == 1
    assert mapper.stats()["poses_rejected"] == 2
    with pytest.raises(ValueError):
        sonarmap.Mapper(sonarmap.MappingConfig(), [])


def test_queries_from_another_thread_while_it_integrates(lakebed):
    """The GIL is released while the Mapper waits, so a Python thread can query during integration."""
    dataset = sonarmap.read_dataset(lakebed)
    config = blocking_config()
    mapper = sonarmap.Mapper(config, dataset.sensors)
    seen = []
    stop = threading.Event()
    point = np.array([dataset.poses.samples[0].pose.position])

    def query():
        while not stop.is_set():
            seen.append(float(mapper.probability(point)[0]))

    reader = threading.Thread(target=query)
    reader.start()
    try:
        feed(mapper, dataset, config)
    finally:
        stop.set()
        reader.join()
    assert seen and all(0.0 <= p <= 1.0 for p in seen)


def test_callback_errors_do_not_stop_the_mapper(lakebed):
    dataset = sonarmap.read_dataset(lakebed)
    config = blocking_config()
    mapper = sonarmap.Mapper(config, dataset.sensors)
    calls = []

    def failing(update):
        calls.append(update["sequence"])
        raise RuntimeError("callback failed on purpose")

    mapper.set_frame_callback(failing)
    reported = []
    previous = sys.unraisablehook
    sys.unraisablehook = lambda u: reported.append(str(u.exc_value))
    try:
        feed(mapper, dataset, config)
    finally:
        sys.unraisablehook = previous
    assert len(calls) == len(dataset.frames)
    assert reported == ["callback failed on purpose"] * len(dataset.frames)
    assert mapper.stats()["sensors"][0]["applied"] == len(dataset.frames)


def test_reset_map_continues_from_a_copy(lakebed, lakebed_map):
    saved = sonarmap.load_map(os.path.join(lakebed_map, "map.vdb"))
    dataset = sonarmap.read_dataset(lakebed)
    mapper = sonarmap.Mapper(sonarmap.MappingConfig(), dataset.sensors)
    before = saved.checksum()
    mapper.reset_map(saved)
    assert_same_map(mapper.snapshot(), saved)
    mapper.clear_map()
    assert mapper.snapshot().block_count == 0
    assert saved.checksum() == before  # the caller's map is untouched
