// sonarmap.geometry: poses, pose records and interpolation, the sonar description and the projection
// of world points into a sonar's range / azimuth / elevation.
#include <cmath>
#include <limits>
#include <sstream>

#include "bindings.h"
#include "sonarmap/geometry/pose_record.h"
#include "sonarmap/geometry/sonar.h"
#include "sonarmap/geometry/spherical.h"

namespace sonarmap::python {
namespace {

// (w, x, y, z) ↔ Eigen quaternion; the order of Eigen's constructor and of poses.csv.
Quat quatFromWxyz(const Eigen::Vector4d& q) {
  const double n = q.norm();
  if (!(n > 0.0) || !std::isfinite(n)) throw py::value_error("quaternion (w, x, y, z) must be finite and non-zero");
  return Quat(q[0] / n, q[1] / n, q[2] / n, q[3] / n);
}
Eigen::Vector4d wxyz(const Quat& q) { return {q.w(), q.x(), q.y(), q.z()}; }

Eigen::Matrix4d poseMatrix(const Pose& p) {
  Eigen::Matrix4d h = Eigen::Matrix4d::Identity();
  h.topLeftCorner<3, 3>() = p.rotationMatrix();
  h.topRightCorner<3, 1>() = p.position();
  return h;
}

Pose poseFromMatrix(const Eigen::Matrix4d& h) {
  const Mat3 r = h.topLeftCorner<3, 3>();
  if (!((r.transpose() * r - Mat3::Identity()).cwiseAbs().maxCoeff() < 1e-6) || r.determinant() < 0)
    throw py::value_error("Pose.from_matrix: the upper-left 3 × 3 block is not a rotation");
  return Pose(h.topRightCorner<3, 1>(), Quat(r).normalized());
}

// H · p for every point of an array (last axis 3).
py::array_t<double> transformPoints(const Pose& pose, const PointsArray& points) {
  const PointView in(points);
  py::array_t<double> out(in.resultShape(3));
  double* o = out.mutable_data();
  for (py::ssize_t i = 0; i < in.size(); ++i) {
    const Vec3 q = pose * in[i];
    o[3 * i] = q.x(), o[3 * i + 1] = q.y(), o[3 * i + 2] = q.z();
  }
  return out;
}

std::string poseRepr(const Pose& p) {
  const RollPitchYaw rpy = p.rollPitchYaw();
  std::ostringstream s;
  s.precision(6);
  s << "Pose(position=[" << p.position().x() << ", " << p.position().y() << ", " << p.position().z() << "], rpy_deg=["
    << rpy.roll * 180 / M_PI << ", " << rpy.pitch * 180 / M_PI << ", " << rpy.yaw * 180 / M_PI << "])";
  return s.str();
}

// Sonar-frame spherical coordinates of world points seen from world pose H_IS: (..., 3) → (..., 3)
// of (range, azimuth, elevation).
py::array_t<double> projectPoints(const PointsArray& points, const Pose& world_from_sonar) {
  const PointView in(points);
  const Pose sonar_from_world = world_from_sonar.inverse();
  py::array_t<double> out(in.resultShape(3));
  double* o = out.mutable_data();
  for (py::ssize_t i = 0; i < in.size(); ++i) {
    const Spherical s = toSpherical(sonar_from_world * in[i]);
    o[3 * i] = s.range, o[3 * i + 1] = s.azimuth, o[3 * i + 2] = s.elevation;
  }
  return out;
}

}  // namespace

void bindGeometry(py::module_& m) {
  py::enum_<WorldFrame>(m, "WorldFrame", "World frame convention: ENU (x east, y north, z up) or NED (z down).")
      .value("ENU", WorldFrame::kENU)
      .value("NED", WorldFrame::kNED);
  m.def("world_up", &worldUp, py::arg("frame"), "The world 'up' direction in world coordinates: (0, 0, 1) for ENU, (0, 0, -1) for NED.");

  py::class_<Pose>(m, "Pose", R"doc(A rigid transform H_AB mapping frame-B coordinates to frame A: p_A = H_AB · p_B.

Rotations follow R = Rz(yaw) · Ry(pitch) · Rx(roll) (intrinsic Z-Y-X). In an ENU world with a FLU
vehicle a positive pitch tilts the boresight DOWN (ROS REP 103); in NED/FRD it tilts it up.
Quaternions are (w, x, y, z).)doc")
      .def(py::init<>(), "The identity.")
      .def(py::init([](const Vec3& position, const Eigen::Vector4d& q) { return Pose(position, quatFromWxyz(q)); }),
           py::arg("position"), py::arg("quaternion") = Eigen::Vector4d(1, 0, 0, 0),
           "A pose from a position (m) and a unit quaternion (w, x, y, z); the quaternion is normalised.")
      .def_static("from_roll_pitch_yaw",
                  [](const Vec3& position, double roll, double pitch, double yaw) {
                    return Pose::FromRollPitchYaw(position, {roll, pitch, yaw});
                  },
                  py::arg("position"), py::arg("roll") = 0.0, py::arg("pitch") = 0.0, py::arg("yaw") = 0.0,
                  "A pose from a position (m) and roll, pitch, yaw (radians): R = Rz(yaw)·Ry(pitch)·Rx(roll).")
      .def_static("from_matrix", &poseFromMatrix, py::arg("matrix"), "A pose from a 4 × 4 homogeneous matrix [R t; 0 1].")
      .def_property_readonly("position", [](const Pose& p) { return p.position(); }, "Translation (m), a 3-vector.")
      .def_property_readonly("quaternion", [](const Pose& p) { return wxyz(p.rotation()); }, "Rotation as a unit quaternion (w, x, y, z).")
      .def_property_readonly("rotation_matrix", &Pose::rotationMatrix, "Rotation as a 3 × 3 matrix.")
      .def_property_readonly("roll_pitch_yaw",
                             [](const Pose& p) {
                               const RollPitchYaw r = p.rollPitchYaw();
                               return py::make_tuple(r.roll, r.pitch, r.yaw);
                             },
                             "(roll, pitch, yaw) in radians, R = Rz(yaw)·Ry(pitch)·Rx(roll).")
      .def("matrix", &poseMatrix, "The 4 × 4 homogeneous matrix [R t; 0 1].")
      .def("inverse", &Pose::inverse, "H_BA for this H_AB.")
      .def("__mul__", [](const Pose& a, const Pose& b) { return a * b; }, py::is_operator(), "Composition: H_AC = H_AB * H_BC.")
      .def("__mul__", &transformPoints, py::is_operator(), "H_AB * points: transforms every point (last axis 3) from B to A.")
      .def("transform", &transformPoints, py::arg("points"), "Transforms points (any shape with a last axis of 3) from B to A.")
      .def_static("interpolate", &Pose::Interpolate, py::arg("a"), py::arg("b"), py::arg("s"),
                  "Linear in position, spherical-linear in attitude; s in [0, 1] (0 gives a, 1 gives b).")
      .def("__repr__", &poseRepr);

  py::class_<TimedPose>(m, "TimedPose", "A time-stamped pose (time in seconds).")
      .def(py::init([](double time, const Pose& pose) { return TimedPose{time, pose}; }), py::arg("time"), py::arg("pose"))
      .def_readwrite("time", &TimedPose::time, "s")
      .def_readwrite("pose", &TimedPose::pose, "H_IR, the vehicle in the world");

  py::class_<PoseRecord>(m, "PoseRecord", R"doc(A time-stamped vehicle pose record (H_IR over time) and its
interpolation to sonar frame times: linear in position, spherical-linear in attitude (SPEC §6).)doc")
      .def(py::init<>())
      .def(py::init<std::vector<TimedPose>>(), py::arg("samples"),
           "From TimedPose samples; ValueError unless the times are finite and strictly increasing.")
      .def(py::init([](const std::vector<double>& times, const std::vector<Pose>& poses) {
             if (times.size() != poses.size())
               throw py::value_error("PoseRecord: " + std::to_string(times.size()) + " times but " +
                                     std::to_string(poses.size()) + " poses");
             std::vector<TimedPose> samples;
             for (size_t i = 0; i < times.size(); ++i) samples.push_back({times[i], poses[i]});
             return PoseRecord(std::move(samples));
           }),
           py::arg("times"), py::arg("poses"), "From parallel lists of times (s) and poses.")
      .def_property_readonly("samples", &PoseRecord::samples, "The TimedPose samples, in time order.")
      .def_property_readonly("times",
                             [](const PoseRecord& r) {
                               std::vector<double> t;
                               for (const auto& s : r.samples()) t.push_back(s.time);
                               return arrayFromVector(std::move(t), {static_cast<py::ssize_t>(r.samples().size())});
                             },
                             "The sample times (s) as an array.")
      .def("__len__", [](const PoseRecord& r) { return r.samples().size(); })
      .def_property_readonly("start_time", [](const PoseRecord& r) { return r.empty() ? NAN : r.startTime(); }, "s (NaN if empty)")
      .def_property_readonly("end_time", [](const PoseRecord& r) { return r.empty() ? NAN : r.endTime(); }, "s (NaN if empty)")
      .def("at", &PoseRecord::at, py::arg("time"), py::arg("max_gap") = std::numeric_limits<double>::infinity(),
           R"doc(The pose at `time` (s). Raises PoseLookupError when the time is outside the record, or
when the two samples around it are more than `max_gap` seconds apart (a gap in the navigation data).)doc");

  py::class_<SonarDescription>(m, "SonarDescription", R"doc(One forward-looking imaging sonar: its beams (bearing
table), range bins, vertical aperture, intensity depth and mounting H_RS on the vehicle.

Polar images have rows = range bins (row 0 nearest) and columns = beams (column 0 = most negative
azimuth, towards -y). Range bin i covers [range_min + i·Δr, range_min + (i+1)·Δr], centre index i;
beam b points at bearings[b]; fractional indices are linear in range and, between beams, in azimuth.
Sonar frame: x forward, y in the image plane (positive azimuth towards +y), z up.)doc")
      .def(py::init<>())
      .def_static("uniform", &SonarDescription::Uniform, py::arg("id"), py::arg("beams"), py::arg("fov"), py::arg("range_bins"),
                  py::arg("range_min"), py::arg("range_max"), py::arg("elevation_aperture"), py::arg("intensity_bits") = 8,
                  py::arg("mounting") = Pose(),
                  "A sonar with `beams` beams spread uniformly over `fov` radians (column 0 at -fov/2 + half a beam).")
      .def_readwrite("id", &SonarDescription::id)
      .def_readwrite("beams", &SonarDescription::beams, "number of beams (image columns)")
      .def_readwrite("range_bins", &SonarDescription::range_bins, "number of range bins (image rows)")
      .def_readwrite("range_min", &SonarDescription::range_min, "m")
      .def_readwrite("range_max", &SonarDescription::range_max, "m")
      .def_readwrite("bearings", &SonarDescription::bearings, "rad, one per beam, strictly increasing (the bearing table)")
      .def_readwrite("elevation_aperture", &SonarDescription::elevation_aperture, "rad, the full vertical opening angle")
      .def_readwrite("intensity_bits", &SonarDescription::intensity_bits, "bit depth of the images (8 or 16)")
      .def_readwrite("mounting", &SonarDescription::mounting, "H_RS, the sonar on the vehicle")
      .def("validate", &SonarDescription::validate, "Raises ValueError naming the offending field.")
      .def_property_readonly("bin_size", &SonarDescription::binSize, "m, (range_max - range_min) / range_bins")
      .def_property_readonly("bin_centres",
                             [](const SonarDescription& s) {
                               std::vector<double> r;
                               for (int i = 0; i < s.range_bins; ++i) r.push_back(s.binCentre(i));
                               return arrayFromVector(std::move(r), {s.range_bins});
                             },
                             "m, the centre range of every bin (the image's row axis)")
      .def("range_to_bin", py::vectorize(&SonarDescription::rangeToBin), py::arg("range"), "Fractional bin index of a range (m); vectorised.")
      .def("bin_to_range", py::vectorize(&SonarDescription::binToRange), py::arg("bin"), "Range (m) of a fractional bin index; vectorised.")
      .def("azimuth_to_beam", py::vectorize(&SonarDescription::azimuthToBeam), py::arg("azimuth"),
           "Fractional beam index of an azimuth (rad) through the bearing table; outside it, linear "
           "extrapolation from the outer spacing. Vectorised.")
      .def("beam_to_azimuth", py::vectorize(&SonarDescription::beamToAzimuth), py::arg("beam"),
           "Azimuth (rad) of a fractional beam index through the bearing table; vectorised.")
      .def_property_readonly("azimuth_min", &SonarDescription::azimuthMin, "rad, the outer beam's edge (half a spacing beyond its centre)")
      .def_property_readonly("azimuth_max", &SonarDescription::azimuthMax, "rad")
      .def_property_readonly("field_of_view", &SonarDescription::fieldOfView, "rad, azimuth_max - azimuth_min")
      .def_property_readonly("mean_beam_spacing", &SonarDescription::meanBeamSpacing, "rad, field_of_view / beams")
      .def_property_readonly("half_aperture", &SonarDescription::halfAperture, "rad")
      .def("project", [](const SonarDescription&, const PointsArray& p, const Pose& h) { return projectPoints(p, h); }, py::arg("points"), py::arg("world_from_sonar") = Pose(),
           R"doc(Range (m), azimuth and elevation (rad) of world points seen by the sonar at world pose
H_IS: an array of shape (..., 3) in, (..., 3) of (range, azimuth, elevation) out.
x = r cos(az) cos(el), y = r sin(az) cos(el), z = r sin(el) in the sonar frame.)doc")
      .def("in_field_of_view",
           [](const SonarDescription& s, const PointsArray& points, const Pose& world_from_sonar) {
             const PointView in(points);
             const Pose sonar_from_world = world_from_sonar.inverse();
             py::array_t<bool> out(in.resultShape(0));
             bool* o = out.mutable_data();
             for (py::ssize_t i = 0; i < in.size(); ++i) o[i] = s.inFieldOfView(toSpherical(sonar_from_world * in[i]));
             return out;
           },
           py::arg("points"), py::arg("world_from_sonar") = Pose(),
           "Whether each world point (last axis 3) lies inside the field of view (range, azimuth and elevation limits).")
      .def("field_of_view_box",
           [](const SonarDescription& s, const Pose& world_from_sonar) {
             const AlignedBox b = s.fieldOfViewBox(world_from_sonar);
             return py::make_tuple(b.min, b.max);
           },
           py::arg("world_from_sonar") = Pose(), "(min, max) corners of a conservative world box around the field of view.")
      .def("downsampled", &SonarDescription::downsampled, py::arg("factor"),
           "The same sonar after factor × factor pooling of its images (the last partial block counts).")
      .def("__repr__", [](const SonarDescription& s) {
        return "SonarDescription(id='" + s.id + "', beams=" + std::to_string(s.beams) + ", range_bins=" +
               std::to_string(s.range_bins) + ", range=[" + std::to_string(s.range_min) + ", " + std::to_string(s.range_max) + "] m)";
      });

  m.def("to_spherical",
        [](const PointsArray& points) { return projectPoints(points, Pose()); }, py::arg("points"),
        "Sonar-frame (range, azimuth, elevation) of sonar-frame points: (..., 3) → (..., 3).");
  m.def("from_spherical",
        [](const PointsArray& rae) {
          const PointView in(rae);
          py::array_t<double> out(in.resultShape(3));
          double* o = out.mutable_data();
          for (py::ssize_t i = 0; i < in.size(); ++i) {
            const Vec3 v = in[i];
            const Vec3 p = fromSpherical({v.x(), v.y(), v.z()});
            o[3 * i] = p.x(), o[3 * i + 1] = p.y(), o[3 * i + 2] = p.z();
          }
          return out;
        },
        py::arg("range_azimuth_elevation"), "Sonar-frame points of (range, azimuth, elevation) triples: (..., 3) → (..., 3).");
}

}  // namespace sonarmap::python
