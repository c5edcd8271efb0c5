// TOPP-RA (Pham & Pham, IEEE T-RO 2018) on a grid over the path parameter; see trajectory.hpp.
#include "bezga/trajectory/trajectory.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "bezga/core/error.hpp"
#include "bezga/trajectory/spline.hpp"
#include "detail/number_format.hpp"

namespace bezga {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMaxSamples = 1e7;  // rate * duration beyond this is refused (memory)

// A convex polygon in the (x, u) plane, clipped by half-planes alpha x + beta u <= c.
// At most 4 + one vertex per clip: 64 is far beyond the 4 + 14 that a stage needs.
class Polygon {
 public:
  Polygon(double x0, double x1, double u0, double u1) {
    x_[0] = x0, u_[0] = u0;
    x_[1] = x1, u_[1] = u0;
    x_[2] = x1, u_[2] = u1;
    x_[3] = x0, u_[3] = u1;
    n_ = 4;
  }

  void clip(double alpha, double beta, double c) {
    if (alpha == 0 && beta == 0) return;  // 0 <= c: a limit is positive, always true
    std::array<double, kCapacity> x, u;
    int m = 0;
    for (int k = 0; k < n_; ++k) {
      const int l = (k + 1) % n_;
      const double dk = alpha * x_[k] + beta * u_[k] - c, dl = alpha * x_[l] + beta * u_[l] - c;
      if (dk <= 0) x[m] = x_[k], u[m] = u_[k], ++m;
      if ((dk < 0 && dl > 0) || (dk > 0 && dl < 0)) {
        const double w = dk / (dk - dl);
        x[m] = x_[k] + w * (x_[l] - x_[k]), u[m] = u_[k] + w * (u_[l] - u_[k]), ++m;
      }
      if (m >= kCapacity - 1) break;  // cannot happen for a convex polygon; never overrun
    }
    x_ = x, u_ = u, n_ = m;
  }

  double max_x() const {
    double best = 0;  // (0, 0) is always feasible: an empty polygon is rounding at x = 0
    for (int k = 0; k < n_; ++k) best = std::max(best, x_[k]);
    return best;
  }

 private:
  static constexpr int kCapacity = 64;
  std::array<double, kCapacity> x_{}, u_{};
  int n_ = 0;
};

bool in_speed_range(double limit) { return limit >= kMinSpeedLimit && limit <= kMaxSpeedLimit; }

// "must be between 1e-06 and 1e+06 rad/s, got 1e-200"
std::string outside_range(const char* unit, double value) {
  return detail::concat(" must be between ", detail::shortest(kMinSpeedLimit), " and ",
                        detail::shortest(kMaxSpeedLimit), " ", unit, ", got ", detail::shortest(value));
}

void check_limits(const JointSpeedLimits& limits, Eigen::Index joints, double rate) {
  if (limits.max_velocity.size() != joints)
    throw_invalid("max_velocity must have ", joints, " entries (one per joint), got ", limits.max_velocity.size());
  if (limits.max_acceleration.size() != joints)
    throw_invalid("max_acceleration must have ", joints, " entries (one per joint), got ",
                  limits.max_acceleration.size());
  for (Eigen::Index j = 0; j < joints; ++j) {
    if (!in_speed_range(limits.max_velocity[j]))
      throw_invalid("max_velocity[", j, "]", outside_range("rad/s", limits.max_velocity[j]));
    if (!in_speed_range(limits.max_acceleration[j]))
      throw_invalid("max_acceleration[", j, "]", outside_range("rad/s^2", limits.max_acceleration[j]));
  }
  if (!in_speed_range(limits.max_tool_speed) && limits.max_tool_speed != kInf)
    throw_invalid("max_tool_speed", outside_range("m/s (or infinity: no limit)", limits.max_tool_speed));
  if (!std::isfinite(rate) || !(rate > 0) || rate > kMaxControllerRate)
    throw_invalid("rate must be finite, > 0 and at most ", kMaxControllerRate, " Hz, got ", rate);
}

JointSpeedLimits joint_speed_limits(const TrajectoryLimits& limits) {
  JointSpeedLimits out;
  out.max_velocity = Eigen::Map<const Eigen::VectorXd>(limits.max_velocity.data(), kJoints);
  out.max_acceleration = Eigen::Map<const Eigen::VectorXd>(limits.max_acceleration.data(), kJoints);
  out.max_tool_speed = limits.max_tool_speed;
  return out;
}

// |dp/ds| of the tool point at q with path tangent dq (= q'(s)): central differences of the tool
// point along dq.
double tool_rate(const ToolPoint& tool_point, const Eigen::VectorXd& q, const Eigen::VectorXd& dq) {
  const double norm = dq.cwiseAbs().maxCoeff();
  if (norm == 0) return 0;
  const double h = 1e-6 / std::max(1.0, norm);
  const Eigen::VectorXd forward = q + h * dq, backward = q - h * dq;
  const Eigen::Vector3d plus = tool_point(forward);
  const Eigen::Vector3d minus = tool_point(backward);
  return (plus - minus).norm() / (2 * h);
}

}  // namespace

TrajectoryLimits robot_limits(const Robot& robot) {
  TrajectoryLimits limits;
  limits.max_velocity = robot.max_velocity();
  limits.max_acceleration = robot.max_acceleration();
  return limits;
}

JointSpeedLimits robot_limits(const RedundantArm& arm) {
  JointSpeedLimits limits;
  limits.max_velocity = Eigen::Map<const Eigen::VectorXd>(arm.max_velocity().data(), kRedundantJoints);
  limits.max_acceleration = Eigen::Map<const Eigen::VectorXd>(arm.max_acceleration().data(), kRedundantJoints);
  return limits;
}

Trajectory time_parameterize(const Eigen::Ref<const RowMatrixXd>& q_path, const Eigen::Ref<const Eigen::VectorXd>& s_in,
                             const JointSpeedLimits& limits, const ToolPoint& tool_point, double rate) {
  const Eigen::Index joint_count = q_path.cols();
  if (joint_count < 1) throw_invalid("q must have at least 1 joint (column), got ", joint_count);
  check_limits(limits, joint_count, rate);
  if (!tool_point) throw_invalid("tool_point must be given (the tool speed is measured on it)");
  const int J = static_cast<int>(joint_count);
  const Eigen::Index n = q_path.rows();
  if (n < 2) throw_invalid("q must have at least 2 points (rows), got ", n);
  if (s_in.size() != 0 && s_in.size() != n)
    throw_invalid("s must have one value per point of q (", n, "), got ", s_in.size());
  Eigen::VectorXd grid = s_in.size() ? Eigen::VectorXd(s_in) : Eigen::VectorXd::LinSpaced(n, 0.0, 1.0);
  const CubicSpline spline(grid, q_path);  // checks that s increases and q is finite
  const int N = static_cast<int>(n) - 1;

  // Path derivatives and the pure bounds on x at every grid point.
  RowMatrixXd d1(n, J), d2(n, J);
  std::vector<double> x_bound(n, kInf);
  const double tool2 = limits.max_tool_speed * limits.max_tool_speed;
  for (int i = 0; i <= N; ++i) {
    spline.evaluate(grid[i], nullptr, &d1(i, 0), &d2(i, 0), std::min(i, N - 1));
    for (int j = 0; j < J; ++j) {
      const double v = limits.max_velocity[j], a = limits.max_acceleration[j];
      if (d1(i, j) != 0)
        x_bound[i] = std::min(x_bound[i], v * v / (d1(i, j) * d1(i, j)));
      else if (d2(i, j) != 0)
        x_bound[i] = std::min(x_bound[i], a / std::abs(d2(i, j)));  // u has no say here
    }
    if (std::isfinite(tool2)) {
      const double rate_s = tool_rate(tool_point, q_path.row(i).transpose(), d1.row(i).transpose());
      if (rate_s > 0) x_bound[i] = std::min(x_bound[i], tool2 / (rate_s * rate_s));
    }
  }
  double finite_max = 0;
  for (double b : x_bound)
    if (std::isfinite(b)) finite_max = std::max(finite_max, b);
  // Standing still is decided from the path's derivatives, never from the bounds (a bound that
  // underflowed to 0 once passed for a path that stands still).
  const bool moves = (d1.array() != 0).any() || (d2.array() != 0).any();
  if (moves && !(finite_max > 0))
    throw_invalid("q: the path's derivatives (largest |q'(s)| ", d1.cwiseAbs().maxCoeff(),
                  " rad) leave no speed within the limits");
  if (!moves) {
    // No grid point moves any joint: the path stands still. One sample at rest.
    Trajectory still;
    still.rate = rate;
    still.t = Eigen::VectorXd::Zero(1);
    still.q = q_path.topRows(1);
    still.qd = still.qdd = RowMatrixXd::Zero(1, J);
    still.s = Eigen::VectorXd::Constant(1, grid[0]);
    still.sd = still.tool_speed = Eigen::VectorXd::Zero(1);
    still.grid_s = grid;
    still.grid_sd = still.grid_t = Eigen::VectorXd::Zero(n);
    still.grid_sdd = Eigen::VectorXd::Zero(N);
    return still;
  }
  for (double& b : x_bound) b = std::min(b, 1e3 * finite_max);  // a point where nothing binds x

  // Backward pass: the controllable sets K_i = [0, hi_i], K_N = {0}.
  std::vector<double> hi(n, 0.0);
  for (int i = N - 1; i >= 0; --i) {
    const double delta = grid[i + 1] - grid[i];
    // Where hi_{i+1} = 0 (the last stage: end at rest) the two clips below leave a segment of
    // zero area, which rounding in Sutherland-Hodgman can empty (the stage then looked
    // uncontrollable and the motion stalled before the end): a relative slack of 1e-12 on x_{i+1}
    // keeps it a thin polygon; the forward pass clamps x_{i+1} to [0, hi_{i+1}] exactly.
    const double slack = 1e-12 * std::max(hi[i + 1], x_bound[i]);
    Polygon p(0.0, x_bound[i], -x_bound[i] / (2 * delta), hi[i + 1] / (2 * delta));
    p.clip(-1.0, -2 * delta, slack);            // x_{i+1} = x + 2 delta u >= 0
    p.clip(1.0, 2 * delta, hi[i + 1] + slack);  // x_{i+1} <= hi_{i+1}
    for (int j = 0; j < J; ++j) {
      const double a = limits.max_acceleration[j];
      p.clip(d2(i, j), d1(i, j), a);    //   q'' x + q' u <= a
      p.clip(-d2(i, j), -d1(i, j), a);  // -(q'' x + q' u) <= a
    }
    hi[i] = std::min(p.max_x(), x_bound[i]);
  }

  // Forward pass: from rest, the largest u that stays controllable.
  std::vector<double> x(n, 0.0), u(N, 0.0);
  for (int i = 0; i < N; ++i) {
    const double delta = grid[i + 1] - grid[i];
    double up = (hi[i + 1] - x[i]) / (2 * delta);
    for (int j = 0; j < J; ++j) {
      const double a = limits.max_acceleration[j], c1 = d1(i, j), c2 = d2(i, j);
      if (c1 > 0)
        up = std::min(up, (a - c2 * x[i]) / c1);
      else if (c1 < 0)
        up = std::min(up, (-a - c2 * x[i]) / c1);
    }
    x[i + 1] = std::clamp(x[i] + 2 * delta * up, 0.0, hi[i + 1]);
    u[i] = (x[i + 1] - x[i]) / (2 * delta);
  }

  Trajectory out;
  out.rate = rate;
  out.grid_s = grid;
  out.grid_sd.resize(n);
  out.grid_sdd = Eigen::Map<const Eigen::VectorXd>(u.data(), N);
  out.grid_t.resize(n);
  out.grid_t[0] = 0;
  for (int i = 0; i <= N; ++i) out.grid_sd[i] = std::sqrt(x[i]);
  for (int i = 0; i < N; ++i) {
    const double speed = out.grid_sd[i] + out.grid_sd[i + 1];
    if (!(speed > 0))
      throw_invalid("q: the path cannot be followed within the limits between s = ", grid[i], " and ", grid[i + 1]);
    out.grid_t[i + 1] = out.grid_t[i] + 2 * (grid[i + 1] - grid[i]) / speed;
  }
  const double optimal = out.grid_t[N];
  if (!(optimal * rate <= kMaxSamples))
    throw_invalid("rate: ", rate, " Hz over the optimal duration ", optimal, " s makes more than ", kMaxSamples,
                  " samples");
  out.optimal_duration = optimal;

  // Resample the optimum, slowed by `slow` >= 1 and rounded up to whole controller periods;
  // returns the worst ratio of a sample's velocity, acceleration or tool speed to its limit.
  double scale = 1;  // the slow-down of the last resample: duration / optimal, >= slow
  auto resample = [&](double slow) {
    if (!(optimal * slow * rate <= 2 * kMaxSamples))
      throw_invalid("rate: ", rate, " Hz over the duration ", optimal * slow, " s makes more than ", 2 * kMaxSamples,
                    " samples");
    const long steps = std::max(1L, static_cast<long>(std::ceil(optimal * slow * rate - 1e-9)));
    out.duration = static_cast<double>(steps) / rate;
    scale = out.duration / optimal;
    const Eigen::Index samples = steps + 1;
    out.t.resize(samples);
    out.q.resize(samples, J);
    out.qd.resize(samples, J);
    out.qdd.resize(samples, J);
    out.s.resize(samples);
    out.sd.resize(samples);
    out.tool_speed.resize(samples);
    double worst = 0;
    int seg = 0;
    Eigen::VectorXd value(J), first(J), second(J);
    for (Eigen::Index k = 0; k < samples; ++k) {
      out.t[k] = static_cast<double>(k) / rate;
      const double tau = k == steps ? optimal : static_cast<double>(k) * optimal / static_cast<double>(steps);
      while (seg < N - 1 && out.grid_t[seg + 1] <= tau) ++seg;
      double s, sd, sdd = u[seg];
      if (k == steps) {
        s = grid[N], sd = 0;
      } else {
        const double sigma = tau - out.grid_t[seg];
        sd = std::max(0.0, out.grid_sd[seg] + u[seg] * sigma);
        s = std::clamp(grid[seg] + out.grid_sd[seg] * sigma + 0.5 * u[seg] * sigma * sigma, grid[seg], grid[seg + 1]);
      }
      sd /= scale;
      sdd /= scale * scale;
      spline.evaluate(s, value.data(), first.data(), second.data(), seg);
      out.s[k] = s;
      out.sd[k] = sd;
      out.q.row(k) = value.transpose();
      out.qd.row(k) = (first * sd).transpose();
      out.qdd.row(k) = (first * sdd + second * sd * sd).transpose();
      out.tool_speed[k] = sd == 0 ? 0.0 : tool_rate(tool_point, value, first) * sd;
      for (int j = 0; j < J; ++j) {
        worst = std::max(worst, std::abs(out.qd(k, j)) / limits.max_velocity[j]);
        worst = std::max(worst, std::sqrt(std::abs(out.qdd(k, j)) / limits.max_acceleration[j]));
      }
      worst = std::max(worst, out.tool_speed[k] / limits.max_tool_speed);
    }
    return worst;
  };
  // The constraints hold at the grid points (collocation); between them, on a sharply curved
  // path, a sample may exceed a limit by a little. Slowing the whole motion by r scales
  // velocities by 1/r and accelerations by 1/r^2, so a few rounds of "slow by the worst ratio"
  // bring every streamed sample within its limits (to 1e-9), at the cost of a slightly longer
  // motion; out.optimal_duration stays TOPP-RA's optimum.
  double slow = 1;
  for (int round = 0; round < 8; ++round) {
    const double worst = resample(slow);
    if (worst <= 1 + 1e-9) break;
    slow = scale * worst * (1 + 1e-6);  // relative to what was applied: the rounding to periods included
  }
  return out;
}

Trajectory time_parameterize(const Robot& robot, const Eigen::Ref<const JointPath>& q_path,
                             const Eigen::Ref<const Eigen::VectorXd>& s, const TrajectoryLimits& limits, double rate) {
  const ToolPoint tool_point = [&robot](const Eigen::Ref<const Eigen::VectorXd>& q) -> Eigen::Vector3d {
    return robot.fk(Vector6d(q)).topRightCorner<3, 1>();
  };
  return time_parameterize(q_path, s, joint_speed_limits(limits), tool_point, rate);
}

Trajectory time_parameterize(const Robot& robot, const Eigen::Ref<const JointPath>& q, const TrajectoryLimits& limits,
                             double rate) {
  return time_parameterize(robot, q, Eigen::VectorXd(), limits, rate);
}

Trajectory time_parameterize(const RedundantArm& arm, const Eigen::Ref<const RowMatrixXd>& q_path,
                             const Eigen::Ref<const Eigen::VectorXd>& s, const JointSpeedLimits& limits, double rate) {
  if (q_path.cols() != kRedundantJoints)
    throw_invalid("q must have ", kRedundantJoints, " columns (one per joint of '", arm.name(), "'), got ",
                  q_path.cols());
  const ToolPoint tool_point = [&arm](const Eigen::Ref<const Eigen::VectorXd>& q) -> Eigen::Vector3d {
    return arm.fk(Vector7d(q)).topRightCorner<3, 1>();
  };
  return time_parameterize(q_path, s, limits, tool_point, rate);
}

Trajectory time_parameterize(const Robot& robot, const ExecutableReport& report, const TrajectoryLimits& limits,
                             double rate) {
  if (!report.executable && report.coverage == 1)  // one branch covers it, the joint interpolation leaves the path
    throw_invalid("path is not executable: between its samples the tool leaves the path by ", report.position_deviation,
                  " m (points ", report.position_deviation_index, "-", report.position_deviation_index + 1,
                  ", precision ", report.position_precision, ") and ", report.orientation_deviation, " rad (points ",
                  report.orientation_deviation_index, "-", report.orientation_deviation_index + 1, ", precision ",
                  report.orientation_precision, ")");
  if (!report.executable)
    throw_invalid("path is not executable: its best IK branch covers ", report.coverage * 100,
                  "% of the points (a trajectory needs one continuous branch from A to B)");
  return time_parameterize(robot, report.joint_angles, limits, rate);
}

}  // namespace bezga
