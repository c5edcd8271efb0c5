// Robot, FK and IK. Arrays arrive as C-contiguous float64 with leading batch axes already
// flattened by the Python layer (python/bezga/robot.py), which also words the shape errors.
#include <cstring>
#include <string>

#include "bezga/error.hpp"
#include "bezga/ik.hpp"
#include "bezga/robot.hpp"
#include "common.hpp"

namespace bezga::py {
namespace {

Joints joints_from(const std::vector<double>& values, const char* name) {
  if (values.size() != kJoints)
    throw_invalid(name, " must have 6 entries (one per joint), got ", values.size());
  Joints out;
  std::copy(values.begin(), values.end(), out.begin());
  return out;
}

std::vector<double> to_vector(const Joints& j) { return {j.begin(), j.end()}; }

Robot make_robot(const std::vector<double>& alpha, const std::vector<double>& a, const std::vector<double>& d,
                 const std::vector<double>& lower, const std::vector<double>& upper, const std::vector<double>& offset,
                 const std::string& name) {
  DHTable dh;
  dh.alpha = joints_from(alpha, "robot.alpha");
  dh.a = joints_from(a, "robot.a");
  dh.d = joints_from(d, "robot.d");
  dh.offset = joints_from(offset, "robot.offset");
  JointLimits limits;
  limits.lower = joints_from(lower, "robot.lower");
  limits.upper = joints_from(upper, "robot.upper");
  return Robot(dh, limits, name);
}

// poses: (n, 4, 4) -> q (n, 8, 6), valid/reachable (n, 8) bool, singular (n, 8) uint8.
pyb::tuple ik(const Robot& robot, const DoubleArray& poses, std::optional<DoubleArray> reference) {
  require_shape(poses, "T", {4, 4}, 3);
  const pyb::ssize_t n = poses.shape(0);
  const double* p = poses.data();
  Vector6d ref;
  if (reference) {
    require_shape(*reference, "reference", {6}, 1);
    ref = Eigen::Map<const Vector6d>(reference->data());
    if (!ref.allFinite()) throw_invalid("reference must be finite, got ", ref.transpose());
  }
  // Check every pose before any work, so an error names the first bad one.
  for (pyb::ssize_t i = 0; i < n; ++i)
    check_pose(Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(p + 16 * i),
               n == 1 ? std::string("T") : "T[" + std::to_string(i) + "]");
  pyb::array_t<double> q({n, pyb::ssize_t(kBranches), pyb::ssize_t(kJoints)});
  pyb::array_t<bool> valid({n, pyb::ssize_t(kBranches)}), reachable({n, pyb::ssize_t(kBranches)});
  pyb::array_t<std::uint8_t> singular({n, pyb::ssize_t(kBranches)});
  double* qo = q.mutable_data();
  bool* vo = valid.mutable_data();
  bool* ro = reachable.mutable_data();
  std::uint8_t* so = singular.mutable_data();
  {
    pyb::gil_scoped_release release;
    for (pyb::ssize_t i = 0; i < n; ++i) {
      const Pose pose = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(p + 16 * i);
      const IkSolution s = solve_ik(robot, pose, reference ? &ref : nullptr);
      for (int b = 0; b < kBranches; ++b) {
        std::memcpy(qo + (i * kBranches + b) * kJoints, s.q[b].data(), sizeof(double) * kJoints);
        vo[i * kBranches + b] = s.valid[b];
        ro[i * kBranches + b] = s.reachable[b];
        so[i * kBranches + b] = s.singular[b];
      }
    }
  }
  return pyb::make_tuple(q, valid, reachable, singular);
}

pyb::array_t<double> fk(const Robot& robot, const DoubleArray& q) {
  require_shape(q, "q", {6}, 2);
  const pyb::ssize_t n = q.shape(0);
  if (!Eigen::Map<const Eigen::ArrayXd>(q.data(), n * kJoints).allFinite())
    throw_invalid("q must be finite, got a NaN or infinite entry");
  pyb::array_t<double> poses({n, pyb::ssize_t(4), pyb::ssize_t(4)});
  double* out = poses.mutable_data();
  const double* in = q.data();
  pyb::gil_scoped_release release;
  robot.fk_batch(in, static_cast<std::size_t>(n), out);
  return poses;
}

// positions (n, 3) at one rotation -> (n, 8) bool validity, on the SIMD kernel.
pyb::array_t<bool> validity(const Robot& robot, const Eigen::Matrix3d& rotation, const DoubleArray& positions) {
  require_shape(positions, "points", {3}, 2);
  const pyb::ssize_t n = positions.shape(0);
  if (!Eigen::Map<const Eigen::ArrayXd>(positions.data(), n * 3).allFinite())
    throw_invalid("points must be finite, got a NaN or infinite entry");
  pyb::array_t<bool> valid({n, pyb::ssize_t(kBranches)});
  static_assert(sizeof(bool) == sizeof(std::uint8_t), "bool arrays are written as bytes");
  auto* out = reinterpret_cast<std::uint8_t*>(valid.mutable_data());
  const double* in = positions.data();
  pyb::gil_scoped_release release;
  branch_validity(robot, rotation, in, static_cast<std::size_t>(n), out);
  return valid;
}

}  // namespace

void wrap_robot(pyb::module_& m) {
  m.attr("BRANCHES") = pyb::cast(std::vector<std::string>(kBranchNames.begin(), kBranchNames.end()));
  m.attr("CONFIGURATIONS") = pyb::cast(std::vector<std::string>(kArmConfigurationNames.begin(), kArmConfigurationNames.end()));
  m.attr("LIMIT_TOLERANCE") = kLimitTolerance;
  m.attr("ROTATION_TOLERANCE") = kRotationTolerance;
  m.attr("WRIST_SINGULAR") = int(kWristSingular);
  m.attr("SHOULDER_SINGULAR") = int(kShoulderSingular);
  m.attr("ELBOW_SINGULAR") = int(kElbowSingular);

  pyb::class_<Robot>(m, "Robot")
      .def(pyb::init(&make_robot), pyb::arg("alpha"), pyb::arg("a"), pyb::arg("d"), pyb::arg("lower"), pyb::arg("upper"),
           pyb::arg("offset"), pyb::arg("name") = "custom")
      .def_static("preset", &Robot::preset, pyb::arg("name"))
      .def_static("preset_names", &Robot::preset_names)
      .def_property_readonly("name", &Robot::name)
      .def_property_readonly("alpha", [](const Robot& r) { return to_vector(r.dh().alpha); })
      .def_property_readonly("a", [](const Robot& r) { return to_vector(r.dh().a); })
      .def_property_readonly("d", [](const Robot& r) { return to_vector(r.dh().d); })
      .def_property_readonly("offset", [](const Robot& r) { return to_vector(r.dh().offset); })
      .def_property_readonly("lower", [](const Robot& r) { return to_vector(r.limits().lower); })
      .def_property_readonly("upper", [](const Robot& r) { return to_vector(r.limits().upper); })
      .def_property_readonly("link_radii", [](const Robot& r) { return to_vector(r.link_radii()); })
      .def("with_link_radii", [](const Robot& r, const std::vector<double>& radii) {
        return r.with_link_radii(joints_from(radii, "robot.link_radii"));
      }, pyb::arg("radii"))
      .def("fk", &fk, pyb::arg("q"))
      .def("ik", &ik, pyb::arg("poses"), pyb::arg("reference") = pyb::none())
      .def("validity", &validity, pyb::arg("rotation"), pyb::arg("points"))
      .def("within_limits", [](const Robot& r, const Vector6d& q) { return r.within_limits(q); })
      .def("nearest_alternative", &Robot::nearest_alternative, pyb::arg("q"), pyb::arg("reference"))
      .def("reach_excess", &Robot::reach_excess, pyb::arg("rotation"), pyb::arg("position"))
      .def("frames", [](const Robot& r, const Vector6d& q) {
        auto f = r.frames(q);
        return std::vector<Pose>(f.begin(), f.end());
      });
  m.def("rpy_to_rotation", &rpy_to_rotation, pyb::arg("roll"), pyb::arg("pitch"), pyb::arg("yaw"));
}

}  // namespace bezga::py
