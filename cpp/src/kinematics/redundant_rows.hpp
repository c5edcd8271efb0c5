#pragma once
// Private: the last steps of RedundantArm's IK (redundant_arm.hpp), shared by its pose-by-pose
// solve (redundant_arm.cpp) and the batch on the SIMD kernels (simd/redundant_batch.cpp), so that
// both decide validity, the 2 pi equivalents and the order nearest a reference by the same code.
#include <array>

#include "bezga/kinematics/redundant_arm.hpp"

namespace bezga {

// RedundantArm::within_limits: every joint within its limits (widened by kLimitTolerance), or its
// lift by whole turns to the lower edge is.
bool within_limits7(const JointLimits7& limits, const Vector7d& q);

// Robot's in_limit_equivalent for seven joints (ik.cpp): an angle outside its limits moved by
// 2 pi k into them when such an equivalent exists.
Vector7d in_limit_equivalent7(const JointLimits7& limits, const Vector7d& q);

// out.q and out.valid of every reachable branch b (out.reachable) from its user angles user[b],
// each wrapped into (-pi, pi]: with a reference, each joint the 2 pi alternative within limits
// nearest it; without, the in-limit equivalent. valid: within the limits.
void finish_branches(const RedundantArm& arm, const std::array<Vector7d, kBranches>& user, const Vector7d* reference,
                     RedundantIkSolution& out);

// The rows nearest the reference first (Euclidean joint distance), unreachable rows last, ties by
// row (a stable sort); branch[] follows its row.
RedundantIkSolution nearest_first(const RedundantIkSolution& out, const Vector7d& reference);

}  // namespace bezga
