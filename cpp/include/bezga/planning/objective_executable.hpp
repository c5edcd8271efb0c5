#pragma once
// The `executable` objective: lexicographic on one double, so that the unchanged GA maximises
// it. With coverage, executable, joint length and clearance as in executable.hpp (clearance = the
// smaller of the links' capsule clearance and the tool point's distance to the boxes along the
// best branch, closed form, capped at delta; the statically pinned pieces of roadmap.hpp
// pinned_pieces (a part no joint moves, such as the base column, near a box) are left out: they
// would otherwise pin every path's clearance and flatten the tier; they are said as warnings):
//   f = coverage                              in [0, 1) when no branch covers the path;
//   f = 1 + min(k, w / w_min)                 in [1, 2) when one does but c < delta or w < w_min,
//           with k = (c + P) / (delta + P) (1 when c >= delta; the second term only when w < w_min);
//   f = 2 + 1 / (1 + joint_length)            in (2, 3] when c >= delta and w >= w_min,
// with c = min(clearance, delta), P = the largest link radius, w the wrist margin |sin theta5|
// (the smallest along the walk) and w_min = scenario.min_wrist_margin: the top tier is the
// status's clearance and margin rules (status.hpp), the precision check between samples aside. c >= -P always (a
// segment's distance is >= 0), so penetrating paths rank below grazing ones and never below the non-executable ones;
// with all radii 0 the middle line is 1 + c / delta. For delta = 0 the test is c >= 0, and a colliding path scores 1 +
// (c + P) / P (1 when P = 0).
//
// Per evaluation: path sampling, one solve_ik per point (all branches, no reference), the
// branch walks of executable.hpp with early give-up against the best stretch so far, then (only
// for executable paths with boxes) one FK and the capped capsule clearance per point. All
// scratch is in the per-thread workspace; the same genes give the same bits on every thread.
#include <memory>

#include "bezga/analysis/executable.hpp"
#include "bezga/collision/capsules.hpp"
#include "bezga/planning/objective.hpp"

namespace bezga {

class ExecutableObjective final : public Objective {
 public:
  // max_joint_step <= 0: default_max_joint_step(scenario.points). fraction_curve: Objective's.
  ExecutableObjective(Robot robot, Scenario scenario, int order, double max_joint_step = 0,
                      bool fraction_curve = false);
  ObjectiveKind kind() const override { return ObjectiveKind::executable; }
  std::unique_ptr<Workspace> make_workspace() const override;
  double evaluate_curve(Workspace& ws) const override;
  double max_joint_step() const { return max_joint_step_; }

 private:
  double max_joint_step_;
  double largest_radius_;
  ArmCapsuleModel capsules_;
  std::array<bool, kMaxArmCapsules> static_;  // pieces left out of the clearance
};

// ObjectiveKind::paper -> PaperObjective, ObjectiveKind::executable -> ExecutableObjective (with the
// fraction curve when fraction_curve is true; the paper objective never has it).
std::unique_ptr<Objective> make_objective(ObjectiveKind kind, Robot robot, Scenario scenario, int order,
                                          bool fraction_curve = false);

}  // namespace bezga
