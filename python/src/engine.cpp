// sonarmap.Mapper: the streaming occupancy server (engine/mapper.h) for Python. Poses and frames are
// pushed from Python; preparation and integration run on the Mapper's own threads, so every call
// that can wait (a blocking push, wait_idle, finish, destruction) releases the GIL, and the frame
// callback takes it back on the integration thread.
#include <memory>
#include <string>

#include "bindings.h"
#include "sonarmap/engine/mapper.h"

namespace sonarmap::python {
namespace {

using engine::Mapper;

py::array_t<std::int64_t> blockArray(const std::vector<map::Index3>& blocks) {
  std::vector<std::int64_t> flat;
  flat.reserve(3 * blocks.size());
  for (const auto& b : blocks) flat.insert(flat.end(), {b.x(), b.y(), b.z()});
  return arrayFromVector(std::move(flat), {static_cast<py::ssize_t>(blocks.size()), 3});
}

py::dict updateDict(const engine::FrameUpdate& u) {
  py::dict d;
  d["sequence"] = u.sequence;
  d["sensor"] = u.sensor;
  d["time"] = u.time;
  d["world_from_robot"] = u.world_from_robot;
  d["stats"] = frameStatsDict(u.stats);
  d["changed_blocks"] = blockArray(u.changed_blocks);
  d["evicted_blocks"] = blockArray(u.evicted_blocks);
  d["reloaded_blocks"] = blockArray(u.reloaded_blocks);
  for (const auto& [key, value] : {std::pair{"queued_s", u.queued_s}, {"prepare_s", u.prepare_s}, {"wait_s", u.wait_s},
                                   {"apply_s", u.apply_s}, {"latency_s", u.latency_s}})
    d[key] = value;
  return d;
}

py::dict latencyDict(const engine::LatencyStats& s) {
  py::dict d;
  d["count"] = s.count;
  d["last_s"] = s.last_s;
  d["mean_s"] = s.mean_s;
  d["max_s"] = s.max_s;
  return d;
}

py::dict statsDict(const engine::MapperStats& s) {
  py::list sensors;
  for (const auto& x : s.sensors) {
    py::dict d;
    d["sensor"] = x.sensor;
    d["queued"] = x.queued;
    d["pushed"] = x.pushed;
    d["applied"] = x.applied;
    d["dropped_overload"] = x.dropped_overload;
    d["dropped_pose_timeout"] = x.dropped_pose_timeout;
    d["dropped_no_pose"] = x.dropped_no_pose;
    d["rejected"] = x.rejected;
    sensors.append(d);
  }
  py::dict d;
  d["sensors"] = sensors;
  d["poses"] = s.poses;
  d["poses_rejected"] = s.poses_rejected;
  d["pose_buffer"] = s.pose_buffer;
  d["queued"] = latencyDict(s.queued);
  d["prepare"] = latencyDict(s.prepare);
  d["wait"] = latencyDict(s.wait);
  d["apply"] = latencyDict(s.apply);
  d["latency"] = latencyDict(s.latency);
  d["resident_blocks"] = s.resident_blocks;
  d["stored_blocks"] = s.stored_blocks;
  d["evicted_blocks"] = s.evicted_blocks;
  d["reloaded_blocks"] = s.reloaded_blocks;
  d["store_errors"] = s.store_errors;
  return d;
}

// A deep copy of a map (the Mapper takes its map by value; the caller's map stays as it was).
map::OccupancyMap copyOfMap(const map::OccupancyMap& source) {
  map::OccupancyMap copy(source.config());
  const int n = source.layer().blockSize();
  for (const auto& [index, block] : source.layer().blocks()) {
    auto& target = copy.layer().allocateBlock(index);
    for (int z = 0; z < n; ++z)
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) target.at(x, y, z) = block->at(x, y, z);
  }
  return copy;
}

// The Python callable behind the frame callback. It lives inside a std::function the Mapper may copy
// and destroy on any thread, with or without the GIL: the last reference takes the GIL to drop it.
struct PythonCallback {
  py::function function;
  ~PythonCallback() {
    py::gil_scoped_acquire gil;
    function = py::function();
  }
};

// The Mapper with what Python gave it: its block store (kept alive here) and a flag set when a
// Python callback raised (the error is printed; the exception cannot cross the integration thread).
struct PyMapper {
  std::unique_ptr<engine::MemoryBlockStore> store;
  std::unique_ptr<Mapper> mapper;
};

// Destroying the Mapper joins its threads, which may be waiting for the GIL in a callback.
struct ReleasingDeleter {
  void operator()(PyMapper* p) const {
    py::gil_scoped_release release;
    delete p;
  }
};

}  // namespace

void bindEngine(py::module_& m) {
  py::class_<PyMapper, std::unique_ptr<PyMapper, ReleasingDeleter>>(m, "Mapper", R"doc(The streaming mapper: source A's occupancy server
(A ch. 7.2) as a library. Timestamped poses and raw sonar frames arrive in any interleaving; each
frame waits in its sensor's bounded FIFO until the poses around it have arrived, is prepared
(preprocessing, probability tensor) on one background thread and applied to the map on another.
The map can be queried from any thread at any time.

Semantics (sonar clock; t_nav = t + config.navigation.clock_offset_s, as in `sonarmap map`):

* a frame is applied at world_from_robot = poses.at(t_nav) composed with its sensor's mounting;
* it is dropped and counted when no pose after it arrives within config.mapper.max_pose_wait_s of
  stream time, when no pose can ever bracket it, or when its queue is full under DROP_OLDEST;
* with every pose pushed first and OverloadPolicy.BLOCK, the map is bit-identical to `sonarmap map`.

Calls that can wait (push_frame under BLOCK, wait_idle, finish) release the GIL. See docs/engine.md.)doc")
      .def(py::init([](const io::MappingConfig& config, std::vector<SonarDescription> sensors, bool memory_store) {
             auto p = std::unique_ptr<PyMapper, ReleasingDeleter>(new PyMapper);
             if (memory_store) p->store = std::make_unique<engine::MemoryBlockStore>();
             p->mapper = std::make_unique<Mapper>(config, std::move(sensors), p->store.get());
             return p;
           }),
           py::arg("config"), py::arg("sensors"), py::arg("memory_store") = false,
           R"doc(`config`: a MappingConfig (its mapper section sets the queues and the memory bound); `sensors`:
the SonarDescriptions (with their mountings), e.g. Dataset.sensors. With memory_store=True, blocks
evicted by config.mapper.max_block_distance_from_vehicle_m are kept in RAM and come back when the
vehicle returns; otherwise they are discarded. ValueError for a bad config, no sensors or duplicate ids.)doc")
      .def_property_readonly("sensors", [](const PyMapper& p) { return p.mapper->sensors(); })
      .def("sensor_index", [](const PyMapper& p, const std::string& id) { return p.mapper->sensorIndex(id); }, py::arg("id"),
           "The index of sensor `id`; ValueError for an unknown id.")
      .def("push_pose", [](PyMapper& p, double t, const Pose& pose) { p.mapper->pushPose(t, pose); }, py::arg("t"),
           py::arg("world_from_robot"),
           "The vehicle pose H_IR at navigation time t (s). ValueError for a non-finite value or a time not after the previous pose's.")
      .def("push_pose",
           [](PyMapper& p, double t, const Vec3& position, const Eigen::Vector4d& wxyz) {
             p.mapper->pushPose(t, position, Quat(wxyz[0], wxyz[1], wxyz[2], wxyz[3]));
           },
           py::arg("t"), py::arg("position"), py::arg("quaternion_wxyz"),
           "The same from a message's fields; also ValueError for a quaternion whose norm is not 1 ± 1e-3.")
      .def("push_frame",
           [](PyMapper& p, const py::object& sensor, double t, const py::array& raw_image) {
             PolarImage image = imageFromArray(raw_image);
             const std::size_t index =
                 py::isinstance<py::str>(sensor) ? p.mapper->sensorIndex(sensor.cast<std::string>()) : sensor.cast<std::size_t>();
             py::gil_scoped_release release;  // a blocking queue may wait for room
             return p.mapper->pushFrame(index, t, std::move(image));
           },
           py::arg("sensor"), py::arg("t"), py::arg("raw_image"),
           R"doc(A raw image (uint8/uint16 array, rows = range bins, columns = beams) of `sensor` (its id or index)
at sonar time t. Returns the frame's sequence number. ValueError for an unknown sensor, an image
that does not match it, or a time not after that sensor's previous frame.)doc")
      .def("wait_idle",
           [](PyMapper& p) {
             py::gil_scoped_release release;
             p.mapper->waitIdle();
           },
           "Waits until every frame pushed so far is applied, dropped, or waiting for a pose.")
      .def("finish",
           [](PyMapper& p) {
             py::gil_scoped_release release;
             p.mapper->finish();
           },
           "End of stream: wait_idle(), then drops (as pose timeouts) the frames still waiting for a pose.")
      .def("set_frame_callback",
           [](PyMapper& p, py::object callback) {
             if (callback.is_none()) {
               p.mapper->setFrameCallback({});
               return;
             }
             auto held = std::make_shared<PythonCallback>();
             held->function = callback.cast<py::function>();
             p.mapper->setFrameCallback([held](const engine::FrameUpdate& update) {
               py::gil_scoped_acquire gil;
               try {
                 held->function(updateDict(update));
               } catch (py::error_already_set& e) {
                 e.discard_as_unraisable("sonarmap.Mapper frame callback");  // cannot propagate across the thread
               }
             });
           },
           py::arg("callback"),
           R"doc(callback(update: dict) is called on the integration thread after each applied frame (None removes
it): sequence, sensor, time, world_from_robot, stats, changed_blocks / evicted_blocks /
reloaded_blocks as (N, 3) int64 arrays, and the latency by stage (queued_s, prepare_s, wait_s,
apply_s, latency_s). The next frame waits for it: return quickly. An exception it raises is reported
as unraisable (sys.unraisablehook) and does not stop the Mapper. Set it before pushing frames.)doc")
      .def("log_odds",
           [](const PyMapper& p, const PointsArray& points) {
             const PointView in(points);
             py::array_t<double> out(in.resultShape(0));
             double* o = out.mutable_data();
             py::gil_scoped_release release;
             for (py::ssize_t i = 0; i < in.size(); ++i) o[i] = p.mapper->logOdds(in[i]);
             return out;
           },
           py::arg("points"), "The fused log-odds at every point (..., 3) → (...); 0 where unobserved.")
      .def("probability",
           [](const PyMapper& p, const PointsArray& points) {
             const PointView in(points);
             py::array_t<double> out(in.resultShape(0));
             double* o = out.mutable_data();
             py::gil_scoped_release release;
             for (py::ssize_t i = 0; i < in.size(); ++i) o[i] = p.mapper->probability(in[i]);
             return out;
           },
           py::arg("points"), "The fused occupancy probability at every point; 0.5 where nothing is known.")
      .def("classify",
           [](const PyMapper& p, const PointsArray& points) {
             const PointView in(points);
             py::array_t<std::uint8_t> out(in.resultShape(0));
             std::uint8_t* o = out.mutable_data();
             py::gil_scoped_release release;
             for (py::ssize_t i = 0; i < in.size(); ++i) o[i] = static_cast<std::uint8_t>(p.mapper->classify(in[i]));
             return out;
           },
           py::arg("points"), "Occupancy codes per point, as OccupancyMap.classify: UNKNOWN = 0, FREE = 1, OCCUPIED = 2.")
      .def("raycast",
           [](const PyMapper& p, const Vec3& origin, const Vec3& direction, double max_range) -> py::object {
             map::RaycastHit hit;
             {
               py::gil_scoped_release release;
               hit = p.mapper->raycast(origin, direction, max_range);
             }
             if (!hit.hit) return py::none();
             return py::make_tuple(hit.voxel, hit.distance);
           },
           py::arg("origin"), py::arg("direction"), py::arg("max_range"),
           "The first occupied voxel along the ray within max_range m: (voxel index, distance in m), or None.")
      .def("snapshot",
           [](const PyMapper& p, bool include_stored) {
             py::gil_scoped_release release;
             return p.mapper->snapshot(include_stored);
           },
           py::arg("include_stored") = true,
           "A copy of the fused map (an OccupancyMap); with include_stored, also the blocks evicted to the store.")
      .def("snapshot_region",
           [](const PyMapper& p, const Vec3& lo, const Vec3& hi) {
             py::gil_scoped_release release;
             return p.mapper->snapshot(AlignedBox{lo, hi});
           },
           py::arg("min"), py::arg("max"), "A copy of the fused blocks that intersect the box [min, max] (m).")
      .def("take_changed_blocks", [](PyMapper& p) { return blockArray(p.mapper->takeChangedBlocks()); },
           "Every block index changed since the last call, as an (N, 3) int64 array (for incremental publishing); clears the set.")
      .def("stats", [](const PyMapper& p) { return statsDict(p.mapper->stats()); },
           "Queue lengths, pushes, applied frames and drops per sensor, latency by stage (count, last, mean, max in s), blocks.")
      .def("reset_map",
           [](PyMapper& p, const map::OccupancyMap& map) {
             map::OccupancyMap copy = copyOfMap(map);
             py::gil_scoped_release release;
             p.mapper->resetMap(std::move(copy));
           },
           py::arg("map"), "Replaces the map by a copy of `map` (fusion SHARED_MAP, same voxel and block size; else ValueError).")
      .def("clear_map",
           [](PyMapper& p) {
             py::gil_scoped_release release;
             p.mapper->clearMap();
           },
           "Empties every layer and forgets the stored blocks.");
}

}  // namespace sonarmap::python
