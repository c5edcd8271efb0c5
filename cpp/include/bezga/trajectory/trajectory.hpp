#pragma once
// Time-optimal joint trajectories along a joint path: TOPP-RA, the reachability-analysis method of
// H. Pham and Q.-C. Pham, "A New Approach to Time-Optimal Path Parameterization based on
// Reachability Analysis", IEEE Transactions on Robotics 34(3), 2018.
//
// The path q(s) is given by its samples q_0..q_{N} at grid points s_0 < ... < s_N (by default
// s_i = i / N: for a planned path, the Bézier parameter of each point). A not-a-knot cubic spline
// through the samples (spline.hpp) gives q'(s) and q''(s). With x = sdot^2 and u = sddot, and
// x_{i+1} = x_i + 2 (s_{i+1} - s_i) u_i (constant sddot on each grid step), the constraints at
// grid point i (collocation) are, per joint j,
//   velocity      x q'_j^2 <= v_j^2
//   acceleration  |q'_j u + q''_j x| <= a_j
// and, with a maximum tool speed V, x |p'(s)|^2 <= V^2 (p = the tool point, p' = dp/ds from central
// differences of Robot::fk along q'). The backward pass computes the controllable sets
// K_i = [0, x_max_i] from K_N = {0} (end at rest); each stage is a linear program in the two
// variables (x_i, u_i), solved exactly by clipping the box of x and u with each half-plane
// (Sutherland-Hodgman on a convex polygon of at most ~20 vertices) and taking the largest x of
// the polygon: no LP library. The forward pass starts at rest, x_0 = 0, and takes the largest
// u_i that keeps x_{i+1} in K_{i+1}: the greedy choice that is time-optimal (Pham & Pham, Thm 3).
//
// Time along the grid: t_{i+1} = t_i + 2 (s_{i+1} - s_i) / (sqrt(x_i) + sqrt(x_{i+1})). The result
// is resampled at the controller rate: the optimal duration T* is rounded up to a whole number of
// controller periods, T = K / rate, by slowing the whole motion by T / T* >= 1 (velocities scale
// by T* / T, accelerations by its square: the limits still hold), so the K + 1 samples
// t_k = k / rate end exactly at rest at t_K = T. Between grid points the constraints are not
// enforced by TOPP-RA (collocation), and on a sharply curved path a sample between them can exceed
// a limit by a few percent; so the resampled samples are checked, and while one exceeds a limit
// the whole motion is slowed by the worst ratio r (velocities scale by 1/r, accelerations by
// 1/r^2) and resampled: every streamed sample's qd, qdd and tool speed are within the limits to
// 1e-9 relative, and `duration` >= `optimal_duration` says what that cost.
//
// Any number of joints J (six for a Robot, seven for a RedundantArm, J >= 1 for a joint path with
// its own tool point): the constraints above are per joint, so the method is the same over J; the
// six-joint entry points run the J-joint one with J = 6 (the same doubles as before it existed).
#include <Eigen/Core>
#include <functional>
#include <limits>

#include "bezga/analysis/executable.hpp"
#include "bezga/geometry/bezier.hpp"
#include "bezga/kinematics/redundant_arm.hpp"
#include "bezga/kinematics/robot.hpp"

namespace bezga {

struct TrajectoryLimits {
  Joints max_velocity{};                                            // rad/s, in [kMinSpeedLimit, kMaxSpeedLimit]
  Joints max_acceleration{};                                        // rad/s^2, in [kMinSpeedLimit, kMaxSpeedLimit]
  double max_tool_speed = std::numeric_limits<double>::infinity();  // m/s, in the same range; +inf = none
};

// Limits over J joints: max_velocity and max_acceleration have J entries each.
struct JointSpeedLimits {
  Eigen::VectorXd max_velocity;      // rad/s, J entries in [kMinSpeedLimit, kMaxSpeedLimit]
  Eigen::VectorXd max_acceleration;  // rad/s^2, J entries, the same range
  double max_tool_speed = std::numeric_limits<double>::infinity();  // m/s, in the same range; +inf = none
};

// The tool point in the world (m) at a joint vector of J entries: what the tool speed is the speed of.
using ToolPoint = std::function<Eigen::Vector3d(const Eigen::Ref<const Eigen::VectorXd>& q)>;

// The robot's own limits (Robot::max_velocity, max_acceleration), no tool-speed limit.
TrajectoryLimits robot_limits(const Robot& robot);
// The seven-joint arm's own limits (RedundantArm::max_velocity, max_acceleration: its preset's or
// its URDF's <limit velocity>), no tool-speed limit.
JointSpeedLimits robot_limits(const RedundantArm& arm);

constexpr double kDefaultControllerRate = 250;  // Hz
constexpr double kMaxControllerRate = 1e5;      // Hz: far above any controller; bounds the memory

struct Trajectory {
  double rate = kDefaultControllerRate;  // Hz
  double duration = 0;                   // s, = t(K): the optimum rounded up to whole periods
  double optimal_duration = 0;           // s, T*: TOPP-RA's duration before rounding
  Eigen::VectorXd t;                     // K + 1 sample times k / rate
  RowMatrixXd q, qd, qdd;                // (K + 1) x J (6 for a Robot, 7 for a RedundantArm): rad, rad/s, rad/s^2
  Eigen::VectorXd s, sd;                 // the path parameter and its rate at each sample
  Eigen::VectorXd tool_speed;            // K + 1, m/s
  // TOPP-RA on the grid: the parameter, sdot at each grid point and sddot on each step
  // (N + 1, N + 1, N), and the optimal time of each grid point (N + 1).
  Eigen::VectorXd grid_s, grid_sd, grid_sdd, grid_t;
};

// The time-optimal trajectory along the joint path q (n x 6, n >= 2, finite) at the grid s
// (n strictly increasing values; empty = s_i = i / (n - 1)), starting and ending at rest.
// Throws InvalidArgument naming the argument: "q ...", "s ...", "max_velocity[j] ...",
// "max_acceleration[j] ...", "max_tool_speed ...", "rate ...".
Trajectory time_parameterize(const Robot& robot, const Eigen::Ref<const JointPath>& q,
                             const Eigen::Ref<const Eigen::VectorXd>& s, const TrajectoryLimits& limits,
                             double rate = kDefaultControllerRate);
Trajectory time_parameterize(const Robot& robot, const Eigen::Ref<const JointPath>& q, const TrajectoryLimits& limits,
                             double rate = kDefaultControllerRate);

// The same over J joints: q is n x J (J >= 1, J = limits' lengths), the tool point from `tool_point`
// (required: it gives tool_speed). Throws InvalidArgument as above, and "max_velocity must have J
// entries ..." when the lengths differ from q's columns.
Trajectory time_parameterize(const Eigen::Ref<const RowMatrixXd>& q, const Eigen::Ref<const Eigen::VectorXd>& s,
                             const JointSpeedLimits& limits, const ToolPoint& tool_point,
                             double rate = kDefaultControllerRate);

// A seven-joint arm's joint path q (n x 7), the tool point from RedundantArm::fk; limits of 7 entries.
Trajectory time_parameterize(const RedundantArm& arm, const Eigen::Ref<const RowMatrixXd>& q,
                             const Eigen::Ref<const Eigen::VectorXd>& s, const JointSpeedLimits& limits,
                             double rate = kDefaultControllerRate);

// The trajectory along the best branch of an executable path (analyse_executable): throws
// InvalidArgument ("path is not executable: ...") unless report.executable.
Trajectory time_parameterize(const Robot& robot, const ExecutableReport& report, const TrajectoryLimits& limits,
                             double rate = kDefaultControllerRate);

}  // namespace bezga
