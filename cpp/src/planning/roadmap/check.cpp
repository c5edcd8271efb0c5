// The executable check of a path the search found (query.hpp, Query::check): the test the
// executable objective applies to a curve, on the polyline resampled by arc length.
#include <algorithm>

#include "bezga/geometry/composite.hpp"
#include "bezga/geometry/orientation.hpp"
#include "planning/roadmap/query.hpp"

namespace bezga::roadmap {

Check Query::check(const std::vector<std::size_t>& nodes, Tier tier) {
  Points polyline(static_cast<Eigen::Index>(nodes.size()), 3);
  for (std::size_t i = 0; i < nodes.size(); ++i) polyline.row(static_cast<Eigen::Index>(i)) = position(nodes[i]);
  return check_polyline(polyline, branch(nodes[0]), angles_d(nodes[0])[kJoints - 1], tier);
}

Check Query::check_polyline(const Points& polyline, int b, double joint6, Tier tier, JointPath* walked) {
  Check out;
  const int n = points_;
  const ArcLengthSamples samples = arc_length_samples(polyline, n);
  const Points& path = samples.points;
  out.length = samples.length;
  JointPath angles(n, kJoints);
  if (joint6_free_) {
    ik_.q.resize(static_cast<std::size_t>(n) * 8 * kJoints);
    ik_.valid.resize(static_cast<std::size_t>(n) * 8);
    ik_.singular.resize(static_cast<std::size_t>(n) * 8);
    const int at = walk_joint6_free(path, b, joint6, default_max_joint_step(n), angles);
    if (at >= 0) {
      out.broken_edge = samples.edge[static_cast<std::size_t>(at)];
      const std::size_t k0 = static_cast<std::size_t>(std::max(0, at - 1)) * 8, k1 = static_cast<std::size_t>(at) * 8;
      out.step_break =
          at > 0 && (ik_.valid[k0 + b] || ik_.valid[k0 + (b ^ 1)]) && (ik_.valid[k1 + b] || ik_.valid[k1 + (b ^ 1)]);
      return out;
    }
    check_clearance(path, samples.edge, angles, tier, out);
    if (walked) *walked = std::move(angles);
    return out;
  }
  const OrientationPath orientation(grid_.rotation());
  ik_.q.resize(static_cast<std::size_t>(n) * 8 * kJoints);
  ik_.valid.resize(static_cast<std::size_t>(n) * 8);
  ik_.singular.resize(static_cast<std::size_t>(n) * 8);
  solve_path_ik_batch(robot_, path.data(), n, orientation, ik_);
  const BranchStretch s =
      walk_branch(robot_, path.data(), n, orientation, ik_, b, default_max_joint_step(n), angles.data(), 0, true);
  if (s.size() < n) {
    // The break: where the longest stretch starts (it broke just before) or ends.
    const int at = s.first > 0 ? s.first : std::min(n - 1, s.last + 1);
    const int i0 = std::max(0, at - 1);
    out.broken_edge = samples.edge[at];
    const std::size_t k0 = static_cast<std::size_t>(i0) * 8, k1 = static_cast<std::size_t>(at) * 8;
    const bool valid0 = ik_.valid[k0 + b] || ik_.valid[k0 + (b ^ 1)];
    const bool valid1 = ik_.valid[k1 + b] || ik_.valid[k1 + (b ^ 1)];
    out.step_break = s.first >= 0 && valid0 && valid1;
    return out;
  }
  check_clearance(path, samples.edge, angles, tier, out);
  if (walked) *walked = std::move(angles);
  return out;
}

void Query::check_clearance(const Points& path, const std::vector<int>& edge, const JointPath& angles, Tier tier,
                            Check& out) const {
  if (no_obstacles()) return;
  const int boxes = static_cast<int>(boxes_.size());
  for (Eigen::Index i = 0; i < path.rows(); ++i) {
    const Vector6d q = angles.row(i).transpose();
    const Eigen::Vector3d p = path.row(i).transpose();
    Clearance c = clearance_of(q, p);
    // Below the safe distance a bound decides nothing: the sample is measured exactly, so every
    // refusal and the clear flag rest on exact distances (above it the bound already clears).
    if (cell_ && c.box >= boxes && c.value < delta_) c = exact_clearance_of(q, p);
    out.clearance = std::min(out.clearance, c.value);
    const Clearance l = left_out_clearance(q);
    if (l.value < out.left_out.value) out.left_out = l;
    const bool ok = tier == Tier::safe_distance ? c.value >= delta_ : (tier == Tier::touch_free ? c.value > 0 : true);
    if (!ok) {
      out.broken_edge = edge[static_cast<std::size_t>(i)];
      return;
    }
  }
}

int Query::walk_joint6_free(const Points& path, int b, double joint6, double max_step, JointPath& angles) {
  const int n = static_cast<int>(path.rows());
  solve_path_ik_batch(robot_, path.data(), n, OrientationPath(grid_.rotation()), ik_);
  return walk_joint6_held(robot_, ik_, n, b, joint6, max_step, angles);
}

int walk_joint6_held(const Robot& robot, const PathIk& ik, int n, int b, double joint6, double max_step,
                     JointPath& angles) {
  int label = b;
  Vector6d reference;
  for (int i = 0; i < n; ++i) {
    bool found = false;
    for (int c : {label, label ^ 1}) {
      if (i == 0 && c != b) continue;  // the path starts on its own branch
      const std::size_t k = static_cast<std::size_t>(i) * 8 + c;
      if (!ik.valid[k]) continue;
      Vector6d q = Eigen::Map<const Vector6d>(ik.q.data() + k * kJoints);
      q[kJoints - 1] = joint6;
      if (i > 0) {
        if (ik.singular[k]) q[3] = reference[3];  // theta5 at 0: theta4 is free with joint 6
        q = robot.nearest_alternative(q, reference);
        q[kJoints - 1] = joint6;
        if (!((q - reference).head<kJoints - 1>().cwiseAbs().maxCoeff() <= max_step)) continue;
      }
      angles.row(i) = q.transpose();
      reference = q;
      label = c;
      found = true;
      break;
    }
    if (!found) return i;
  }
  return -1;
}
}  // namespace bezga::roadmap
