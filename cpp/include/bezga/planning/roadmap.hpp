#pragma once
// The workspace roadmap: one answer per query at a fixed tool orientation, a path
// the arm can execute or the reason why none exists at resolution h.
//
// The grid (one per robot, rotation and h, cached; RoadmapGrid): tool positions
// origin + h (i, j, k) over the box that holds every reachable wrist centre, shifted by the
// tool offset, laid out in the arm's own frame 0 (base * mount) and carried into the world with
// it: an arm mounted anywhere (with_base, a URDF's world link) gets the grid of the same arm at
// the origin, and so the same verdict and path for the same query in its base frame. At every grid
// point the SIMD batch kernel (branch_angles, ik.hpp) gives the eight branches' validity and joint
// angles (float angles, one byte of validity per point and branch), computed lazily one block of
// 8 x 8 x 8 points at a time when a query first reads it. The default h grows with the arm's
// reach above 0.75 m (default_roadmap_resolution), so that large arms' grids stay small.
//
// The graph, per arm configuration k (branches 2k and 2k + 1, so a path may cross the wrist
// as executable.hpp allows): node (p, b) where branch b is valid at p; an edge joins (p, b)
// and (p', b') for p' among p's 26 neighbours and b' in {b, b ^ 1} when every joint moves by at
// most rate * |p' - p| (the continuity rule of docs/executable.md on a grid: a +-2 pi wrap,
// a wrist flip or a branch change are jumps of pi or more over a few centimetres, far above the
// rate; joints whose limits span a full turn by at least 1e-3 rad more compare angles modulo 2 pi). A and B are extra
// nodes joined (by the same test, with their exact IK) to the grid points of the 4 x 4 x 4
// block around them.
//
// The obstacle pass, per query and lazily (only for nodes the search reaches): the clearance of
// the moving links' capsules (capsules.hpp, pieces that do not move with any joint left out:
// the base column) and of the tool point against every box. A node is open in the first tier
// when its clearance is >= delta, in the second when it is > 0; the second tier is searched only
// when the first finds no path that passes the check.
//
// The search: A* (cost = Cartesian length + 0.02 m/rad * joint-space length, heuristic = the
// straight distance to B), per arm configuration valid at both ends, first tier then second.
// Every path found is checked the way the executable objective checks a curve: resampled at
// `points` points by arc length, walked on its start branch (walk_branch with the default step
// limit and wrist crossing) and its clearance computed at every sample. An edge where that
// check breaks is removed and the search runs again (RoadmapOptions::max_rounds rounds at most per
// configuration and tier; where the step limit breaks, the rate is lowered to what the path's
// length allows). So a solvable answer is a polyline that passes the executable test by
// construction.
//
// Verdicts (RoadmapResult::code, VerdictCode below; the names are what to_string gives), in
// the order they are decided:
//   start-out-of-reach / goal-out-of-reach   no branch reaches the pose
//   start-outside-limits / goal-outside-limits  reachable, but no branch within the limits
//   start-in-collision / goal-in-collision   every valid branch's arm or tool touches a box
//                                            (the reason names the link and the box)
//   no-shared-branch                         no arm configuration valid at both ends
//   joint-limit-band                         on every shared configuration A and B lie in
//                                            different pieces of the obstacle-free graph and
//                                            a joint's angle at B is outside every angle the
//                                            joint takes in A's piece (the reason names the
//                                            joint, its angles at A and B and the excluded band)
//   no-kinematic-corridor                    separated without obstacles, no single joint to blame
//   obstacles-cut                            connected without obstacles, not with them (names
//                                            the boxes that close the corridors)
//   solvable                                 path found (clear = whole-arm clearance >= delta)
//   unresolved                               the graph joins A and B, but every path found failed
//                                            the check until the repairs closed the corridor:
//                                            nothing proved (path = the last refused one), so the
//                                            planner runs the GA from it, never says infeasible
// (unresolved is decided right after the search: any refused path means a corridor existed, so
// none of the unsolvable verdicts above may be given.) The reason of no-shared-branch,
// joint-limit-band, no-kinematic-corridor and obstacles-cut also names every arm configuration
// not valid and clear at both ends and why ("front-down: in collision at A on every valid branch
// (link 3 penetrates box 0 ...)"), so that it accounts for all four.
// The pieces left out of the clearance (pinned_pieces) are said in `warnings`, one per link; a
// solvable reason claims clearance only for what the check measured (the tool and the links not
// left out) and quotes how close the left-out links come (arm_clearance).
#include <Eigen/Core>
#include <array>
#include <atomic>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "bezga/core/math.hpp"
#include "bezga/geometry/bezier.hpp"
#include "bezga/kinematics/ik.hpp"
#include "bezga/kinematics/robot.hpp"
#include "bezga/planning/scenario.hpp"

namespace bezga {

// The default grid step, chosen by measurement (bench/RESULTS.md, "Workspace roadmap"): the
// step of every arm up to kRoadmapUnscaledReach.
constexpr double kDefaultRoadmapResolution = 0.03;
// Arms up to this reach (RoadmapGrid::reach, m) keep kDefaultRoadmapResolution; the paper arm's
// reach is 0.72 m.
constexpr double kRoadmapUnscaledReach = 0.75;

// The step RoadmapOptions::resolution <= 0 asks for: kDefaultRoadmapResolution up to
// kRoadmapUnscaledReach, and above it that step scaled with the reach (h = 3 cm * reach / 0.75 m),
// so that a larger arm's lattice has no more points than a 0.75 m arm's and its queries cost what
// they cost there (bench/RESULTS.md, "The roadmap grid of large arms"). The verdicts are proved
// at that h, and their reasons name it.
double default_roadmap_resolution(const Robot& robot);

struct RoadmapOptions {
  double resolution = 0;  // h, m; <= 0: default_roadmap_resolution(robot)
  double rate = 20.0;     // rad per metre: the largest joint move per metre an edge may make
  int max_rounds = 40;    // search + check rounds before giving up
  bool use_cache = true;  // reuse the grid of an earlier query with the same robot, rotation and h
  // Where every path the rounds found failed the check, try each one's passage near a wrist
  // singularity as a straight line through the singular curve (docs/roadmap.md, "Through the
  // wrist singularity") before answering unresolved. Off: unresolved as before.
  bool cross_singularity = true;
};

// The obstacle-free grid of one robot at one rotation (see the top of this file), built lazily:
// the lattice is cut into blocks of 8 x 8 x 8 points, and a block's branches and angles are
// computed (one batch through the kernel) the first time a query reads one of its points. A
// point's values are those the whole grid built at once, slab by slab, gives, bit for bit (the
// points the slab build left to the kernel's scalar tail are solved the same way). Thread-safe:
// queries on other threads may fill blocks of the same grid at the same time.
//
// Point ids: i + (j << bx) + (k << (bx + by)) for lattice indices (i, j, k), with 2^bx >= nx and
// 2^by >= ny: ordered as i + nx (j + ny k) is, so the search breaks its ties as over a dense index.
class RoadmapGrid {
 public:
  static constexpr int kBlockBits = 3;  // a block is 2^3 = 8 points along each axis
  static constexpr int kBlockPoints = 1 << (3 * kBlockBits);

  RoadmapGrid(const Robot& robot, const Eigen::Matrix3d& rotation, double resolution);
  ~RoadmapGrid();
  RoadmapGrid(const RoadmapGrid&) = delete;
  RoadmapGrid& operator=(const RoadmapGrid&) = delete;
  // From the cache (made on first use, its blocks filled as queries read them); thread-safe.
  // Keeps the most recently used grids up to a bound on their bytes (1 GiB, counted as their
  // blocks fill), the least recently used evicted first.
  static std::shared_ptr<const RoadmapGrid> get(const Robot& robot, const Eigen::Matrix3d& rotation, double resolution,
                                                bool* was_cached = nullptr);
  // The radius of the arm's reach that sizes the lattice: the farthest the wrist centre gets from
  // joint 1's axis, m.
  static double reach(const Robot& robot);

  const Robot& robot() const { return robot_; }
  const Eigen::Matrix3d& rotation() const { return rotation_; }
  double resolution() const { return h_; }
  int nx() const { return n_[0]; }
  int ny() const { return n_[1]; }
  int nz() const { return n_[2]; }
  std::size_t size() const { return static_cast<std::size_t>(n_[0]) * n_[1] * n_[2]; }  // lattice points
  // Every point id is below this.
  std::size_t id_count() const { return static_cast<std::size_t>(n_[2]) << (bits_[0] + bits_[1]); }
  std::size_t point_id(int i, int j, int k) const {
    return static_cast<std::size_t>(i) | (static_cast<std::size_t>(j) << bits_[0]) |
           (static_cast<std::size_t>(k) << (bits_[0] + bits_[1]));
  }
  int i_of(std::size_t p) const { return static_cast<int>(p & ((std::size_t{1} << bits_[0]) - 1)); }
  int j_of(std::size_t p) const { return static_cast<int>((p >> bits_[0]) & ((std::size_t{1} << bits_[1]) - 1)); }
  int k_of(std::size_t p) const { return static_cast<int>(p >> (bits_[0] + bits_[1])); }
  // The block that holds point p, and p's place in it.
  std::size_t block_of(std::size_t p) const {
    return static_cast<std::size_t>(i_of(p) >> kBlockBits) +
           blocks_[0] * (static_cast<std::size_t>(j_of(p) >> kBlockBits) +
                         blocks_[1] * static_cast<std::size_t>(k_of(p) >> kBlockBits));
  }
  static int offset_in_block(int i, int j, int k) {
    constexpr int m = (1 << kBlockBits) - 1;
    return (i & m) | ((j & m) << kBlockBits) | ((k & m) << (2 * kBlockBits));
  }
  std::size_t block_count() const { return blocks_[0] * blocks_[1] * blocks_[2]; }

  // The lattice is origin + h (i, j, k) in the arm's frame 0 (world_from_lattice = base * mount),
  // so that a mounted arm's grid is the unmounted arm's, carried along with it.
  const Pose& world_from_lattice() const { return world_from_lattice_; }
  const Eigen::Vector3d& origin() const { return origin_; }  // in frame 0
  Eigen::Vector3d lattice_point(std::size_t p) const;        // in frame 0
  Eigen::Vector3d position(std::size_t p) const;             // in the world: where the tool is
  Eigen::Vector3d to_lattice(const Eigen::Vector3d& world) const;
  // Branch b's validity and joint angles at point p (the angles mean something only where valid);
  // fills p's block on first use.
  bool valid(std::size_t p, int b) const { return at(p).valid[in_block(p) * 8 + b] != 0; }
  const float* angles(std::size_t p, int b) const {
    return at(p).angles + (static_cast<std::size_t>(in_block(p)) * 8 + b) * kJoints;
  }
  // angles(p, b) where branch b is valid at p, nullptr where not: both in one look-up.
  const float* valid_angles(std::size_t p, int b) const {
    const Block& block = at(p);
    const int slot = in_block(p) * 8 + b;
    return block.valid[slot] ? block.angles + static_cast<std::size_t>(slot) * kJoints : nullptr;
  }
  // Every block now: the grid built at once (benchmarks, tests).
  void fill_all() const;
  // So far: the time spent filling blocks, s; the blocks filled; the valid nodes in them.
  double build_seconds() const;
  std::size_t blocks_filled() const;
  std::size_t valid_nodes() const;
  // The memory its tables take so far (blocks without a valid node share one empty block).
  std::size_t bytes() const;

  struct Block {
    std::uint8_t valid[kBlockPoints * 8];
    float angles[kBlockPoints * 8 * kJoints];
  };

 private:
  const Block& at(std::size_t p) const {
    const Block* b = table_[block_of(p)].load(std::memory_order_acquire);
    return b ? *b : fill(block_of(p));
  }
  int in_block(std::size_t p) const { return offset_in_block(i_of(p), j_of(p), k_of(p)); }
  const Block& fill(std::size_t block) const;

  Robot robot_;
  Eigen::Matrix3d rotation_;
  double h_;
  int n_[3];
  int bits_[2];
  std::size_t blocks_[3];
  Pose world_from_lattice_ = Pose::Identity();
  Eigen::Vector3d origin_;
  int lanes_ = 0;  // the batch kernel's lanes (0: scalar): which points the slab build left to its tail
  struct Store;    // the filled blocks, their counts and the lock that fills them (grid.cpp)
  std::unique_ptr<std::atomic<const Block*>[]> table_;
  std::unique_ptr<Store> store_;
};

enum class VerdictCode {
  start_out_of_reach,
  goal_out_of_reach,
  start_outside_limits,
  goal_outside_limits,
  start_in_collision,
  goal_in_collision,
  no_shared_branch,
  joint_limit_band,
  no_kinematic_corridor,
  obstacles_cut,
  solvable,
  unresolved,
};

// "start-out-of-reach", ..., "unresolved" (the list at the top of this file): the names the
// bindings and PlanResult::verdict_code carry.
const char* to_string(VerdictCode code) noexcept;
// The inverse of to_string; InvalidArgument naming the value otherwise.
VerdictCode parse_verdict_code(std::string_view name);

struct RoadmapResult {
  bool solvable = false;
  VerdictCode code = VerdictCode::unresolved;  // see the top of this file
  std::string reason;                          // in words
  int branch = -1;                             // the path's branch at A (0..7), -1 when not solvable
  Points path;       // k x 3 polyline from A to B (unresolved: the last refused one; else empty when not solvable)
  JointPath joints;  // k x 6 along it
  // k x 3 beside path when the scenario leaves the orientation free (has_orientation_freedom):
  // (angle, tilt_x, tilt_y) at each vertex, rad, as free_orientation (orientation.hpp) takes them;
  // empty otherwise.
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> freedom;
  // k x 9 beside path when the orientation changes (goal_rpy another rotation than rpy): the tool
  // rotation at each vertex, row-major, R(rpy) at A and R(goal_rpy) at B; empty otherwise.
  Eigen::Matrix<double, Eigen::Dynamic, 9, Eigen::RowMajor> orientations;
  // k beside path when the orientation changes: the slerp fraction of each vertex's layer (0 at A,
  // 1 at B, never falling), what the planner seeds its fraction curve from; empty otherwise.
  Eigen::VectorXd fractions;
  // With orientation freedom: the answer accounts for all of it, every rotation profile the
  // scenario allows (when the turn moves joint 6 alone), rather than only the sampled fixed
  // rotations; only then may an unsolvable verdict be called infeasible. True without freedom.
  bool covers_freedom = true;
  bool clear = false;  // the checked path keeps `clearance` >= delta
  // Its smallest clearance, m (+inf without boxes): the tool and the moving pieces not pinned
  // (pinned_pieces), what `clear` and the check measure.
  double clearance = std::numeric_limits<double>::infinity();
  // The same with the pinned pieces a joint moves counted too: below `clearance` only when a link
  // is left out (the warnings say which), and then what the reason quotes for them.
  double arm_clearance = std::numeric_limits<double>::infinity();
  std::vector<std::string> warnings;  // the pinned links, one warning per link (pinned_pieces)
  double resolution = 0;              // h, m (default_roadmap_resolution unless the options set it)
  bool cached = false;                // the grid came from the cache
  // build_s: the time this query spent filling grid blocks; search_s: the rest of its work.
  double build_s = 0, search_s = 0, total_s = 0;
  std::size_t grid_points = 0;    // the lattice's points (RoadmapGrid::size)
  std::size_t grid_blocks = 0;    // its blocks (RoadmapGrid::block_count)
  std::size_t blocks_filled = 0;  // the blocks this query filled (the others were filled before or never read)
  std::size_t grid_bytes = 0;     // the grid's tables after this query (RoadmapGrid::bytes)
  int rounds = 0;                 // search + check rounds
  long long expanded = 0;         // nodes the searches expanded
};

// The roadmap's answer for this scenario (its start, goal, rotation, boxes, delta, points).
// Throws InvalidArgument for non-finite fields / bad options, naming the field, and for a changing
// orientation (goal_rpy differs) or a tilt with a free rotation that is not a full turn moving
// joint 6 alone (roadmap_searches_tilt).
//
// Orientation layers (docs/roadmap.md, "Orientation layers"): a changing orientation (goal_rpy
// differs from rpy) or a tilt tolerance (tilt_tolerance > 0) is searched over a finite set of tool
// rotations, each with its own cached grid: the slerp from R(rpy) to R(goal_rpy) at fractions k / K
// (K = the angle between them over kRoadmapAngleStep, rounded up), each with the axis upright and,
// with a tilt, tilted by half the tolerance and by all of it in 8 directions. An edge moves within
// a layer or enters a joined one: the next slerp fraction (never the one before), a neighbouring
// tilt (both ways). A is in the first fraction's layers, B in the last's. A solvable answer's
// `orientations` holds the rotation at each vertex (and `freedom` the tilt, with a tilt); the check
// walks the path at the rotation of each sample (its edge's layers interpolated). An unsolvable
// verdict is proved over every profile through those layers, "at the resolution of those
// orientations" (its reason says so), and covers_freedom is true. The planner asks the roadmap
// neither with a changing orientation nor with a tilt (it answers a tilt untilted, as before).
//
// Free rotation about the tool axis (scenario.free_axis_rotation = (lo, hi)), two cases
// (docs/roadmap.md, "The rotation about the tool axis free"):
//  * A full turn that moves joint 6 alone (the tool point on joint 6's axis and the tool's z axis
//    that axis, e.g. tool = identity on the presets; joint 6's limits hold (-pi, pi]):
//    theta1..theta5 do not depend on the angle, so one search on the nominal rotation's grid with
//    joint 6 left out of the edges and of the check, held at its angle at A. A solvable answer's
//    `freedom` is the rotation about the tool axis its joints give at each vertex (continuous, at A
//    in [lo, lo + 2 pi)); a verdict holds for every rotation, fixed or changing along the path
//    ("no path for every rotation about the tool axis in [lo deg, hi deg], fixed or changing ...");
//    unresolved stays unresolved (its graph holds every fixed rotation's).
//  * Otherwise: the answer above at each rotation free_orientation(R(rpy), angle) for the angles
//    roadmap_free_angles gives (every 10 deg in [lo, hi], and lo and hi; nearest 0 first), each on
//    its own cached grid. The first solvable and clear one is the answer (else the first solvable
//    one), `freedom` holding its angle at every vertex (tilt 0): the path keeps that one rotation,
//    and the check walks it there. When none is solvable but one is unresolved, the answer is that
//    (nearest 0), nothing proved. Otherwise every sampled rotation has an unsolvable verdict, and
//    the answer is the verdict most of them give, its reason saying "no path for every rotation
//    about the tool axis in [lo deg, hi deg] (N rotations, every 10 deg)", the count of each
//    verdict, and the words at the rotation nearest 0 that gave it. A rotation that changes along
//    the path is not searched here (no edge joins two rotations): the verdict is proved for each
//    sampled fixed rotation. A query solvable at a sampled fixed rotation is never called infeasible.
RoadmapResult plan_roadmap(const Robot& robot, const Scenario& scenario, const RoadmapOptions& options = {});

// The step between the rotations about the tool axis the roadmap samples.
constexpr double kRoadmapAngleStep = 10 * kPi / 180;
// The rotations about the tool axis the roadmap tries for free_axis_rotation = (lo, hi), rad: the
// multiples of kRoadmapAngleStep in [lo, hi] and lo and hi themselves (hi left out when it is lo's
// rotation a full turn on), nearest to 0 first (the nominal rotation, when the interval holds it).
std::vector<double> roadmap_free_angles(double lo, double hi);
// Whether plan_roadmap searches this scenario's tilt and changing orientation (its orientation
// layers): without a free rotation about the tool axis, or with one over a full turn that moves
// joint 6 alone (the robot's tool on joint 6's axis). Otherwise a tilt or a goal_rpy other than rpy
// with that free rotation is refused (InvalidArgument naming free_axis_rotation).
bool roadmap_searches_tilt(const Robot& robot, const Scenario& scenario);

// The least-squares Bezier curve of this order (1..10) through a polyline (k x 3, k >= 2) with
// its first and last points as the end control points: the polyline resampled at `samples`
// points by arc length, sample i at parameter i / (samples - 1) (the chord-length
// parametrisation). Returns (order + 1) x 3 control points.
Points fit_bezier(const Eigen::Ref<const Points>& polyline, int order, int samples = 200);

// Which capsule pieces (capsules.hpp order) never move with any joint, e.g. the base column.
std::array<bool, 2 * kJoints> static_pieces(const Robot& robot);

// The pieces no path of this scenario can keep delta from its boxes.
//  * Static pins: a piece whose static part (an end no joint moves: the base column, the
//    shoulder's start on the base axis) is within delta of a box. That is the cell's layout, not
//    the path's: the roadmap, the executable objective and the status leave such a piece out of
//    the clearance (so that the clearance never goes flat) and say so up front in `warnings`.
//  * End contacts: a moving piece within delta of an obstacle (a box, or a shape of the cell by
//    its exact FCL distance) on every valid branch at A, or at B. No
//    executable path exists then (every path starts or ends on one of those branches), so the
//    roadmap answers start-in-collision or goal-in-collision; the piece is not left out of any
//    clearance. The tool point itself is never left out.
struct EndContact {
  int end = 0;           // 0 = A (the start), 1 = B (the goal)
  int link = -1;         // 0..5 = link 1..6
  int box = -1;          // the obstacle: a box's index, or boxes + a shape's index (docs/cell.md)
  double clearance = 0;  // m, on the branch where this piece is farthest from the obstacles
};
struct PinnedPieces {
  std::array<bool, 2 * kJoints> piece{};  // static pins, left out of the clearance
  std::vector<std::string> warnings;      // one per statically pinned link
  std::vector<EndContact> end_contacts;   // one per link and end, the tightest piece
};
PinnedPieces pinned_pieces(const Robot& robot, const Scenario& scenario);

}  // namespace bezga
