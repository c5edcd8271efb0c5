#pragma once
// Private to the roadmap: one query's graph over the grid (roadmap.hpp, "The graph"), its two
// end nodes, the lazy obstacle pass, the A* search and the executable check of a path found.
//
// Node ids: grid point p (RoadmapGrid's point ids) on branch b is p * 8 + b; the end nodes follow
// the grid's, end e (0 = A, 1 = B) on branch b is id_count() * 8 + 8 e + b. The search's state of
// a node lives in pages, one per grid block the query reaches, so that a query's memory grows with
// what it explores, not with the grid.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <unordered_set>
#include <utility>
#include <vector>

#include "bezga/analysis/executable.hpp"
#include "bezga/collision/capsules.hpp"
#include "bezga/collision/obstacles.hpp"
#include "bezga/kinematics/ik.hpp"
#include "bezga/planning/roadmap.hpp"
#include "bezga/planning/scenario.hpp"

namespace bezga::roadmap {

// The smallest clearance of a configuration and what it is between.
struct Clearance {
  double value = std::numeric_limits<double>::infinity();
  int link = -1;  // 0..5, -1 = the tool point
  int box = -1;   // index into the scenario's boxes, -1 without boxes
};

// Obstacle tiers of the search: clearance >= delta, > 0, or the obstacles ignored.
enum class Tier { safe_distance, touch_free, no_obstacles };

// A path the search found (empty nodes: B not reached).
struct Found {
  std::vector<std::size_t> nodes;  // A ... B
  double cost = 0;
  long long expanded = 0;
  std::vector<std::size_t> closed;   // every node expanded (the piece of A when B was not reached)
  std::vector<std::size_t> refused;  // nodes kinematically reachable but closed by an obstacle (exactly)
  // Nodes the tier's obstacle test closed, A's end nodes included (counted with keep_closed or
  // not). 0: the test closed nothing, so the same search at a lower tier, or with the obstacles
  // ignored, runs exactly as this one did.
  long long closed_by_obstacles = 0;
};

// What the executable check says of a path found.
struct Check {
  int broken_edge = -1;     // the polyline edge where it breaks, -1 when it passes
  bool step_break = false;  // a joint step over the limit broke it
  // The tool and the pieces not pinned, at their closest over the samples (up to the break when it
  // breaks). In a cell, exact (FCL) at every sample the field's bound puts below the safe distance;
  // above it, that bound (a lower bound: the final check of a plan measures it exactly).
  double clearance = std::numeric_limits<double>::infinity();
  Clearance left_out;  // the pinned pieces a joint moves, at their closest along the path (the bound in a cell)
  double length = 0;   // of the polyline, m
};

// Edges the repairs removed, as edge_key(a, b).
using Banned = std::unordered_set<std::uint64_t>;
inline std::uint64_t edge_key(std::size_t a, std::size_t b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) ^ static_cast<std::uint64_t>(b);
}

class Query {
 public:
  // pinned: the pieces left out of the clearance (pinned_pieces). joint6_free: the rotation about
  // the tool axis is free over a full turn and moves joint 6 alone (plan_free_rotation), so joint 6
  // is held at its angle at A instead of following the grid: the edges and the check ignore it.
  Query(const RoadmapGrid& grid, const Robot& robot, const Scenario& scenario,
        const std::array<bool, 2 * kJoints>& pinned, bool joint6_free = false);

  // --- the end nodes ---
  const IkSolution& end_ik(int e) const { return end_ik_[e]; }
  const Eigen::Vector3d& end_point(int e) const { return end_[e]; }
  std::size_t end_node(int e, int b) const { return n_ * 8 + 8 * e + b; }

  // --- nodes ---
  bool is_end(std::size_t id) const { return id >= n_ * 8; }
  int branch(std::size_t id) const { return static_cast<int>(id % 8); }
  Eigen::Vector3d position(std::size_t id) const {
    return is_end(id) ? end_[(id - n_ * 8) / 8] : grid_.position(id / 8);
  }
  bool valid(std::size_t id) const {
    if (is_end(id)) return end_ik_[(id - n_ * 8) / 8].valid[id % 8];
    return grid_.valid(id / 8, static_cast<int>(id % 8));
  }
  const float* angles(std::size_t id) const {
    if (is_end(id)) return end_angles_[(id - n_ * 8) / 8][id % 8].data();
    return grid_.angles(id / 8, static_cast<int>(id % 8));
  }
  // angles(id) where the node is valid, nullptr where not.
  const float* valid_angles(std::size_t id) const {
    if (is_end(id)) return valid(id) ? angles(id) : nullptr;
    return grid_.valid_angles(id / 8, static_cast<int>(id % 8));
  }
  Vector6d angles_d(std::size_t id) const;

  // --- clearance ---
  // The clearance of a configuration at a tool point: the tool point and the pieces not pinned.
  Clearance clearance_of(const Vector6d& q, const Eigen::Vector3d& tool) const;
  // The same with the cell's shapes measured exactly (FCL) rather than bounded by its field: what
  // the ends (A and B, few configurations) use, so that "in collision" at an end is claimed only
  // where the capsules really touch a shape, never within the field bound's slack.
  Clearance exact_clearance_of(const Vector6d& q, const Eigen::Vector3d& tool) const;
  // The same over the pieces left out because they are pinned, though a joint moves them.
  Clearance left_out_clearance(const Vector6d& q) const;
  // The links left out of clearance_of that a joint moves (each once, in order).
  std::vector<int> left_out_links() const;
  // Lazily: a node's clearance (float; +inf without boxes), and the box nearest it (-1: none). A
  // grid node's is first the cell's field bound (clearance_of), the ends' exact; measure_exactly
  // replaces a bound by the exact value.
  float clearance(std::size_t id);
  // Whether a node's clearance (measured) rests on the cell's field bound: a shape is its nearest
  // obstacle and it was not measured exactly yet. A box's clearance is exact, and no lower than a
  // shape's bound where the box is the nearer.
  bool bounded(std::size_t id) const;
  // The node's clearance measured exactly (exact_clearance_of) from now on; its value.
  float measure_exactly(std::size_t id);
  int blocker(std::size_t id) const;
  bool open(std::size_t id, Tier tier);

  // A* over arm configuration k (branches 2k, 2k + 1) at this tier, edges allowed `rate` rad per
  // metre and not banned. keep_closed: return every expanded and every refused node too. No node
  // stays refused on the cell's field bound: when the heap runs empty, the nodes it refused are
  // measured exactly, those that then pass the tier are admitted (from their best parent) and the
  // search goes on, until no refused node is left to measure. A search that reaches B under the
  // bound alone runs as it always did.
  Found search(int k, Tier tier, double rate, const Banned& banned, bool keep_closed);
  // A search f of configuration k (keep_closed, nothing banned, this rate) that did not reach B,
  // carried on with the obstacles ignored: what its obstacle test closed is opened, and every node
  // then reached joins f.closed and f.expanded. Where B is not among them, f is what the search
  // with the obstacles ignored gives (its nodes in another order); true where B is (f then unfinished).
  bool reaches_b_without_obstacles(Found& f, int k, double rate);
  // The executable check of a node path (roadmap.hpp, "The search"); with joint 6 free, the walk
  // of check_joint6_free instead of walk_branch.
  Check check(const std::vector<std::size_t>& nodes, Tier tier);
  // The same check of any polyline (k x 3, A ... B) walked from branch b (joint 6 held at joint6
  // when it is free); walked: the angles at the resampled points (points x 6) when it passes.
  Check check_polyline(const Points& polyline, int b, double joint6, Tier tier, JointPath* walked = nullptr);
  bool joint6_free() const { return joint6_free_; }
  const Robot& robot() const { return robot_; }
  const Eigen::Matrix3d& rotation() const { return grid_.rotation(); }
  double resolution() const { return grid_.resolution(); }

  const std::vector<Box>& boxes() const { return boxes_; }
  // Boxes, then the cell's shapes (obstacle index boxes().size() + i: shape i); nullptr: none.
  const Cell* cell() const { return cell_; }
  bool no_obstacles() const { return boxes_.empty() && !cell_; }
  std::size_t obstacle_count() const { return boxes_.size() + (cell_ ? cell_->shapes().size() : 0); }
  double delta() const { return delta_; }
  const std::array<bool, kJoints>& full_turns() const { return full_turn_; }

 private:
  void set_end(int e, const Eigen::Vector3d& p);
  // Every node the last search or flood fill touched back to unsearched.
  void reset_touched();
  Clearance pieces_clearance(const Vector6d& q, const Eigen::Vector3d* tool, const std::array<bool, 2 * kJoints>& skip,
                             bool exact_cell = false) const;
  // The joint distance of an edge from angles qa to qb (the compared joints, a full turn's the
  // shorter way), or -1 when a joint steps more than `limit` rad.
  double joint_step(const float* qa, const float* qb, double limit) const;
  // The joints the edges compare: all six, or joints 1-5 when joint 6 is free.
  int compared_joints() const { return joint6_free_ ? kJoints - 1 : kJoints; }
  // The walk of a resampled path (n x 3) on branch b with joint 6 held at `joint6` (check.cpp):
  // every sample valid on b or its wrist partner, joints 1-5 stepping at most max_step (joint 4
  // kept at the last sample's angle where the wrist is singular and so free), into angles (n x 6).
  // Returns the first sample where it breaks, -1 when it passes.
  int walk_joint6_free(const Points& path, int b, double joint6, double max_step, JointPath& angles);
  // The clearance of the walked samples at this tier, into out (check.cpp).
  void check_clearance(const Points& path, const std::vector<int>& edge, const JointPath& angles, Tier tier,
                       Check& out) const;
  // The neighbouring points of a node's point: grid point ids, or n_ + e for end e. An end
  // node's neighbours are the grid points of the 4 x 4 x 4 block around it.
  template <class F>
  void neighbour_points(std::size_t id, F&& f) const;

  const RoadmapGrid& grid_;
  const Robot& robot_;
  std::vector<Box> boxes_;
  const Cell* cell_;  // the scenario's, which outlives the query
  double delta_;
  ArmCapsuleModel model_;
  std::array<bool, 2 * kJoints> static_;  // pinned: left out of clearance_of (roadmap.hpp pinned_pieces)
  std::array<bool, 2 * kJoints> fixed_;   // the pieces no joint moves (static_pieces)
  std::array<bool, kJoints> full_turn_{};
  int points_;
  bool joint6_free_;
  std::size_t n_;
  Eigen::Vector3d end_[2];
  IkSolution end_ik_[2];
  std::array<std::array<float, kJoints>, 8> end_angles_[2];
  std::vector<std::size_t> block_[2];
  std::array<int, 3> block_lo_[2];  // the lattice indices where that block starts
  // A node's search state: A*'s cost and parent, whether it is closed, and its lazy clearance.
  struct NodeState {
    float g = std::numeric_limits<float>::infinity();
    float clear = std::numeric_limits<float>::quiet_NaN();
    std::int64_t parent = -1;
    std::int16_t blocker = -1;
    std::uint8_t closed = 0;
    std::uint8_t exact = 0;  // clear is the exact value, not the cell's field bound
  };
  static constexpr std::size_t kPageNodes = RoadmapGrid::kBlockPoints * 8;
  // The state of a node (its page made on first use).
  NodeState& state(std::size_t id);
  // The eight states of grid point p's nodes (its page made on first use).
  NodeState* point_states(std::size_t p);
  const NodeState* find_state(std::size_t id) const;
  std::size_t page_slot(std::size_t id) const {
    return static_cast<std::size_t>(grid_.offset_in_block(grid_.i_of(id / 8), grid_.j_of(id / 8), grid_.k_of(id / 8))) *
               8 +
           id % 8;
  }
  std::vector<std::int32_t> page_of_block_;  // -1: none yet
  std::vector<std::unique_ptr<NodeState[]>> pages_;
  std::array<NodeState, 16> end_state_;
  std::vector<std::size_t> touched_;
  PathIk ik_;
};

// The walk of a resampled path on branch b (its IK in `ik`, n samples) with joint 6 held at
// `joint6`: the first sample where it breaks the step `max_step`, -1 when it passes; `angles` gets
// the walked joints. Query::walk_joint6_free solves the IK at the grid's rotation first; the
// orientation layers (orientation_layers.cpp) at each sample's own rotation.
int walk_joint6_held(const Robot& robot, const PathIk& ik, int n, int b, double joint6, double max_step,
                     JointPath& angles);

}  // namespace bezga::roadmap
