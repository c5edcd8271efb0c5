// The executable-path analysis and whole-arm clearance (executable.hpp, capsules.hpp), with
// the GIL released; python/bezga/executable.py words the argument errors and builds the report.
#include <algorithm>
#include <vector>

#include "bezga/analysis/executable.hpp"
#include "bezga/collision/capsules.hpp"
#include "bezga/core/error.hpp"
#include "common.hpp"
#include "report_dict.hpp"

namespace bezga::py {

pyb::dict report_dict(const ExecutableReport& r) {
  pyb::dict d;
  d["executable"] = r.executable;
  d["best_branch"] = r.best_branch;
  d["coverage"] = r.coverage;
  d["branch_coverage"] =
      as_double_array(Eigen::Map<const Eigen::Matrix<double, kBranches, 1>>(r.branch_coverage.data()));
  d["stretch"] = pyb::make_tuple(r.first, r.last);
  d["joint_angles"] = as_double_array(r.joint_angles);
  d["largest_step"] = r.largest_step;
  d["largest_step_per_joint"] = as_double_array(r.largest_step_per_joint);
  d["joint_length"] = r.joint_length;
  d["cartesian_length"] = r.cartesian_length;
  d["max_joint_step"] = r.max_joint_step;
  d["wrist_margin"] = r.wrist_margin;
  d["wrist_margin_index"] = r.wrist_margin_index;
  d["elbow_margin"] = r.elbow_margin;
  d["elbow_margin_index"] = r.elbow_margin_index;
  d["shoulder_margin"] = r.shoulder_margin;
  d["shoulder_margin_index"] = r.shoulder_margin_index;
  d["arm_clearance"] = r.arm_clearance;
  d["arm_clearance_index"] = r.arm_clearance_index;
  d["arm_clearance_link"] = r.arm_clearance_link;
  d["arm_clearance_box"] = r.arm_clearance_box;
  d["clearance"] = as_double_array(r.clearance);
  d["capsule_clearance"] = r.capsule_clearance;
  d["exact_queries"] = r.exact_queries;
  d["self_collision_index"] = r.self_collision_index;
  d["self_collision_first"] = r.self_collision_first;
  d["self_collision_second"] = r.self_collision_second;
  d["position_precision"] = r.position_precision;
  d["orientation_precision"] = r.orientation_precision;
  d["position_deviation"] = r.position_deviation;
  d["position_deviation_index"] = r.position_deviation_index;
  d["orientation_deviation"] = r.orientation_deviation;
  d["orientation_deviation_index"] = r.orientation_deviation_index;
  d["unresolved_index"] = r.unresolved_index;
  d["deviation_evaluations"] = r.deviation_evaluations;
  d["within_precision"] = r.within_precision;
  const BetweenSamples& b = r.between;
  const auto failure = [](CertificateFailure f) {
    return f == CertificateFailure::violated ? "violated" : f == CertificateFailure::unresolved ? "unresolved" : "none";
  };
  d["between_checked"] = b.checked;
  d["between_threshold"] = b.threshold;
  d["between_segments"] = b.segments;
  d["between_bisected_segments"] = b.bisected_segments;
  d["between_exact_queries"] = b.exact_queries;
  d["between_clearance_bound"] = b.clearance_bound;
  d["between_self_distance_bound"] = b.self_distance_bound;
  d["between_clearance_failure"] = failure(b.clearance_failure);
  d["between_clearance_index"] = b.clearance_index;
  d["between_clearance_part"] = b.clearance_part;
  d["between_clearance_box"] = b.clearance_box;
  d["between_clearance_found"] = b.clearance_found;
  d["between_self_failure"] = failure(b.self_failure);
  d["between_self_index"] = b.self_index;
  d["between_self_first"] = b.self_first;
  d["between_self_second"] = b.self_second;
  d["between_self_found"] = b.self_found;
  return d;
}

namespace {

pyb::dict analyse_path(const Robot& robot, const DoubleArray& points, const Eigen::Matrix3d& start_rotation,
                       const Eigen::Matrix3d& goal_rotation, const std::vector<Box>& boxes, double max_joint_step,
                       bool wrist_crossing, double position_precision, double orientation_precision,
                       const std::shared_ptr<Cell>& cell, bool clearance_per_point, double certified_clearance,
                       bool certify_between_samples) {
  require_shape(points, "points", {3}, 2);
  const Eigen::Map<const Points> path(points.data(), points.shape(0), 3);
  ExecutableOptions options;
  options.max_joint_step = max_joint_step;
  options.wrist_crossing = wrist_crossing;
  options.position_precision = position_precision;
  options.orientation_precision = orientation_precision;
  options.cell = cell.get();
  options.clearance_per_point = clearance_per_point;
  options.certified_clearance = certified_clearance;
  options.certify_between_samples = certify_between_samples;
  ExecutableReport r;
  {
    pyb::gil_scoped_release release;
    r = analyse_executable(robot, path, OrientationPath(start_rotation, goal_rotation), boxes, options);
  }
  return report_dict(r);
}

// The same along one rotation per point: rotations (n, 3, 3), a result's orientations.
pyb::dict analyse_path_along(const Robot& robot, const DoubleArray& points, const DoubleArray& rotations,
                             const std::vector<Box>& boxes, double max_joint_step, bool wrist_crossing,
                             double position_precision, double orientation_precision,
                             const std::shared_ptr<const Cell>& cell, bool clearance_per_point,
                             double certified_clearance, bool certify_between_samples) {
  require_shape(points, "points", {3}, 2);
  const pyb::ssize_t n = points.shape(0);
  if (rotations.ndim() != 3 || rotations.shape(0) != n || rotations.shape(1) != 3 || rotations.shape(2) != 3)
    throw_invalid("orientations must have shape (", n, ", 3, 3), one rotation per point");
  std::vector<Eigen::Matrix3d> samples(static_cast<std::size_t>(n));
  for (pyb::ssize_t i = 0; i < n; ++i)
    samples[static_cast<std::size_t>(i)] =
        Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(rotations.data() + 9 * i);
  for (const Eigen::Matrix3d& r : samples)
    if (!r.allFinite() || !(r.transpose() * r).isApprox(Eigen::Matrix3d::Identity(), 1e-9) || r.determinant() < 0)
      throw_invalid("orientations must be finite rotation matrices (orthonormal, determinant 1)");
  const Eigen::Map<const Points> path(points.data(), n, 3);
  ExecutableOptions options;
  options.max_joint_step = max_joint_step;
  options.wrist_crossing = wrist_crossing;
  options.position_precision = position_precision;
  options.orientation_precision = orientation_precision;
  options.cell = cell.get();
  options.clearance_per_point = clearance_per_point;
  options.certified_clearance = certified_clearance;
  options.certify_between_samples = certify_between_samples;
  const OrientationPath along = OrientationPath::sampled(std::move(samples));
  ExecutableReport r;
  {
    pyb::gil_scoped_release release;
    r = analyse_executable(robot, path, along, boxes, options);
  }
  return report_dict(r);
}

// q (N, 6) -> (N,) closed-form arm clearance (capsules.hpp), +inf without boxes.
pyb::array_t<double> arm_clearance(const Robot& robot, const DoubleArray& q, const std::vector<Box>& boxes) {
  require_shape(q, "q", {6}, 2);
  const pyb::ssize_t n = q.shape(0);
  for (std::size_t k = 0; k < boxes.size(); ++k) validate(boxes[k], detail::concat("obstacles[", k, "]"));
  pyb::array_t<double> out(n);
  double* o = out.mutable_data();
  const double* in = q.data();
  pyb::gil_scoped_release release;
  const ArmCapsuleModel model(robot);  // the D-H trigonometry once, not per configuration
  for (pyb::ssize_t i = 0; i < n; ++i)
    o[i] = arm_clearance_capped(model.at(Eigen::Map<const Vector6d>(in + 6 * i)), boxes);
  return out;
}

// q (N, 6) -> the capsules the clearance above checks, in the world: ends (N, k, 2, 3), radius (k,)
// and link (k,) 0..5. Their number k is the robot's, the same for every configuration.
pyb::tuple arm_capsules(const Robot& robot, const DoubleArray& q) {
  require_shape(q, "q", {6}, 2);
  const pyb::ssize_t n = q.shape(0);
  const ArmCapsuleModel model(robot);
  const ArmCapsules first = model.at(Vector6d::Zero());
  const pyb::ssize_t k = first.count;
  pyb::array_t<double> ends({n, k, pyb::ssize_t(2), pyb::ssize_t(3)});
  pyb::array_t<double> radius(k);
  pyb::array_t<int> link(k);
  for (pyb::ssize_t c = 0; c < k; ++c)
    radius.mutable_at(c) = first.capsule[c].radius, link.mutable_at(c) = first.capsule[c].link;
  double* o = ends.mutable_data();
  const double* in = q.data();
  {
    pyb::gil_scoped_release release;
    for (pyb::ssize_t i = 0; i < n; ++i) {
      const ArmCapsules at = model.at(Eigen::Map<const Vector6d>(in + 6 * i));
      for (pyb::ssize_t c = 0; c < k; ++c, o += 6) {
        std::copy_n(at.capsule[c].a.data(), 3, o);
        std::copy_n(at.capsule[c].b.data(), 3, o + 3);
      }
    }
  }
  return pyb::make_tuple(ends, radius, link);
}

}  // namespace

void wrap_executable(pyb::module_& m) {
  m.def("analyse_path", &analyse_path, pyb::arg("robot"), pyb::arg("points"), pyb::arg("start_rotation"),
        pyb::arg("goal_rotation"), pyb::arg("boxes"), pyb::arg("max_joint_step"), pyb::arg("wrist_crossing"),
        pyb::arg("position_precision"), pyb::arg("orientation_precision"), pyb::arg("cell") = nullptr,
        pyb::arg("clearance_per_point") = true, pyb::arg("certified_clearance") = 0.0,
        pyb::arg("certify_between_samples") = true);
  m.def("analyse_path_along", &analyse_path_along, pyb::arg("robot"), pyb::arg("points"), pyb::arg("rotations"),
        pyb::arg("boxes"), pyb::arg("max_joint_step"), pyb::arg("wrist_crossing"), pyb::arg("position_precision"),
        pyb::arg("orientation_precision"), pyb::arg("cell") = nullptr, pyb::arg("clearance_per_point") = true,
        pyb::arg("certified_clearance") = 0.0, pyb::arg("certify_between_samples") = true);
  m.def("arm_clearance", &arm_clearance, pyb::arg("robot"), pyb::arg("q"), pyb::arg("boxes"));
  m.def("arm_capsules", &arm_capsules, pyb::arg("robot"), pyb::arg("q"));
  m.def("default_max_joint_step", &default_max_joint_step, pyb::arg("points"));
}

}  // namespace bezga::py
