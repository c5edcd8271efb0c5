// Clearance and self-collision certified between samples (between_samples.hpp).
#include "bezga/analysis/between_samples.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "bezga/collision/mesh_distance.hpp"
#include "bezga/collision/motion_bound.hpp"

namespace bezga {
namespace {

constexpr double kUnbounded = std::numeric_limits<double>::infinity();
constexpr double kUnmeasured = std::numeric_limits<double>::quiet_NaN();

// One exact measurement: the distance and what it is to (an obstacle's index; unused for pairs).
struct MeasuredDistance {
  double d = kUnbounded;
  int obstacle = -1;
};

// What the bisection of one segment for one part or pair found.
struct RefinedPiece {
  double bound = kUnbounded;   // the smallest certified bound over its pieces
  double found = kUnmeasured;  // the smallest exact distance measured between the samples
  int found_obstacle = -1;
  int queries = 0;
};

// The rule a distance is held to: at least the threshold, and never in contact (a mesh crossing an
// obstacle or another mesh measures 0).
struct CertificateRule {
  double threshold;
  bool holds(double d) const { return d >= threshold && d > 0; }
};

// Certifies the piece from qa to qb (exact distances da, db at its ends, motion bound m) at
// `level` (0 = the whole segment), bisecting where the bound is not enough.
template <class Exact>
CertificateFailure refine(const Exact& exact, const CertificateRule& rule, const Vector6d& qa, const Vector6d& qb,
                          double da, double db, double m, int level, RefinedPiece& out) {
  const double bound = 0.5 * (da + db - m);
  if (rule.holds(bound)) {
    out.bound = std::min(out.bound, bound);
    return CertificateFailure::none;
  }
  if (level == kCertificateDepth) return CertificateFailure::unresolved;
  const Vector6d qm = 0.5 * (qa + qb);
  const MeasuredDistance mid = exact(qm);
  ++out.queries;
  if (!(mid.d >= out.found)) out.found = mid.d, out.found_obstacle = mid.obstacle;
  if (!rule.holds(mid.d)) return CertificateFailure::violated;
  const CertificateFailure first = refine(exact, rule, qa, qm, da, mid.d, 0.5 * m, level + 1, out);
  if (first != CertificateFailure::none) return first;
  return refine(exact, rule, qm, qb, mid.d, db, 0.5 * m, level + 1, out);
}

// The parts whose clearance the final check measures, and their exact clearance at q.
class PartClearance {
 public:
  PartClearance(const Robot& robot, const ArmMeshModel& model, const BetweenSamplesInput& input)
      : robot_(robot), model_(model), input_(input) {
    const ArmCapsules pieces = arm_capsules(robot, Vector6d::Zero());
    std::array<bool, kArmParts> left_out{}, moving_piece{};
    for (int c = 0; c < pieces.count; ++c) (input.left_out[c] ? left_out : moving_piece)[pieces.capsule[c].link] = true;
    for (int part = 0; part < kJoints; ++part)
      if (model.has_mesh(part) ? !left_out[part] : moving_piece[part]) parts.push_back(part);
    if (model.has_mesh(kToolPart)) parts.push_back(kToolPart);
  }

  std::vector<int> parts;

  // A lower bound of the tool point's clearance at q (a tool without a mesh): its exact distance
  // to the boxes, the cell's field bound beside it.
  double tool_point_bound(const Vector6d& q) const {
    const Pose tool = robot_.frames(q)[kJoints] * robot_.flange() * robot_.tool();  // as the model places it
    const Eigen::Vector3d tcp = tool.topRightCorner<3, 1>();
    double d = kUnbounded;
    for (const Box& box : *input_.boxes) d = std::min(d, point_box_distance_fcl(box, tcp));
    if (input_.cell) d = std::min(d, input_.cell->point_bound(tcp.data()));
    return d;
  }

  MeasuredDistance at(const Vector6d& q, int part) const {
    const std::vector<Box>& boxes = *input_.boxes;
    const Cell* cell = input_.cell;
    if (model_.has_mesh(part) || part == kToolPart) {  // a mesh, or the tool point (no tool mesh)
      std::array<bool, kArmParts> skip;
      skip.fill(true);
      skip[part] = false;
      const ArmClearance c = model_.clearance(q, boxes, cell, skip);
      return MeasuredDistance{c.clearance, c.box};
    }
    const ArmCapsules all = arm_capsules(robot_, q);
    ArmCapsules mine;
    MeasuredDistance out;
    for (int c = 0; c < all.count; ++c) {
      if (all.capsule[c].link != part || input_.left_out[c]) continue;
      mine.capsule[mine.count++] = all.capsule[c];
      for (std::size_t k = 0; k < boxes.size(); ++k) {
        const double d = capsule_box_clearance_fcl(boxes[k], all.capsule[c]);
        if (d < out.d) out = MeasuredDistance{d, static_cast<int>(k)};
      }
    }
    if (cell && mine.count > 0) {
      const CellClearance c = cell->arm_clearance_exact(mine);
      if (c.shape >= 0 && c.clearance < out.d)
        out = MeasuredDistance{c.clearance, static_cast<int>(boxes.size()) + c.shape};
    }
    return out;
  }

 private:
  const Robot& robot_;
  const ArmMeshModel& model_;
  const BetweenSamplesInput& input_;
};

// The outcome of one segment, reduced in order afterwards.
struct SegmentOutcome {
  bool bisected = false;
  int queries = 0;
  double clearance_bound = kUnbounded, self_bound = kUnbounded;
  CertificateFailure clearance_failure = CertificateFailure::none;
  int clearance_part = -1, clearance_obstacle = -1;
  double clearance_found = kUnmeasured;
  CertificateFailure self_failure = CertificateFailure::none;
  int self_first = -1, self_second = -1;
  double self_found = kUnmeasured;
};

}  // namespace

BetweenSamples certify_between_samples(const Robot& robot, const std::vector<Vector6d>& q,
                                       const BetweenSamplesInput& input) {
  BetweenSamples out;
  out.checked = true;
  out.threshold = input.threshold;
  const int n = static_cast<int>(q.size());
  out.segments = std::max(0, n - 1);
  if (n < 2) return out;
  const Cell* cell = input.cell && !input.cell->empty() ? input.cell : nullptr;
  BetweenSamplesInput in = input;
  in.cell = cell;
  const ArmMeshModel model(robot);
  const PartMotionBounds motion = part_motion_bounds(robot);
  const PartClearance clearance(robot, model, in);
  const bool obstacles = (in.boxes && !in.boxes->empty()) || cell;
  const std::vector<SelfCollisionPair>& pairs = model.checked_pairs();
  const int parts = static_cast<int>(clearance.parts.size());
  const CertificateRule clearance_rule{in.threshold}, self_rule{0.0};

  // Per segment a violation on any part (pair) is said before one left unresolved.
  std::vector<SegmentOutcome> outcome(static_cast<std::size_t>(n - 1));
  // The clearance: the samples' bounds with the largest motion first; the exact ends where not enough.
  std::vector<std::uint8_t> needs_parts(static_cast<std::size_t>(n - 1), 0),
      sample_needed(static_cast<std::size_t>(n), 0);
  if (obstacles && parts > 0)
    for (int i = 0; i + 1 < n; ++i) {
      const Vector6d dq = q[i + 1] - q[i];
      double most = 0;
      for (int part : clearance.parts) most = std::max(most, motion.motion(part, dq));
      const double bound = in.lower ? 0.5 * (in.lower[i] + in.lower[i + 1] - most) : -kUnbounded;
      if (clearance_rule.holds(bound)) {
        outcome[i].clearance_bound = bound;
      } else {
        needs_parts[i] = 1;
        sample_needed[i] = sample_needed[i + 1] = 1;
      }
    }
  // The tool point (a tool without a mesh): its own bound at every sample with its own motion, the
  // exact ends where not enough.
  const bool tool_point = obstacles && !model.has_mesh(kToolPart);
  std::vector<std::uint8_t> tool_needed(static_cast<std::size_t>(n - 1), 0),
      tool_sample_needed(static_cast<std::size_t>(n), 0);
  if (tool_point) {
    std::vector<double> tool_lower(static_cast<std::size_t>(n));
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; ++i) tool_lower[i] = clearance.tool_point_bound(q[i]);
    for (int i = 0; i + 1 < n; ++i) {
      const double bound = 0.5 * (tool_lower[i] + tool_lower[i + 1] - motion.motion(kToolPart, q[i + 1] - q[i]));
      if (clearance_rule.holds(bound)) {
        outcome[i].clearance_bound = std::min(outcome[i].clearance_bound, bound);
      } else {
        tool_needed[i] = 1;
        tool_sample_needed[i] = tool_sample_needed[i + 1] = 1;
      }
    }
  }
  // The pairs: their capsule bounds at every sample first, the exact distance where not enough.
  const std::size_t pair_count = pairs.size();
  std::vector<double> pair_lower(static_cast<std::size_t>(n) * pair_count);
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i)
    for (std::size_t p = 0; p < pair_count; ++p)
      pair_lower[i * pair_count + p] = model.pair_bound(q[i], pairs[p].first, pairs[p].second);
  std::vector<std::uint8_t> pair_needed(static_cast<std::size_t>(n - 1) * pair_count, 0),
      pair_sample_needed(static_cast<std::size_t>(n) * pair_count, 0);
  for (int i = 0; i + 1 < n; ++i)
    for (std::size_t p = 0; p < pair_count; ++p) {
      const double m = motion.relative_motion(pairs[p].first, pairs[p].second, q[i + 1] - q[i]);
      const double bound = 0.5 * (pair_lower[i * pair_count + p] + pair_lower[(i + 1) * pair_count + p] - m);
      if (self_rule.holds(bound)) {
        outcome[i].self_bound = std::min(outcome[i].self_bound, bound);
      } else {
        pair_needed[i * pair_count + p] = 1;
        pair_sample_needed[i * pair_count + p] = pair_sample_needed[(i + 1) * pair_count + p] = 1;
      }
    }
  std::vector<MeasuredDistance> at_sample(static_cast<std::size_t>(n) * parts), tool_at(static_cast<std::size_t>(n));
  std::vector<double> pair_at(static_cast<std::size_t>(n) * pair_count, kUnbounded);
  std::vector<int> counted(static_cast<std::size_t>(n), 0);
#pragma omp parallel for schedule(dynamic, 16)
  for (int i = 0; i < n; ++i) {
    if (sample_needed[i])
      for (int p = 0; p < parts; ++p) at_sample[i * parts + p] = clearance.at(q[i], clearance.parts[p]);
    counted[i] = sample_needed[i] ? parts : 0;
    if (tool_sample_needed[i]) tool_at[i] = clearance.at(q[i], kToolPart), ++counted[i];
    for (std::size_t p = 0; p < pair_count; ++p)
      if (pair_sample_needed[i * pair_count + p]) {
        pair_at[i * pair_count + p] = model.pair_distance(q[i], pairs[p].first, pairs[p].second);
        ++counted[i];
      }
  }
#pragma omp parallel for schedule(dynamic, 16)
  for (int i = 0; i < n - 1; ++i) {
    SegmentOutcome& o = outcome[i];
    const Vector6d dq = q[i + 1] - q[i];
    // One part's clearance along the segment from its exact distances a, b at the ends.
    const auto certify_part = [&](int part, const MeasuredDistance& a, const MeasuredDistance& b) {
      if (!clearance_rule.holds(a.d) || !clearance_rule.holds(b.d)) return;  // the samples' own check says it
      RefinedPiece r;
      const auto exact = [&](const Vector6d& qm) { return clearance.at(qm, part); };
      const CertificateFailure f =
          refine(exact, clearance_rule, q[i], q[i + 1], a.d, b.d, motion.motion(part, dq), 0, r);
      o.queries += r.queries;
      o.bisected = o.bisected || r.queries > 0;
      o.clearance_bound = std::min(o.clearance_bound, r.bound);
      if (f == CertificateFailure::violated ||
          (f != CertificateFailure::none && o.clearance_failure == CertificateFailure::none))
        o.clearance_failure = f, o.clearance_part = part, o.clearance_found = r.found,
        o.clearance_obstacle =
            std::isnan(r.found)
                ? std::min(a, b, [](const MeasuredDistance& x, const MeasuredDistance& y) { return x.d < y.d; })
                      .obstacle
                : r.found_obstacle;
    };
    for (int p = 0; needs_parts[i] && p < parts && o.clearance_failure != CertificateFailure::violated; ++p)
      certify_part(clearance.parts[p], at_sample[i * parts + p], at_sample[(i + 1) * parts + p]);
    if (tool_needed[i] && o.clearance_failure != CertificateFailure::violated)
      certify_part(kToolPart, tool_at[i], tool_at[i + 1]);
    for (std::size_t p = 0; p < pair_count && o.self_failure != CertificateFailure::violated; ++p) {
      if (!pair_needed[i * pair_count + p]) continue;
      const double a = pair_at[i * pair_count + p], b = pair_at[(i + 1) * pair_count + p];
      if (!self_rule.holds(a) || !self_rule.holds(b)) continue;  // in contact at a sample: the samples' check
      const int first = pairs[p].first, second = pairs[p].second;
      RefinedPiece r;
      const auto exact = [&](const Vector6d& qm) {
        return MeasuredDistance{model.pair_distance(qm, first, second), -1};
      };
      const CertificateFailure f =
          refine(exact, self_rule, q[i], q[i + 1], a, b, motion.relative_motion(first, second, dq), 0, r);
      o.queries += r.queries;
      o.bisected = o.bisected || r.queries > 0;
      o.self_bound = std::min(o.self_bound, r.bound);
      if (f == CertificateFailure::violated ||
          (f != CertificateFailure::none && o.self_failure == CertificateFailure::none))
        o.self_failure = f, o.self_first = first, o.self_second = second, o.self_found = r.found;
    }
  }
  for (int i = 0; i < n; ++i) out.exact_queries += counted[i];
  for (int i = 0; i + 1 < n; ++i) {
    const SegmentOutcome& o = outcome[i];
    out.exact_queries += o.queries;
    out.bisected_segments += o.bisected ? 1 : 0;
    out.clearance_bound = std::min(out.clearance_bound, o.clearance_bound);
    out.self_distance_bound = std::min(out.self_distance_bound, o.self_bound);
    if (o.clearance_failure != CertificateFailure::none && out.clearance_index < 0)
      out.clearance_failure = o.clearance_failure, out.clearance_index = i, out.clearance_part = o.clearance_part,
      out.clearance_box = o.clearance_obstacle, out.clearance_found = o.clearance_found;
    if (o.self_failure != CertificateFailure::none && out.self_index < 0)
      out.self_failure = o.self_failure, out.self_index = i, out.self_first = o.self_first,
      out.self_second = o.self_second, out.self_found = o.self_found;
  }
  return out;
}

}  // namespace bezga
