// The last steps of RedundantArm's IK (redundant_rows.hpp).
#include "kinematics/redundant_rows.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "bezga/core/math.hpp"

namespace bezga {
namespace {

// An angle in [-pi, pi] outside [lo, hi] has no 2 pi equivalent inside when both edges lie within
// (-pi, pi) by more than rounding: every equivalent is beyond pi or below -pi. Then the tests below
// need not count turns (a division each: most of their time, as a branch's angles often miss a limit).
constexpr double kTurnMargin = 1e-9;
bool no_equivalent_inside(double q, double lo, double hi) {
  return std::abs(q) <= kPi && lo > -kPi + kTurnMargin && hi < kPi - kTurnMargin;
}

}  // namespace

bool within_limits7(const JointLimits7& limits, const Vector7d& q) {
  for (int j = 0; j < kRedundantJoints; ++j) {
    const double lo = limits.lower[j] - kLimitTolerance, hi = limits.upper[j] + kLimitTolerance;
    if (q[j] >= lo && q[j] <= hi) continue;
    if (no_equivalent_inside(q[j], lo, hi)) return false;
    const double lifted = q[j] + kTwoPi * std::ceil((lo - q[j]) / kTwoPi);
    if (!(lifted <= hi)) return false;
  }
  return true;
}

Vector7d in_limit_equivalent7(const JointLimits7& limits, const Vector7d& q) {
  Vector7d out = q;
  for (int j = 0; j < kRedundantJoints; ++j) {
    const double lo = limits.lower[j] - kLimitTolerance, hi = limits.upper[j] + kLimitTolerance;
    if (!(q[j] < lo || q[j] > hi) || no_equivalent_inside(q[j], lo, hi)) continue;
    const double turns = q[j] < lo ? std::ceil((lo - q[j]) / kTwoPi) : std::floor((hi - q[j]) / kTwoPi);
    const double moved = q[j] + kTwoPi * turns;
    if (moved >= lo && moved <= hi) out[j] = moved;
  }
  return out;
}

void finish_branches(const RedundantArm& arm, const std::array<Vector7d, kBranches>& user, const Vector7d* reference,
                     RedundantIkSolution& out) {
  for (int b = 0; b < kBranches; ++b) {
    if (!out.reachable[b]) continue;
    Vector7d q = reference ? arm.nearest_alternative(user[b], *reference) : user[b];
    out.valid[b] = within_limits7(arm.limits(), q);
    if (!reference) q = in_limit_equivalent7(arm.limits(), q);
    out.q[b] = q;
  }
}

RedundantIkSolution nearest_first(const RedundantIkSolution& out, const Vector7d& reference) {
  std::array<double, kBranches> distance;
  for (int b = 0; b < kBranches; ++b)
    distance[b] = out.reachable[b] ? (out.q[b] - reference).norm() : std::numeric_limits<double>::infinity();
  std::array<int, kBranches> order;
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int x, int y) { return distance[x] < distance[y]; });
  RedundantIkSolution sorted = out;
  for (int k = 0; k < kBranches; ++k) {
    const int b = order[k];
    sorted.q[k] = out.q[b];
    sorted.reachable[k] = out.reachable[b];
    sorted.valid[k] = out.valid[b];
    sorted.singular[k] = out.singular[b];
    sorted.branch[k] = out.branch[b];
  }
  return sorted;
}

}  // namespace bezga
