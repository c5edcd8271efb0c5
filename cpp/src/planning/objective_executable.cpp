// The executable objective (objective_executable.hpp).
#include "bezga/planning/objective_executable.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "bezga/collision/capsules.hpp"
#include "bezga/core/error.hpp"
#include "bezga/planning/roadmap.hpp"

namespace bezga {
namespace {

struct ExecutableWorkspace final : Workspace {
  explicit ExecutableWorkspace(const Objective& objective)
      : Workspace(objective),
        ik(objective.points()),
        angles{JointPath(objective.points(), kJoints), JointPath(objective.points(), kJoints)} {}
  PathIk ik;
  JointPath angles[2];  // the best branch's walk and the one being walked
};

}  // namespace

ExecutableObjective::ExecutableObjective(Robot robot, Scenario scenario, int order, double max_joint_step,
                                         bool fraction_curve)
    : Objective(std::move(robot), std::move(scenario), order, fraction_curve),
      max_joint_step_(max_joint_step > 0 ? max_joint_step : default_max_joint_step(points())),
      largest_radius_(*std::max_element(this->robot().link_radii().begin(), this->robot().link_radii().end())),
      capsules_(this->robot()),
      static_(pinned_pieces(this->robot(), this->scenario()).piece) {}

std::unique_ptr<Workspace> ExecutableObjective::make_workspace() const {
  return std::make_unique<ExecutableWorkspace>(*this);
}

double ExecutableObjective::evaluate_curve(Workspace& base) const {
  auto& ws = static_cast<ExecutableWorkspace&>(base);
  const int n = points();
  sample_path(ws);
  const OrientationPath& along = orientation(ws);
  solve_path_ik_batch(robot(), ws.path.data(), n, along, ws.ik, rotations(ws));
  BranchStretch best;
  int kept = 0;  // angles[kept] holds the best branch's walk
  for (int b = 0; b < kBranches; ++b) {
    const BranchStretch s = walk_branch(robot(), ws.path.data(), n, along, ws.ik, b, max_joint_step_,
                                        ws.angles[1 - kept].data(), best.size(), true);
    if (better_stretch(s, best)) best = s, kept = 1 - kept;
  }
  if (best.size() < n) return static_cast<double>(best.size()) / n;

  const double delta = scenario().safe_distance;
  double c = delta;  // min(clearance, delta), each point's search capped by the minimum so far
  if (!obstacles().empty() && !cell())
    for (int i = 0; i < n && c > -largest_radius_; ++i) {  // no clearance is below -P: stop there
      const double* tool = ws.path.data() + 3 * static_cast<std::size_t>(i);
      for (const Box& box : obstacles().boxes()) c = std::min(c, std::sqrt(squared_point_box_distance(box, tool)));
      c = std::min(
          c, arm_clearance_capped(capsules_.at(ws.angles[kept].row(i).transpose()), obstacles().boxes(), c, static_));
    }
  else if (cell())  // the boxes' closed forms, then the cell's conservative bound
    for (int i = 0; i < n && c > -largest_radius_; ++i) {
      const double* tool = ws.path.data() + 3 * static_cast<std::size_t>(i);
      for (const Box& box : obstacles().boxes()) c = std::min(c, std::sqrt(squared_point_box_distance(box, tool)));
      c = std::min(c, cell()->point_bound(tool));
      const ArmCapsules caps = capsules_.at(ws.angles[kept].row(i).transpose());
      c = std::min(c, arm_clearance_capped(caps, obstacles().boxes(), c, static_));
      c = std::min(c, cell()->arm_clearance_capped(caps, c, &static_));
    }
  const double min_margin = scenario().min_wrist_margin;
  double margin = 1;  // |sin theta5|, the smallest along the walk
  if (min_margin > 0)
    for (int i = 0; i < n; ++i) margin = std::min(margin, std::abs(std::sin(ws.angles[kept](i, 4))));
  if (c >= delta && margin >= min_margin) return 2.0 + 1.0 / (1.0 + best.joint_length);
  const double span = delta + largest_radius_;
  const double clear = c >= delta ? 1.0 : span > 0 ? (c + largest_radius_) / span : 0.0;
  return 1.0 + (margin >= min_margin ? clear : std::min(clear, margin / min_margin));
}

std::unique_ptr<Objective> make_objective(ObjectiveKind kind, Robot robot, Scenario scenario, int order,
                                          bool fraction_curve) {
  if (kind == ObjectiveKind::executable)
    return std::make_unique<ExecutableObjective>(std::move(robot), std::move(scenario), order, 0, fraction_curve);
  return std::make_unique<PaperObjective>(std::move(robot), std::move(scenario), order);
}

}  // namespace bezga
