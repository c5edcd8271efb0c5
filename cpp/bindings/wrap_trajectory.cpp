// Time parameterization (trajectory.hpp) and the spline behind it (spline.hpp), with the GIL
// released; python/bezga/trajectory.py words the argument errors and builds the Trajectory.
#include <optional>
#include <vector>

#include "bezga/core/error.hpp"
#include "bezga/kinematics/redundant_arm.hpp"
#include "bezga/trajectory/spline.hpp"
#include "bezga/trajectory/trajectory.hpp"
#include "common.hpp"

namespace bezga::py {
namespace {

Joints six(const std::vector<double>& values, const char* name) {
  if (values.size() != kJoints) throw_invalid(name, " must have 6 entries (one per joint), got ", values.size());
  Joints out;
  std::copy(values.begin(), values.end(), out.begin());
  return out;
}

Eigen::VectorXd grid_of(const std::optional<DoubleArray>& s) {
  Eigen::VectorXd grid;
  if (s) {
    if (s->ndim() != 1) throw_invalid("s must be one-dimensional, got ", s->ndim(), " dimensions");
    grid = Eigen::Map<const Eigen::VectorXd>(s->data(), s->shape(0));
  }
  return grid;
}

pyb::dict trajectory_dict(const Trajectory& t);

// q (n, 6), s (n,) or None -> the Trajectory's arrays and figures as a dict.
pyb::dict time_parameterize_py(const Robot& robot, const DoubleArray& q, std::optional<DoubleArray> s,
                               const std::vector<double>& max_velocity, const std::vector<double>& max_acceleration,
                               double max_tool_speed, double rate) {
  require_shape(q, "q_path", {6}, 2);
  const Eigen::Map<const JointPath> path(q.data(), q.shape(0), kJoints);
  const Eigen::VectorXd grid = grid_of(s);
  TrajectoryLimits limits;
  limits.max_velocity = six(max_velocity, "max_velocity");
  limits.max_acceleration = six(max_acceleration, "max_acceleration");
  limits.max_tool_speed = max_tool_speed;
  Trajectory t;
  {
    pyb::gil_scoped_release release;
    t = time_parameterize(robot, path, grid, limits, rate);
  }
  return trajectory_dict(t);
}

// The same for a seven-joint arm: q (n, 7), limits of 7 entries.
pyb::dict time_parameterize_redundant(const RedundantArm& arm, const DoubleArray& q, std::optional<DoubleArray> s,
                                      const std::vector<double>& max_velocity,
                                      const std::vector<double>& max_acceleration, double max_tool_speed, double rate) {
  require_shape(q, "q_path", {kRedundantJoints}, 2);
  const Eigen::Map<const RowMatrixXd> path(q.data(), q.shape(0), kRedundantJoints);
  const Eigen::VectorXd grid = grid_of(s);
  JointSpeedLimits limits;
  limits.max_velocity =
      Eigen::Map<const Eigen::VectorXd>(max_velocity.data(), static_cast<Eigen::Index>(max_velocity.size()));
  limits.max_acceleration =
      Eigen::Map<const Eigen::VectorXd>(max_acceleration.data(), static_cast<Eigen::Index>(max_acceleration.size()));
  limits.max_tool_speed = max_tool_speed;
  Trajectory t;
  {
    pyb::gil_scoped_release release;
    t = time_parameterize(arm, path, grid, limits, rate);
  }
  return trajectory_dict(t);
}

pyb::dict trajectory_dict(const Trajectory& t) {
  pyb::dict d;
  d["t"] = as_double_array(t.t);
  d["q"] = as_double_array(t.q);
  d["qd"] = as_double_array(t.qd);
  d["qdd"] = as_double_array(t.qdd);
  d["s"] = as_double_array(t.s);
  d["sd"] = as_double_array(t.sd);
  d["tool_speed"] = as_double_array(t.tool_speed);
  d["duration"] = t.duration;
  d["optimal_duration"] = t.optimal_duration;
  d["rate"] = t.rate;
  d["grid_s"] = as_double_array(t.grid_s);
  d["grid_sd"] = as_double_array(t.grid_sd);
  d["grid_sdd"] = as_double_array(t.grid_sdd);
  d["grid_t"] = as_double_array(t.grid_t);
  return d;
}

// The spline through (s, y) at the points `at`: values, first and second derivatives.
pyb::tuple cubic_spline(const DoubleArray& s, const DoubleArray& y, const DoubleArray& at) {
  if (s.ndim() != 1) throw_invalid("s must be one-dimensional");
  if (y.ndim() != 2) throw_invalid("y must be two-dimensional");
  if (at.ndim() != 1) throw_invalid("at must be one-dimensional");
  const CubicSpline spline(Eigen::Map<const Eigen::VectorXd>(s.data(), s.shape(0)),
                           Eigen::Map<const RowMatrixXd>(y.data(), y.shape(0), y.shape(1)));
  const pyb::ssize_t m = at.shape(0), cols = y.shape(1);
  pyb::array_t<double> value({m, cols}), first({m, cols}), second({m, cols});
  double *v = value.mutable_data(), *f = first.mutable_data(), *g = second.mutable_data();
  const double* a = at.data();
  {
    pyb::gil_scoped_release release;
    for (pyb::ssize_t k = 0; k < m; ++k) spline.evaluate(a[k], v + k * cols, f + k * cols, g + k * cols);
  }
  return pyb::make_tuple(value, first, second);
}

}  // namespace

void wrap_trajectory(pyb::module_& m) {
  m.attr("DEFAULT_CONTROLLER_RATE") = kDefaultControllerRate;
  m.attr("MAX_CONTROLLER_RATE") = kMaxControllerRate;
  m.def("time_parameterize", &time_parameterize_py, pyb::arg("robot"), pyb::arg("q"), pyb::arg("s"),
        pyb::arg("max_velocity"), pyb::arg("max_acceleration"), pyb::arg("max_tool_speed"), pyb::arg("rate"));
  m.def("time_parameterize_redundant", &time_parameterize_redundant, pyb::arg("robot"), pyb::arg("q"), pyb::arg("s"),
        pyb::arg("max_velocity"), pyb::arg("max_acceleration"), pyb::arg("max_tool_speed"), pyb::arg("rate"));
  m.def("cubic_spline", &cubic_spline, pyb::arg("s"), pyb::arg("y"), pyb::arg("at"));
}

}  // namespace bezga::py
