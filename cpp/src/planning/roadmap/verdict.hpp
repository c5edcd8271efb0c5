#pragma once
// Private to the roadmap: the facts each verdict is decided from, and their prose. The steps of
// plan_roadmap (steps.hpp) gather the facts; verdict.cpp alone turns them into words, so every
// reason, warning and number format of the roadmap is in one place.
//
// Ends are 0 = A (the start) and 1 = B (the goal); links 0..5 = link 1..6, -1 = the tool point;
// boxes index the scenario's obstacles; branches and arm configurations are numbered as in ik.hpp.
#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "bezga/collision/cell.hpp"
#include "bezga/collision/obstacles.hpp"
#include "bezga/kinematics/ik.hpp"
#include "bezga/planning/roadmap.hpp"
#include "planning/roadmap/query.hpp"

namespace bezga::roadmap {

// What the reasons name obstacles from: the boxes ("box 0 (x, y, z)-(x, y, z)"), then the cell's
// shapes (obstacle index boxes.size() + i is shape i, named by shape_label as the status names it:
// "mesh 0 ('torus.stl')", "sphere 1", "point cloud 2").
// Built implicitly from a query or a scenario, at the call that words a reason.
struct ObstacleNames {
  ObstacleNames(const Query& q) : boxes(q.boxes()), cell(q.cell()) {}
  ObstacleNames(const Scenario& s) : boxes(s.obstacles), cell(s.cell && !s.cell->empty() ? s.cell.get() : nullptr) {}
  const std::vector<Box>& boxes;
  const Cell* cell;  // nullptr: no shape beyond the boxes
};

// A verdict: its code and the reason in words.
struct Verdict {
  VerdictCode code = VerdictCode::unresolved;
  std::string reason;
};

// A joint outside its limits on one branch.
struct LimitBreach {
  int branch = -1;
  int joint = -1;
  double angle = 0, lower = 0, upper = 0;  // rad: its angle there and its limits
};

// Why an end pose has no usable branch: out of reach, outside the limits or in collision.
struct EndFacts {
  VerdictCode code = VerdictCode::start_out_of_reach;  // start- or goal-: out-of-reach, outside-limits, in-collision
  int end = 0;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  double reach_excess = 0;            // out of reach: how far the wrist centre is beyond the reach, m
  std::vector<LimitBreach> breaches;  // outside the limits: each reachable branch's first joint outside
  int branch = -1;                    // in collision: the least colliding valid branch
  Clearance contact;                  //   its contact
  int deepest_link = -1;              //   the tool inside a box: the moving link deepest in it, -1 if none is
  double deepest = 0;                 //   that link's clearance (< 0)
};

// Why an arm configuration has no usable branch at one end.
struct EndExclusion {
  enum class Why { out_of_reach, outside_limits, in_collision };
  Why why = Why::out_of_reach;
  int end = 0;
  std::optional<LimitBreach> breach;  // outside the limits: the first joint found outside
  Clearance contact;                  // in collision: the least colliding branch's contact
};

// An arm configuration not valid and clear at both ends, and why at each end that rules it out.
struct ExcludedConfiguration {
  int configuration = -1;
  std::vector<EndExclusion> ends;
};

// A shared configuration on which no continuous motion from A reaches B, obstacles ignored.
struct Separation {
  int configuration = -1;
  int joint = -1;             // the joint whose excluded band lies between A and B, -1: no single joint to blame
  double at_a = 0, at_b = 0;  // rad: its angles at A and B
  double reached_lo = 0, reached_hi = 0;  // rad: the range it takes in A's piece of the graph
  double lower = 0, upper = 0;            // rad: its limits
};

// Whether the roadmap measures the robot's links as the capsules fitted to their meshes (the
// links with meshes: the final check of a plan measures the meshes, which the capsules contain).
inline bool measures_fitted_capsules(const Robot& robot) {
  for (const auto& link : robot.fitted_capsules())
    if (!link.empty()) return true;
  return false;
}

// Why no path exists where every shared configuration was searched in vain.
struct Unsolvable {
  double resolution = 0;
  bool fitted = false;  // the links are their fitted capsules (measures_fitted_capsules): the reason says so
  std::vector<Separation> separated;  // the shared configurations separated without obstacles
  std::vector<int> blocking;          // the boxes that closed a corridor, in index order
  std::vector<ExcludedConfiguration> excluded;
};

// A path found and checked.
struct Corridor {
  int branch = -1;
  std::vector<int> left_out_links;  // the pinned links a joint moves (left out of the clearance)
  bool clear = false;               // clearance >= delta
  double delta = 0, clearance = 0;  // m
  Clearance left_out;               // the left-out links at their closest along the path
  bool fitted = false;              // the links are their fitted capsules (measures_fitted_capsules)
  // Where the path passes the wrist singularity on a straight line through it (crossing.cpp).
  std::optional<Eigen::Vector3d> crossing;
};

// Why the last path the search found failed the executable check.
enum class Refusal { joint_step, near_box, no_valid_branch };

// Corridors join A and B in the graph, but no path found passed the check.
struct Unresolved {
  double resolution = 0;
  int refused = 0;                               // paths the check refused
  int configuration = -1;                        // the last one's
  Eigen::Vector3d at = Eigen::Vector3d::Zero();  // where it broke
  Refusal cause = Refusal::no_valid_branch;
};

// Where a statically pinned piece is fixed: the whole piece, or its end on the base axis.
enum class PinPlace { whole_piece, base_axis_end };

// Why one piece is pinned: the obstacle it is nearest (boxes, then shapes), its clearance there
// and where it is fixed.
struct Pin {
  int box = -1;
  double clearance = 0;
  PinPlace where = PinPlace::whole_piece;
};

// The reasons.
std::string describe(const EndFacts& facts, const ObstacleNames& obstacles);
std::string describe_end_contacts(const std::vector<EndContact>& contacts, const Scenario& scenario);
std::string describe_no_shared_branch(const std::array<bool, kBranches>& usable_a,
                                      const std::array<bool, kBranches>& usable_b,
                                      const std::vector<ExcludedConfiguration>& excluded,
                                      const ObstacleNames& obstacles);
std::string describe(VerdictCode code, const Unsolvable& facts, const ObstacleNames& obstacles);
std::string describe(const Corridor& facts, const ObstacleNames& obstacles);
std::string describe(const Unresolved& facts, const ObstacleNames& obstacles);
// The warning for a link left out of the clearance, from its tightest pinned piece.
std::string pin_warning(int link, const Pin& pin, double delta, const ObstacleNames& obstacles);

}  // namespace bezga::roadmap
