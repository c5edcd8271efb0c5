#pragma once
// Clearance and self-collision certified between the samples of a stretch, not only at them:
// conservative advancement (Schwarzer, Saha and Latombe 2005).
//
// A controller moves joint-linearly from q_i to q_(i+1). Along that motion no point of part k
// moves farther than M_k (collision/motion_bound.hpp), so part k's exact distance to the
// obstacles is M_k-Lipschitz in the segment's parameter, and with d_i, d_(i+1) at the ends it is
// at least (d_i + d_(i+1) - M_k) / 2 all along the segment. A pair of parts (a, b) likewise with
// the motion of the joints between them. Per segment, cheapest first:
//  * clearance: the samples' lower bounds of the whole arm's clearance (ExecutableReport::
//    clearance) with the largest M_k; where that bound is below the threshold, each part's exact
//    distance at both ends (mesh_distance.hpp, what the final check measures) with its own M_k;
//  * self-collision: each checked pair's bound from the meshes' bounding capsules
//    (ArmMeshModel::pair_bound) at both ends, then its exact mesh distance (FCL) where not enough;
//  * where a bound is still below the threshold (clearance: below `threshold`; self-collision:
//    not above 0), the exact distance at the joint-space midpoint, and the same on each half
//    (half the motion), down to kCertificateDepth levels (level 1 = the midpoint: 2^12 pieces at
//    the last). A measurement below the threshold (self: in contact) is a violation found between
//    the samples; a piece still uncertified at the last level is unresolved. Either way the
//    segment is not certified.
// A segment with an end already below the threshold for a part (or in contact for a pair) is left
// to the samples' own check. The parts are those the final check measures: links 1..6 and the
// tool's mesh, with the left-out pieces (status.hpp: the pinned pieces) out as the final check
// leaves them out (a mesh part with a left-out piece as a whole); a tool without a mesh is its
// tool point (the TCP, never left out), certified on its own: its lower bound at every sample (the
// exact distance to the boxes, the cell's field bound) with its own motion M_tool, then its exact
// distance at both ends and the bisection where not enough, as a part. Its failures name part
// kToolPart. Segments are independent and taken in parallel; the
// first (lowest) segment that fails is reported, whatever the thread count.
#include <array>
#include <limits>
#include <vector>

#include "bezga/collision/capsules.hpp"
#include "bezga/collision/cell.hpp"
#include "bezga/collision/obstacles.hpp"
#include "bezga/core/math.hpp"
#include "bezga/kinematics/robot.hpp"

namespace bezga {

constexpr int kCertificateDepth = 12;

// Why a segment is not certified.
enum class CertificateFailure { none, violated, unresolved };

struct BetweenSamples {
  bool checked = false;       // the certificate ran (ExecutableOptions::certify_between_samples, a stretch from A to B)
  double threshold = 0;       // m, the clearance certified (the status's safe distance)
  int segments = 0;           // segments of the stretch
  int bisected_segments = 0;  // segments that needed a measurement between their samples
  int exact_queries = 0;      // exact distance queries made (at the ends and between them)
  // The smallest certified lower bound (m) between samples over the certified pieces: of the
  // clearance (+inf without obstacles) and of the checked pairs' distance (+inf without pairs).
  double clearance_bound = std::numeric_limits<double>::infinity();
  double self_distance_bound = std::numeric_limits<double>::infinity();
  // The first segment whose clearance is not certified (between sample `clearance_index` and the
  // next; -1 when every one is), the part (0..5 = link 1..6, kToolPart), the obstacle (a box's
  // index, or boxes.size() + a shape's) and the smallest exact distance measured between its
  // samples (a violation: below the threshold; NaN when nothing was measured there).
  CertificateFailure clearance_failure = CertificateFailure::none;
  int clearance_index = -1, clearance_part = -1, clearance_box = -1;
  double clearance_found = std::numeric_limits<double>::quiet_NaN();
  // The same for self-collision: the first segment and pair not certified.
  CertificateFailure self_failure = CertificateFailure::none;
  int self_index = -1, self_first = -1, self_second = -1;
  double self_found = std::numeric_limits<double>::quiet_NaN();
};

struct BetweenSamplesInput {
  const std::vector<Box>* boxes = nullptr;
  const Cell* cell = nullptr;                    // null or empty: boxes only
  double threshold = 0;                          // m, finite and >= 0
  std::array<bool, kMaxArmCapsules> left_out{};  // pieces (arm_capsules order) left out of the clearance
  // Per sample of the stretch, a lower bound of the arm's clearance (the report's clearance).
  const double* lower = nullptr;
};

// The certificate along the samples q (the stretch's joint angles, in order).
BetweenSamples certify_between_samples(const Robot& robot, const std::vector<Vector6d>& q,
                                       const BetweenSamplesInput& input);

}  // namespace bezga
