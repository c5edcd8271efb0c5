// A refused path's passage near a wrist singularity made straight through it (steps.hpp,
// cross_wrist_singularity).
//
// Why: at a fixed tool rotation the wrist is singular (sin theta5 = 0) on a curve of tool
// positions, and a path that passes that curve at a small distance turns theta4 and theta6 by
// about pi within a few samples, faster than the check's step allows. The grid's straight edges
// between lattice points pass it at whatever distance the lattice gives, so near the curve
// almost every path the search proposes breaks there. A path that meets the curve exactly, on a
// straight line, does not turn the wrist at all: theta5 passes through 0 (the check's walk goes
// on with the wrist partner), theta4 and theta6 keep their angles on either side. So the passage
// is replaced by such a line: from a vertex before the break, through a point found on the
// singular curve, to a vertex after it, and the whole polyline is judged by the unchanged check.
#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "planning/roadmap/steps.hpp"

namespace bezga::roadmap {
namespace {

// sin theta5 * (cos theta4, sin theta4) in the canonical angles of arm configuration k at a tool
// point: the same on both wrist branches, smooth through theta5 = 0, and 0 exactly on the
// singular curve. nullopt where the configuration does not reach the point.
std::optional<Eigen::Vector2d> wrist_vector(const Robot& robot, const Eigen::Matrix3d& rotation,
                                            const Eigen::Vector3d& p, int k) {
  Pose pose = Pose::Identity();
  pose.topLeftCorner<3, 3>() = rotation;
  pose.topRightCorner<3, 1>() = p;
  const IkSolution s = solve_ik(robot, pose);
  const int b = 2 * k;
  if (!s.reachable[b] || !s.q[b].allFinite()) return std::nullopt;
  const double t4 = robot.signs()[3] * s.q[b][3] + robot.dh().offset[3];
  const double t5 = robot.signs()[4] * s.q[b][4] + robot.dh().offset[4];
  return Eigen::Vector2d(std::sin(t5) * std::cos(t4), std::sin(t5) * std::sin(t4));
}

// The derivative of wrist_vector at p (2 x 3, forward differences); false where a neighbour is
// out of reach.
bool wrist_jacobian(const Robot& robot, const Eigen::Matrix3d& rotation, const Eigen::Vector3d& p, int k,
                    const Eigen::Vector2d& u, Eigen::Matrix<double, 2, 3>& jacobian) {
  constexpr double kStep = 1e-7;  // m
  for (int a = 0; a < 3; ++a) {
    Eigen::Vector3d x = p;
    x[a] += kStep;
    const std::optional<Eigen::Vector2d> ux = wrist_vector(robot, rotation, x, k);
    if (!ux) return false;
    jacobian.col(a) = (*ux - u) / kStep;
  }
  return true;
}

// The point of the singular curve nearest p0 that Newton's steps (least norm: the curve has a
// line of such points) reach within max_move of it; nullopt when they do not.
std::optional<Eigen::Vector3d> singular_point(const Robot& robot, const Eigen::Matrix3d& rotation,
                                              const Eigen::Vector3d& p0, int k, double max_move) {
  constexpr double kOnCurve = 1e-13;  // |sin theta5|: far below what the check's samples resolve
  Eigen::Vector3d p = p0;
  for (int it = 0; it < 40; ++it) {
    const std::optional<Eigen::Vector2d> u = wrist_vector(robot, rotation, p, k);
    if (!u) return std::nullopt;
    if (u->norm() < kOnCurve) return p;
    Eigen::Matrix<double, 2, 3> jacobian;
    if (!wrist_jacobian(robot, rotation, p, k, *u, jacobian)) return std::nullopt;
    // Least norm: where the singular set is a surface (the tool's axis along joint 1's) J has rank 1.
    Eigen::CompleteOrthogonalDecomposition<Eigen::Matrix<double, 2, 3>> solver(jacobian);
    solver.setThreshold(1e-9);
    if (solver.rank() == 0) return std::nullopt;
    Eigen::Vector3d step = solver.solve(-*u);
    if (!step.allFinite()) return std::nullopt;
    const double length = step.norm();
    if (length > 0.02) step *= 0.02 / length;  // m: stay near the path
    p += step;
    if (!((p - p0).norm() <= max_move)) return std::nullopt;
  }
  return std::nullopt;
}

// The joints at each vertex of a polyline on configuration k, each solved with the one before as
// reference (A's on the path's first node), the wrist branch nearer it.
JointPath vertex_joints(const Query& q, const Points& polyline, const Vector6d& at_a, int k) {
  JointPath joints(polyline.rows(), kJoints);
  Vector6d reference = at_a;
  joints.row(0) = at_a.transpose();
  for (Eigen::Index i = 1; i < polyline.rows(); ++i) {
    Pose pose = Pose::Identity();
    pose.topLeftCorner<3, 3>() = q.rotation();
    pose.topRightCorner<3, 1>() = polyline.row(i).transpose();
    const IkSolution s = solve_ik(q.robot(), pose, &reference);
    Vector6d best = reference;
    double best_step = std::numeric_limits<double>::infinity();
    for (int c : {2 * k, 2 * k + 1}) {
      if (!s.valid[c]) continue;
      const double step = (s.q[c] - reference).cwiseAbs().maxCoeff();
      if (step < best_step) best_step = step, best = s.q[c];
    }
    joints.row(i) = best.transpose();
    reference = best;
  }
  return joints;
}

// Below this |sin theta5| near a break the passage counts as one through the wrist singularity.
constexpr double kNearSingular = 0.3;
// Two passes over the refused paths, the second wider: the vertices tried on either side of the
// broken edge, the distances (in grid steps) the line runs on past the point on the curve, and
// the checks the pass may spend.
struct Pass {
  int window;
  std::vector<double> beyond;
  int max_checks;
};
const std::array<Pass, 2> kPasses{Pass{4, {1.0, 2.0}, 2000}, Pass{6, {1.0, 2.0, 3.0, 0.5}, 6000}};

// The polyline of `nodes` with vertices i+1 .. j-1 replaced by `middle`.
Points spliced(const Query& q, const std::vector<std::size_t>& nodes, int i, int j,
               const std::vector<Eigen::Vector3d>& middle) {
  const int kept = i + 1 + static_cast<int>(nodes.size()) - j;
  Points out(kept + static_cast<int>(middle.size()), 3);
  int r = 0;
  for (int v = 0; v <= i; ++v) out.row(r++) = q.position(nodes[static_cast<std::size_t>(v)]).transpose();
  for (const Eigen::Vector3d& p : middle) out.row(r++) = p.transpose();
  for (int v = j; v < static_cast<int>(nodes.size()); ++v)
    out.row(r++) = q.position(nodes[static_cast<std::size_t>(v)]).transpose();
  return out;
}

// Crossings of one refused path, tried in a fixed order until one passes the check.
std::optional<CheckedPath> cross_one(Query& q, const CheckedPath& refused, Tier tier, const Pass& pass, int& checks) {
  const std::vector<std::size_t>& nodes = refused.nodes;
  const int m = static_cast<int>(nodes.size());
  const int e = refused.check.broken_edge;
  const int k = refused.configuration;
  if (e < 0 || e + 1 >= m) return std::nullopt;
  const Robot& robot = q.robot();
  const Eigen::Matrix3d& rotation = q.rotation();
  const double h = q.resolution();

  // The point of the passage nearest the singular curve: edges around the break, nine points each.
  double least = std::numeric_limits<double>::infinity();
  Eigen::Vector3d p0 = q.position(nodes[static_cast<std::size_t>(e)]);
  for (int edge = std::max(0, e - 2); edge <= std::min(m - 2, e + 2); ++edge) {
    const Eigen::Vector3d a = q.position(nodes[static_cast<std::size_t>(edge)]);
    const Eigen::Vector3d b = q.position(nodes[static_cast<std::size_t>(edge + 1)]);
    for (int s = 0; s <= 8; ++s) {
      const Eigen::Vector3d p = a + (b - a) * (s / 8.0);
      const std::optional<Eigen::Vector2d> u = wrist_vector(robot, rotation, p, k);
      if (u && u->norm() < least) least = u->norm(), p0 = p;
    }
  }
  if (!(least < kNearSingular)) return std::nullopt;
  const std::optional<Eigen::Vector3d> found = singular_point(robot, rotation, p0, k, 3 * h);
  if (!found) return std::nullopt;
  const Eigen::Vector3d s = *found;
  const std::optional<Eigen::Vector2d> us = wrist_vector(robot, rotation, s, k);
  Eigen::Matrix<double, 2, 3> jacobian;
  if (!us || !wrist_jacobian(robot, rotation, s, k, *us, jacobian)) return std::nullopt;
  const double scale = jacobian.norm();
  // A line nearly along the curve stays near it too long: its wrist turns as the path's did.
  const auto transverse = [&](const Eigen::Vector3d& v) { return (jacobian * v).norm() >= 0.25 * scale; };

  const int b0 = q.branch(nodes[0]);
  const double joint6 = q.angles_d(nodes[0])[kJoints - 1];
  for (int di = 0; di <= pass.window; ++di)
    for (int dj = 0; dj <= pass.window; ++dj) {
      const int i = e - di, j = e + 1 + dj;
      if (i < 0 || j >= m) continue;
      const Eigen::Vector3d xi = q.position(nodes[static_cast<std::size_t>(i)]);
      const Eigen::Vector3d xj = q.position(nodes[static_cast<std::size_t>(j)]);
      std::vector<std::vector<Eigen::Vector3d>> middles;
      // From x_i straight through S, on past it, then to x_j; the mirror of that; and the chord's
      // direction through S, a step or two either side.
      const Eigen::Vector3d in = s - xi, out = xj - s;
      if (in.norm() > 1e-9 && transverse(in.normalized())) {
        const Eigen::Vector3d v = in.normalized();
        for (double t : pass.beyond) middles.push_back({s, s + t * h * v});
      }
      if (out.norm() > 1e-9 && transverse(out.normalized())) {
        const Eigen::Vector3d v = out.normalized();
        for (double t : pass.beyond) middles.push_back({s - t * h * v, s});
      }
      const Eigen::Vector3d chord = xj - xi;
      if (chord.norm() > 1e-9 && transverse(chord.normalized())) {
        const Eigen::Vector3d v = chord.normalized();
        for (double t : pass.beyond) middles.push_back({s - t * h * v, s, s + t * h * v});
      }
      for (const std::vector<Eigen::Vector3d>& middle : middles) {
        if (checks >= pass.max_checks) return std::nullopt;
        ++checks;
        Points polyline = spliced(q, nodes, i, j, middle);
        const int crossing = i + 1 + static_cast<int>(std::find(middle.begin(), middle.end(), s) - middle.begin());
        const Check c = q.check_polyline(polyline, b0, joint6, tier);
        if (c.broken_edge >= 0) continue;
        CheckedPath path{nodes, c, k};
        path.joints = vertex_joints(q, polyline, q.angles_d(nodes[0]), k);
        path.polyline = std::move(polyline);
        path.crossing = crossing;
        return path;
      }
    }
  return std::nullopt;
}

}  // namespace

std::optional<CheckedPath> cross_wrist_singularity(Query& q, const Searched& searched) {
  if (q.joint6_free()) return std::nullopt;  // joint 6 held: the wrist's free angle is not this one
  for (const Pass& pass : kPasses) {
    int checks = 0;
    for (Tier tier : {Tier::safe_distance, Tier::touch_free})
      for (const auto& [at, refused] : searched.refused_paths) {
        if (at != tier) continue;
        std::optional<CheckedPath> found = cross_one(q, refused, tier, pass, checks);
        if (found) return found;
      }
  }
  return std::nullopt;
}

}  // namespace bezga::roadmap
