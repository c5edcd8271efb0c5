#pragma once
// The task "tool on any path from A to B with its axis on the nominal direction, the rotation about
// the axis free", posed for OMPL's constrained planning in the six joints of a bezga Robot:
//  * ToolAxisConstraint: two equations, the tool's z axis' components across the nominal axis
//    (z . e1 = z . e2 = 0), so the manifold has dimension 6 - 2 = 4. The reversed axis satisfies the
//    same equations; ToolAxisValidity refuses it.
//  * ManifoldSampler: draws on the manifold with bezga's IK: a tool point uniform in the query's
//    workspace box, a rotation about the axis uniform in [-pi, pi), one of the branches valid there;
//    each joint the 2*pi alternative within the limits nearest the same joint of one of the ends'
//    configurations (picked at random), or, one draw in kAnyAlternativeOneIn, any alternative within
//    the limits (so that every copy of the manifold an arm with limits beyond +-pi has can be drawn).
//    OMPL's projected sampler wraps it (it then projects a state that already satisfies the
//    constraint: no change).
//  * ToolAxisValidity: the state rules of bezga's status (planning/status.hpp) at one configuration:
//    within the joint limits, the moving link capsules (collision/capsules.hpp; the statically pinned
//    pieces left out, as the status does: roadmap.hpp pinned_pieces) and the tool point at least the
//    scenario's safe distance from every box, the wrist margin |sin theta5| at least the scenario's;
//    the tool axis the nominal way (not reversed); and, once an arm configuration is set, the state
//    on it (one of its two wrist branches, ik.hpp): a motion that crosses a shoulder or elbow
//    singularity into another configuration (which the status' one-branch rule refuses) then
//    meets an invalid state.
// Benchmark code only: built against Debian's libompl-dev by bench/peers/CMakeLists.txt.
#include <Eigen/Core>
#include <array>
#include <memory>
#include <vector>

#include <ompl/base/Constraint.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/util/RandomNumbers.h>

#include "bezga/collision/capsules.hpp"
#include "bezga/collision/obstacles.hpp"
#include "bezga/kinematics/robot.hpp"
#include "bezga/planning/scenario.hpp"

namespace bezga_peer {

// The tool orientation at a path point: nominal * Rz(psi), the same axis turned by psi about it.
Eigen::Matrix3d turned_about_axis(const Eigen::Matrix3d& nominal, double psi);

class ToolAxisConstraint : public ompl::base::Constraint {
 public:
  ToolAxisConstraint(const bezga::Robot& robot, const Eigen::Matrix3d& nominal);
  void function(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::VectorXd> out) const override;
  // Joint i turns about canonical frame i-1's z axis (times its sign): the tool axis moves by w x z.
  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::MatrixXd> out) const override;

 private:
  const bezga::Robot& robot_;
  Eigen::Vector3d across1_, across2_;
};

// The box the sampler draws tool points in: A and B's bounding box grown by `margin` (m) each way.
struct WorkspaceBox {
  Eigen::Vector3d min, max;
};
WorkspaceBox workspace_box(const Eigen::Vector3d& start, const Eigen::Vector3d& goal, double margin);

// What the sampler did, for the report.
struct SamplerCounts {
  long draws = 0;      // sampleUniform calls
  long ik_tries = 0;   // poses solved
  long fallbacks = 0;  // draws with no valid branch within kManifoldTries poses (an ambient sample instead)
};

class ManifoldSampler : public ompl::base::StateSampler {
 public:
  static constexpr int kManifoldTries = 100;
  static constexpr int kAnyAlternativeOneIn = 10;
  // ends: the start and goal configurations (not empty).
  // configuration: the arm configuration (0..3) whose two branches are drawn.
  ManifoldSampler(const ompl::base::StateSpace* ambient, const bezga::Robot& robot, const Eigen::Matrix3d& nominal,
                  const WorkspaceBox& box, int configuration, std::vector<bezga::Vector6d> ends, SamplerCounts& counts);
  void sampleUniform(ompl::base::State* state) override;
  // Near a state: the ambient space's own (a joint vector within `distance`), which OMPL then
  // projects onto the manifold.
  void sampleUniformNear(ompl::base::State* state, const ompl::base::State* near, double distance) override;
  void sampleGaussian(ompl::base::State* state, const ompl::base::State* mean, double std_dev) override;

 private:
  bool draw_on_manifold(double* q);
  const bezga::Robot& robot_;
  Eigen::Matrix3d nominal_;
  WorkspaceBox box_;
  int configuration_;
  std::vector<bezga::Vector6d> ends_;
  SamplerCounts& counts_;
  ompl::base::StateSamplerPtr ambient_;
};

class ToolAxisValidity {
 public:
  // scenario: its obstacles (boxes), safe_distance and min_wrist_margin; its rpy is the nominal.
  ToolAxisValidity(const bezga::Robot& robot, const bezga::Scenario& scenario);
  bool valid(const bezga::Vector6d& q) const;
  // The arm configuration valid() asks for: 0..3, or -1 for any.
  void require_configuration(int configuration) { configuration_ = configuration; }
  // The arm configuration (0..3) of q: the branch whose IK solution at q's own tool pose equals q
  // (mod 2 pi, within 1e-6 rad), over 2; -1 when none does (a singular pose).
  int configuration_of(const bezga::Vector6d& q) const;
  // The smaller of the moving links' and the tool point's clearance (m), +inf without boxes.
  double clearance(const bezga::Vector6d& q) const;
  // |sin theta5| (the canonical joint 5).
  double wrist_margin(const bezga::Vector6d& q) const;
  long checks() const { return checks_; }

 private:
  const bezga::Robot& robot_;
  Eigen::Vector3d axis_;
  std::vector<bezga::Box> boxes_;
  double safe_distance_, min_wrist_margin_;
  int configuration_ = -1;
  bezga::ArmCapsuleModel capsules_;
  std::array<bool, bezga::kMaxArmCapsules> pinned_{};
  mutable long checks_ = 0;
};

// The IK configurations of the tool at `point` with its axis on the nominal one, at `rotations`
// rotations about it over a full turn, on the two branches of arm configuration `configuration`,
// valid there and clear (ToolAxisValidity).
std::vector<bezga::Vector6d> end_configurations(const bezga::Robot& robot, const Eigen::Matrix3d& nominal,
                                                const Eigen::Vector3d& point, int rotations, int configuration,
                                                const ToolAxisValidity& validity);

}  // namespace bezga_peer
