#pragma once
// The cell: every obstacle shape beyond boxes (shapes.hpp), built once into the two structures
// that answer distance queries over all of them at once.
//
//  * A distance field for the planners' loops: a lower bound of the unsigned distance to the
//    nearest shape, capped at cap(), at the nodes of a regular grid of spacing resolution()
//    that covers the shapes' bounding box grown by the cap. Nodes within 3 grid steps of a
//    shape hold min(exact distance, 3 steps), computed from every triangle, point, sphere and
//    cylinder near them; the others hold max(3 steps, EDT - sqrt(3)/2 step), EDT being the exact
//    Euclidean distance transform (Felzenszwalb-Huttenlocher) to the nodes within half a grid
//    diagonal of a shape (every shape point has one of them within half a diagonal), so never
//    more than sqrt(3) steps below the true distance. The distance is 1-Lipschitz, so at any
//    point x with nearest node n
//        distance(x) >= field(n) - |x - n|,
//    a lower bound never more than bound_slack() = 2 sqrt(3) * resolution() below
//    min(distance(x), cap) (sqrt(3) * resolution() near a shape; the tests check both sides on
//    random points against FCL). Beyond the grid the bound is the cap. A segment is bounded by
//    marching along it: a sample's bound L clears the next L - target metres (sphere
//    tracing), and between two samples s, s' the bound is (L + L' - |s - s'|) / 2. These bounds
//    are conservative: the planners may refuse a configuration that clears a shape by less
//    than bound_slack(), never accept one that does not clear it.
//  * Exact distances (reported clearances and the final check): meshes as
//    fcl::BVHModel<OBBRSS> (one per mesh), spheres and cylinders as FCL shapes, all in one dynamic
//    AABB tree (fcl::DynamicAABBTreeCollisionManager) measured with fcl::distance; each point
//    cloud as one static tree over its centres (collision/point_tree.hpp) with closed-form leaf
//    tests (segment-point, point-triangle against the arm mesh's own BVH). Every query starts
//    from the best distance so far (at_most) and leaves out what its bounds show to be farther,
//    so it answers what measuring every shape, triangle and point would.
//
// Why a field and not a BVH in the loops: one lookup and one square root per sample, whatever
// the number of triangles; a BVH query's cost grows with the scene (bench/RESULTS.md measures
// both).
#include <Eigen/Core>
#include <array>
#include <limits>
#include <memory>
#include <vector>

#include "bezga/collision/capsules.hpp"
#include "bezga/collision/obstacles.hpp"
#include "bezga/collision/shapes.hpp"

namespace bezga {

struct MeshBvh;       // an arm mesh's FCL hierarchy and bounding capsules (mesh_distance.hpp)
class SupportPlanes;  // the cell's planes: each shape's support along a few directions

constexpr double kDefaultCellResolution = 0.02;  // m, the field's grid spacing
// The thickest link capsule (m) a cell's field is sized for: a fitted capsule of a real arm's base
// link is this thick (the IRB 2400's: 0.37 m).
constexpr double kThickLinkRadius = 0.5;
// The distance (m) a cell's field must resolve for a scene of this safe distance: a capsule of
// radius r is shown to keep the safe distance d only where the field holds distances up to
// d + r plus the bound's slack (2 sqrt(3) resolution), so the cap is the safe distance plus
// kThickLinkRadius plus that slack, at least 0.4 m. With a smaller cap a thick link can never be
// shown clear: the planners see it within the safe distance of a cell it clears by far.
constexpr double cell_cap(double safe_distance, double resolution = kDefaultCellResolution) {
  const double cap = safe_distance + kThickLinkRadius + 2.0 * 1.7320508075688772 * resolution;
  return cap > 0.4 ? cap : 0.4;
}
// m, the largest distance the field holds by default: the cap for the default safe distance and
// resolution (0.619 m).
constexpr double kDefaultCellCap = cell_cap(kDefaultSafeDistance);
// The field holds at most this many nodes; a finer resolution over a larger cell is refused.
constexpr long long kMaxCellNodes = 64'000'000;

// A clearance and where it comes from: link 0..5 (-1: the tool point), shape index (-1: none).
struct CellClearance {
  double clearance = std::numeric_limits<double>::infinity();
  int link = -1;
  int shape = -1;
};

class Cell {
 public:
  // Validates every shape ("shapes[i]: ..."), resolution (> 0, finite) and cap (> resolution,
  // finite), then builds both structures. Throws InvalidArgument, also when the grid would
  // exceed kMaxCellNodes.
  explicit Cell(std::vector<Shape> shapes, double resolution = kDefaultCellResolution, double cap = kDefaultCellCap);
  ~Cell();
  Cell(const Cell&) = delete;
  Cell& operator=(const Cell&) = delete;

  const std::vector<Shape>& shapes() const { return shapes_; }
  bool empty() const { return shapes_.empty(); }
  double resolution() const { return resolution_; }
  double cap() const { return cap_; }
  double bound_slack() const;
  std::array<long long, 3> grid_size() const { return {nx_, ny_, nz_}; }
  std::size_t triangle_count() const;
  std::size_t point_count() const;

  // --- conservative, from the field ---
  // A lower bound of min(distance from p to the nearest shape, cap()).
  double point_bound(const double* p) const noexcept;
  // The shape nearest p's node: exact within 3 grid steps of a shape, beyond them the shape of the
  // nearest node that is within half a diagonal of one (-1 for an empty cell).
  int nearest_shape(const double* p) const noexcept;
  // A lower bound of min(distance from segment a-b to the nearest shape, target).
  double segment_bound(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double target) const noexcept;
  // A lower bound of min(arm clearance over the pieces not skipped, cap): each capsule's
  // segment bound minus its radius. No allocation.
  double arm_clearance_capped(const ArmCapsules& capsules, double cap,
                              const std::array<bool, kMaxArmCapsules>* skip = nullptr) const noexcept;
  // A lower bound of min(clearance of the tool point and the pieces not skipped, cap, cap()),
  // with the link (-1: the tool) and the shape nearest the closest one (for reasons); shape -1
  // when nothing is below the cap.
  CellClearance arm_clearance_bound(const ArmCapsules& capsules, const Eigen::Vector3d* tool,
                                    const std::array<bool, kMaxArmCapsules>* skip = nullptr,
                                    double cap = std::numeric_limits<double>::infinity()) const;

  // --- exact, with FCL ---
  // The distance from p to the nearest shape (0 inside a sphere, cylinder or point ball) and
  // which shape; +inf and -1 for an empty cell.
  CellClearance point_distance(const Eigen::Vector3d& p) const;
  // The same when it is at most at_most (ties included); above it +inf and shape -1.
  CellClearance point_distance(const Eigen::Vector3d& p, double at_most) const;
  // Is point_distance(p).clearance <= distance? The field answers no for most points without
  // an exact query (its bound is above the distance).
  bool point_within(const Eigen::Vector3d& p, double distance) const;
  // For each shape, the smallest exact distance (FCL, as point_distance measures it) from any of
  // the n points (n x 3, row-major) to that shape: 0 when a point is inside a solid or touches
  // it; +inf for n = 0 (a point cloud's centres through its tree). What a result's per-obstacle
  // clearance holds for the shapes.
  std::vector<double> min_point_distances(const double* points, std::size_t n) const;
  // The arm's exact clearance: per capsule the FCL distance minus nothing (the capsule's own
  // radius is in the FCL capsule; to a point cloud's ball the closed form, the centre's distance
  // to the segment minus both radii); on contact the segment's distance minus the radius gives
  // the depth (down to -radius). Which link and shape, first on ties. Only answers at most
  // at_most are sought: above it the result is +inf, link and shape -1.
  CellClearance arm_clearance_exact(const ArmCapsules& capsules,
                                    double at_most = std::numeric_limits<double>::infinity()) const;
  // The same for one capsule.
  CellClearance capsule_clearance(const Capsule& capsule,
                                  double at_most = std::numeric_limits<double>::infinity()) const;
  // A lower bound of that capsule's exact clearance from the field: its segment's bound (target
  // cap()) minus its radius (+inf for an empty cell).
  double capsule_bound(const Capsule& capsule) const;
  // Another, from the cell's planes (see mesh_plane_bound): the lowest reach of the segment's ends
  // along each direction less the radius. Exact where the capsule's lowest point faces a flat
  // patch of a mesh; +inf for an empty cell.
  double capsule_plane_bound(const Capsule& capsule) const;
  // The exact distance (FCL) from one of the arm's meshes (mesh_distance.hpp's MeshBvh) placed at
  // `pose` to the nearest shape, 0 when they touch or cross, and which shape (first on ties),
  // when it is at most `at_most`; +inf and shape -1 otherwise (and for an empty cell). link is
  // -1. The mesh's bounding capsules skip the shapes that cannot be nearer (the answer is the
  // one of measuring every shape); a point cloud's points are found through the tree, not one by
  // one. Safe to call from many threads at once.
  CellClearance mesh_distance(const MeshBvh& mesh, const Pose& pose,
                              double at_most = std::numeric_limits<double>::infinity()) const;
  // A lower bound of that distance: the larger of the mesh's bounding capsules against the boxes
  // around the shapes and their field bounds (segment bound minus radius); +inf for an empty cell.
  double mesh_bound(const MeshBvh& mesh, const Pose& pose) const;
  // Another lower bound of that distance, from the cell's planes: per shape the largest over a few
  // directions u of the mesh's lowest vertex along u less the shape's support along u, the
  // smallest over the shapes (the directions: a cube's 26 and both normals of each large flat
  // patch of the cell's meshes). Exact where the mesh's lowest point along a patch's normal lies
  // over that patch (a link over a table top), where the field's bounds are up to bound_slack()
  // below; dearer than mesh_bound (a dot product per vertex and direction). +inf for an empty cell.
  // witness, when given, receives the mesh's vertex (world) lowest along the direction that gives
  // the bound: the vertex likeliest to be nearest the cell, whose point_distance is an upper bound
  // of the mesh's distance (its first vertex for an empty cell).
  double mesh_plane_bound(const MeshBvh& mesh, const Pose& pose, Eigen::Vector3d* witness = nullptr) const;

 private:
  struct Exact;
  void build_field();
  long long node_index(const double* p) const noexcept;

  std::vector<Shape> shapes_;
  double resolution_, cap_;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  long long nx_ = 0, ny_ = 0, nz_ = 0;
  std::vector<float> field_;
  std::vector<std::int32_t> nearest_;
  std::unique_ptr<Exact> exact_;
  std::unique_ptr<const SupportPlanes> planes_;
};

}  // namespace bezga
