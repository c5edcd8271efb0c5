// Exact distances of the arm's meshes with FCL's BVHs (mesh_distance.hpp).
#include "bezga/collision/mesh_distance.hpp"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <random>
#include <string>
#include <tuple>

#include "bezga/collision/cell.hpp"
#include "bezga/core/error.hpp"
#include "bezga/kinematics/capsule_fit.hpp"
#include "collision/measured_along.hpp"
#include "collision/mesh_bvh.hpp"
#include "collision/segment_triangle.hpp"

namespace bezga {
namespace {

// One BVH per mesh object, kept while the mesh lives (a model made per query, as the final check
// makes one, then finds it built). The key is the mesh's address; the weak pointer to the mesh
// tells a live entry from one whose mesh was freed and its address reused.
struct BvhCacheEntry {
  std::weak_ptr<const TriangleMesh> mesh;
  std::shared_ptr<const MeshBvh> bvh;
};
std::mutex bvh_cache_mutex;
std::map<const TriangleMesh*, BvhCacheEntry> bvh_cache;

std::shared_ptr<const MeshBvh> build_bvh(const TriangleMesh& mesh) {
  auto out = std::make_shared<MeshBvh>();
  std::vector<fcl::Vector3d> vertices(mesh.vertices.begin(), mesh.vertices.end());
  std::vector<fcl::Triangle> triangles;
  triangles.reserve(mesh.triangles.size());
  for (const Eigen::Vector3i& t : mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);
  out->model.beginModel(static_cast<int>(triangles.size()), static_cast<int>(vertices.size()));
  out->model.addSubModel(vertices, triangles);
  out->model.endModel();
  out->model.computeLocalAABB();
  for (const LinkCapsule& c : fit_capsules(mesh).capsules) out->bound.push_back(c);
  out->spheres = fit_sphere_cover(mesh, kCoverSpheres);
  out->vertices.resize(3, static_cast<Eigen::Index>(mesh.vertices.size()));
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
    out->vertices.col(static_cast<Eigen::Index>(i)) = mesh.vertices[i];
  return out;
}

std::shared_ptr<const MeshBvh> shared_bvh(const std::shared_ptr<const TriangleMesh>& mesh) {
  if (!mesh) return nullptr;
  std::lock_guard<std::mutex> lock(bvh_cache_mutex);
  for (auto it = bvh_cache.begin(); it != bvh_cache.end();)  // drop the entries of freed meshes
    it = it->second.mesh.expired() ? bvh_cache.erase(it) : std::next(it);
  BvhCacheEntry& entry = bvh_cache[mesh.get()];
  if (entry.bvh && entry.mesh.lock() == mesh) return entry.bvh;
  auto bvh = build_bvh(*mesh);
  entry = BvhCacheEntry{mesh, bvh};
  return bvh;
}

fcl::Transform3d to_fcl(const Pose& pose) {
  fcl::Transform3d t = fcl::Transform3d::Identity();
  t.linear() = pose.topLeftCorner<3, 3>();
  t.translation() = pose.topRightCorner<3, 1>();
  return t;
}

// The mesh's distance to the box, 0 when they touch or cross (see the top of the header), when
// it is at most at_most; above at_most the answer is some value above it. FCL starts from
// at_most, so it stops descending where it cannot do better.
double mesh_box_distance(const MeshBvh& bvh, const fcl::Transform3d& pose, const Box& box,
                         double at_most = std::numeric_limits<double>::infinity()) {
  const fcl::Boxd fcl_box(box.max - box.min);
  fcl::Transform3d box_pose = fcl::Transform3d::Identity();
  box_pose.translation() = 0.5 * (box.min + box.max);
  fcl::DistanceRequestd request;
  request.gjk_solver_type = fcl::GST_INDEP;
  request.distance_tolerance = 1e-9;
  fcl::DistanceResultd result(std::nextafter(at_most, std::numeric_limits<double>::infinity()));
  const double d = fcl::distance(&bvh.model, pose, &fcl_box, box_pose, request, result);
  return std::max(d, 0.0);
}

// A candidate for the closest pair: the distance, then the order that breaks ties (boxes before
// the cell's shapes, then the part, then the obstacle): the first pair of measuring them all
// in that order.
struct Closest {
  double d = std::numeric_limits<double>::infinity();
  int group = std::numeric_limits<int>::max(), part = -1, index = -1;
  bool beats(const Closest& o) const {
    return d < o.d || (d == o.d && std::tie(group, part, index) < std::tie(o.group, o.part, o.index));
  }
};
constexpr int kBoxGroup = 0, kShapeGroup = 1;

// The least distance from the capsules (mesh frame) placed at pose to the box, minus their radii:
// a lower bound of the mesh's distance.
double bound_to_box(const std::vector<LinkCapsule>& bound, const Pose& pose, const Box& box) {
  double b = std::numeric_limits<double>::infinity();
  const Eigen::Matrix3d r = pose.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = pose.topRightCorner<3, 1>();
  for (const LinkCapsule& c : bound) b = std::min(b, segment_box_distance(box, r * c.a + t, r * c.b + t) - c.radius);
  return b;
}

// The world poses of the parts' meshes at q: frame j + 1 for link j, frame 6 * flange for the tool.
std::array<Pose, kArmParts> part_poses(const Robot& robot, const std::array<Pose, kJoints + 1>& frames) {
  std::array<Pose, kArmParts> out;
  for (int j = 0; j < kJoints; ++j) out[j] = frames[j + 1];
  out[kToolPart] = frames[kJoints] * robot.flange();
  return out;
}

// The least field bound of the spheres placed at pose (the centre's bound less the radius): a lower
// bound of the mesh's distance to the cell.
double spheres_bound(const Cell& cell, const std::vector<BoundingSphere>& spheres, const Pose& pose) {
  const Eigen::Matrix3d r = pose.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = pose.topRightCorner<3, 1>();
  double out = std::numeric_limits<double>::infinity();
  for (const BoundingSphere& s : spheres) {
    const Eigen::Vector3d c = r * s.centre + t;
    out = std::min(out, cell.point_bound(c.data()) - s.radius);
  }
  return out;
}

// 53-bit uniform in [0, 1) from the generator's 64 bits: the same on every standard library.
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

}  // namespace

bool adjacent_parts(int a, int b) {
  if (a > b) std::swap(a, b);
  if (b == kToolPart) return a >= kJoints - 2;
  return b - a <= 1;
}

std::string part_name(int part) {
  return part == kToolPart ? std::string("the tool") : "link " + std::to_string(part + 1);
}

ArmMeshModel::ArmMeshModel(const Robot& robot) : robot_(robot) {
  for (int j = 0; j < kJoints; ++j) bvh_[j] = shared_bvh(robot.link_meshes()[j]);
  bvh_[kToolPart] = shared_bvh(robot.tool_mesh());
  for (int a = 0; a < kArmParts; ++a)
    for (int b = a + 1; b < kArmParts; ++b)
      if (bvh_[a] && bvh_[b] && !adjacent_parts(a, b) && !robot.allowed_collisions()[a][b])
        pairs_.push_back(SelfCollisionPair{a, b});
}

bool ArmMeshModel::has_any_mesh() const {
  return std::any_of(bvh_.begin(), bvh_.end(), [](const auto& b) { return b != nullptr; });
}

ArmClearance ArmMeshModel::clearance(const Vector6d& q, const std::vector<Box>& boxes) const {
  return clearance(q, boxes, nullptr, std::array<bool, kArmParts>{});
}

ArmClearance ArmMeshModel::clearance(const Vector6d& q, const std::vector<Box>& boxes,
                                     const std::array<bool, kArmParts>& skip) const {
  return clearance(q, boxes, nullptr, skip);
}

ArmClearance ArmMeshModel::clearance(const Vector6d& q, const std::vector<Box>& boxes, const Cell* cell) const {
  return clearance(q, boxes, cell, std::array<bool, kArmParts>{});
}

ArmClearance ArmMeshModel::clearance(const Vector6d& q, const std::vector<Box>& boxes, const Cell* cell,
                                     const std::array<bool, kArmParts>& skip) const {
  if (cell && cell->empty()) cell = nullptr;
  if (boxes.empty() && !cell) return ArmClearance{};
  const std::array<Pose, kJoints + 1> frames = robot_.frames(q);
  const std::array<Pose, kArmParts> poses = part_poses(robot_, frames);
  Closest best;
  const auto keep = [&](const Closest& c) {
    if (c.beats(best)) best = c;
  };
  // The parts without a mesh first: cheap, and their answer bounds the meshes' search.
  bool capsules_made = false;
  ArmCapsules capsules;
  for (int part = 0; part < kArmParts; ++part) {
    if (skip[part] || bvh_[part]) continue;
    ArmClearance own;         // this part's closest box, in the order of its pieces
    if (part == kToolPart) {  // the tool point
      const Eigen::Vector3d tcp = (poses[kToolPart] * robot_.tool()).topRightCorner<3, 1>();
      for (std::size_t k = 0; k < boxes.size(); ++k) {
        const double d = point_box_distance_fcl(boxes[k], tcp);
        if (d < own.clearance) own = ArmClearance{d, part, static_cast<int>(k)};
      }
      if (cell) {
        const CellClearance c = cell->point_distance(tcp);
        keep(Closest{c.clearance, kShapeGroup, part, c.shape});
      }
    } else {  // the link's capsules
      if (!capsules_made) capsules = arm_capsules(robot_, frames), capsules_made = true;
      ArmCapsules mine;
      for (int c = 0; c < capsules.count; ++c) {
        if (capsules.capsule[c].link != part) continue;
        mine.capsule[mine.count++] = capsules.capsule[c];
        for (std::size_t k = 0; k < boxes.size(); ++k) {
          const double d = capsule_box_clearance_fcl(boxes[k], capsules.capsule[c]);
          if (d < own.clearance) own = ArmClearance{d, part, static_cast<int>(k)};
        }
      }
      if (cell && mine.count > 0) {
        const CellClearance c = cell->arm_clearance_exact(mine);
        keep(Closest{c.clearance, kShapeGroup, part, c.shape});
      }
    }
    if (own.box >= 0) keep(Closest{own.clearance, kBoxGroup, part, own.box});
  }
  // The meshes against the boxes and the cell: every mesh-box pair's and every mesh's lower bound
  // from the mesh's capsules (to the box; to the box around all the cell's shapes), measured
  // nearest bound first, until the bound is beyond the best.
  struct Pair {
    double bound;
    int group, part, box;  // box: the box's index (kBoxGroup), -1 for the whole cell (kShapeGroup)
  };
  std::vector<Pair> pairs;
  for (int part = 0; part < kArmParts; ++part) {
    if (skip[part] || !bvh_[part]) continue;
    for (std::size_t k = 0; k < boxes.size(); ++k)
      pairs.push_back(
          Pair{bound_to_box(bvh_[part]->bound, poses[part], boxes[k]), kBoxGroup, part, static_cast<int>(k)});
    if (cell)
      pairs.push_back(
          Pair{std::max(cell->mesh_bound(*bvh_[part], poses[part]), cell->mesh_plane_bound(*bvh_[part], poses[part])),
               kShapeGroup, part, -1});
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    return std::tie(a.bound, a.group, a.part, a.box) < std::tie(b.bound, b.group, b.part, b.box);
  });
  for (const Pair& p : pairs) {
    if (p.bound - kMeshBoundSlack > best.d) break;
    if (p.group == kBoxGroup) {
      keep(Closest{mesh_box_distance(*bvh_[p.part], to_fcl(poses[p.part]), boxes[p.box], best.d), kBoxGroup, p.part,
                   p.box});
    } else {
      const CellClearance c = cell->mesh_distance(*bvh_[p.part], poses[p.part], best.d);
      if (c.shape >= 0) keep(Closest{c.clearance, kShapeGroup, p.part, c.shape});
    }
  }
  if (best.part < 0) return ArmClearance{};
  return ArmClearance{best.d, best.part,
                      best.group == kBoxGroup ? best.index : static_cast<int>(boxes.size()) + best.index};
}

PathClearance ArmMeshModel::path_clearance(const std::vector<Vector6d>& q, const std::vector<Box>& boxes,
                                           const Cell* cell, const std::array<bool, kArmParts>& skip) const {
  if (cell && cell->empty()) cell = nullptr;
  const int n = static_cast<int>(q.size());
  PathClearance out;
  out.lower.assign(q.size(), std::numeric_limits<double>::infinity());
  if (boxes.empty() && !cell) return out;
  // The order of clearance() at every sample in turn: the distance, the sample, then Closest's.
  struct Best {
    double d = std::numeric_limits<double>::infinity();
    int sample = -1, group = 0, part = -1, index = -1;
    bool beaten_by(const Best& o) const {
      return sample < 0 || std::tie(o.d, o.sample, o.group, o.part, o.index) < std::tie(d, sample, group, part, index);
    }
  } best;
  const auto keep = [&](const Best& c) {
    if (c.sample >= 0 && best.beaten_by(c)) best = c;
  };
  enum class Kind { mesh_box, mesh_cell, capsules_cell, tool_cell };
  struct Pair {
    double bound;
    int sample, group, part, box;
    Kind kind;
    bool refined = false;                               // a mesh-cell pair's bound includes its planes' bound
    Eigen::Vector3d witness = Eigen::Vector3d::Zero();  // and then its witness vertex
  };
  std::vector<Pair> pairs;
  std::vector<std::array<Pose, kArmParts>> poses(q.size());
  std::vector<ArmCapsules> capsules(q.size());
  for (int i = 0; i < n; ++i) {
    const std::array<Pose, kJoints + 1> frames = robot_.frames(q[i]);
    poses[i] = part_poses(robot_, frames);
    bool capsules_made = false;
    for (int part = 0; part < kArmParts; ++part) {
      if (skip[part]) continue;
      if (bvh_[part]) {
        for (std::size_t k = 0; k < boxes.size(); ++k) {
          const double bound = bound_to_box(bvh_[part]->bound, poses[i][part], boxes[k]);
          pairs.push_back(Pair{bound, i, kBoxGroup, part, static_cast<int>(k), Kind::mesh_box});
          out.lower[i] = std::min(out.lower[i], bound - kMeshBoundSlack);
        }
        if (cell) {
          const double bound = std::max(cell->mesh_bound(*bvh_[part], poses[i][part]),
                                        spheres_bound(*cell, bvh_[part]->spheres, poses[i][part]));
          pairs.push_back(Pair{bound, i, kShapeGroup, part, -1, Kind::mesh_cell});
          out.lower[i] = std::min(out.lower[i], bound - kMeshBoundSlack);
        }
        continue;
      }
      // A part without a mesh: its boxes in closed form here, the cell as a pair.
      ArmClearance own;
      double cell_bound = std::numeric_limits<double>::infinity();
      if (part == kToolPart) {
        const Eigen::Vector3d tcp = (poses[i][kToolPart] * robot_.tool()).topRightCorner<3, 1>();
        for (std::size_t k = 0; k < boxes.size(); ++k) {
          const double d = point_box_distance_fcl(boxes[k], tcp);
          if (d < own.clearance) own = ArmClearance{d, part, static_cast<int>(k)};
        }
        if (cell) cell_bound = cell->point_bound(tcp.data());
      } else {
        if (!capsules_made) capsules[i] = arm_capsules(robot_, frames), capsules_made = true;
        bool any = false;
        for (int c = 0; c < capsules[i].count; ++c) {
          if (capsules[i].capsule[c].link != part) continue;
          any = true;
          for (std::size_t k = 0; k < boxes.size(); ++k) {
            const double d = capsule_box_clearance_fcl(boxes[k], capsules[i].capsule[c]);
            if (d < own.clearance) own = ArmClearance{d, part, static_cast<int>(k)};
          }
          if (cell) cell_bound = std::min(cell_bound, cell->capsule_bound(capsules[i].capsule[c]));
        }
        if (!any) continue;
      }
      if (own.box >= 0) {
        keep(Best{own.clearance, i, kBoxGroup, part, own.box});
        out.lower[i] = std::min(out.lower[i], own.clearance);
      }
      if (cell) {
        pairs.push_back(
            Pair{cell_bound, i, kShapeGroup, part, -1, part == kToolPart ? Kind::tool_cell : Kind::capsules_cell});
        out.lower[i] = std::min(out.lower[i], cell_bound - kMeshBoundSlack);
      }
    }
  }
  // A heap of the pairs, the smallest bound on top. A mesh-cell pair comes up first with its cheap
  // bound; then its planes' bound (Cell::mesh_plane_bound, dearer) is taken and it goes back with
  // the larger of the two, so only the pairs that the cheap bound cannot leave out pay for it.
  const auto later = [](const Pair& a, const Pair& b) {
    return std::tie(a.bound, a.sample, a.group, a.part, a.box, a.refined) >
           std::tie(b.bound, b.sample, b.group, b.part, b.box, b.refined);
  };
  std::make_heap(pairs.begin(), pairs.end(), later);
  // A part's cell distances measured so far: a neighbour's less how far the mesh moved, the most
  // any point of its bounding capsules moves (their ends, and the radius turned by the rotation).
  std::vector<MeasuredAlong> measured(kArmParts, MeasuredAlong(n));
  const auto moved = [&](int part, int i, int j) {
    const Pose &a = poses[i][part], &b = poses[j][part];
    const Eigen::Matrix3d turn = a.topLeftCorner<3, 3>() - b.topLeftCorner<3, 3>();
    const Eigen::Vector3d shift = a.topRightCorner<3, 1>() - b.topRightCorner<3, 1>();
    double most = 0;
    for (const LinkCapsule& c : bvh_[part]->bound)
      most =
          std::max(most, std::max((turn * c.a + shift).norm(), (turn * c.b + shift).norm()) + c.radius * turn.norm());
    return most;
  };
  const auto left_out = [&](const Pair& p) {
    return p.bound - kMeshBoundSlack > best.d ||
           (p.kind == Kind::mesh_cell && measured[p.part].bound(p.sample, [&](int i) {
             return moved(p.part, i, p.sample);
           }) - kMeshBoundSlack > best.d);
  };
  const auto measure = [&](const Pair& p) {
    const Pose& pose = poses[p.sample][p.part];
    ++out.exact_queries;
    switch (p.kind) {
      case Kind::mesh_box:
        keep(Best{mesh_box_distance(*bvh_[p.part], to_fcl(pose), boxes[p.box], best.d), p.sample, kBoxGroup, p.part,
                  p.box});
        break;
      case Kind::mesh_cell: {
        const double at_most = best.d;
        const CellClearance c = cell->mesh_distance(*bvh_[p.part], pose, at_most);
        measured[p.part].record(p.sample, c.shape >= 0 ? c.clearance : at_most);
        if (c.shape >= 0) keep(Best{c.clearance, p.sample, kShapeGroup, p.part, c.shape});
        break;
      }
      case Kind::capsules_cell: {
        ArmCapsules mine;
        for (int c = 0; c < capsules[p.sample].count; ++c)
          if (capsules[p.sample].capsule[c].link == p.part) mine.capsule[mine.count++] = capsules[p.sample].capsule[c];
        const CellClearance c = cell->arm_clearance_exact(mine, best.d);
        if (c.shape >= 0) keep(Best{c.clearance, p.sample, kShapeGroup, p.part, c.shape});
        break;
      }
      case Kind::tool_cell: {
        const Eigen::Vector3d tcp = (pose * robot_.tool()).topRightCorner<3, 1>();
        const CellClearance c = cell->point_distance(tcp);
        keep(Best{c.clearance, p.sample, kShapeGroup, p.part, c.shape});
        break;
      }
    }
  };
  // The mesh-cell pairs that no bound leaves out wait as candidates, each with an upper bound of its
  // distance (the exact distance of its witness vertex, Cell::mesh_plane_bound), until the next
  // bound is above the smallest upper bound; they are then measured smallest upper bound first, so
  // that the first exact query is near the answer and the others mostly find nothing within it (a
  // query that finds nothing within at_most is far cheaper than one that finds a new best). The
  // order of the queries changes nothing in the answer (each pair left out cannot be nearer).
  struct Candidate {
    double upper;
    Pair pair;
  };
  std::vector<Candidate> candidates;
  double upper_best = std::numeric_limits<double>::infinity();
  while (!pairs.empty()) {
    std::pop_heap(pairs.begin(), pairs.end(), later);
    Pair p = pairs.back();
    pairs.pop_back();
    if (p.bound - kMeshBoundSlack > std::min(best.d, upper_best)) break;
    if (p.kind != Kind::mesh_cell) {
      measure(p);
      continue;
    }
    if (!p.refined) {
      p.bound = std::max(p.bound, cell->mesh_plane_bound(*bvh_[p.part], poses[p.sample][p.part], &p.witness));
      p.refined = true;
      pairs.push_back(p);
      std::push_heap(pairs.begin(), pairs.end(), later);
      continue;
    }
    if (left_out(p)) continue;
    const CellClearance upper = cell->point_distance(p.witness, upper_best);
    // Raised by the bounds' slack: FCL's point distance (GJK) may fall short of the exact one by its
    // tolerance.
    const double u = upper.shape >= 0 ? upper.clearance + kMeshBoundSlack : std::numeric_limits<double>::infinity();
    upper_best = std::min(upper_best, u);
    candidates.push_back(Candidate{u, p});
  }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    return std::tie(a.upper, a.pair.sample, a.pair.part) < std::tie(b.upper, b.pair.sample, b.pair.part);
  });
  for (const Candidate& c : candidates)
    if (!left_out(c.pair)) measure(c.pair);
  if (best.sample < 0) return out;
  out.clearance = best.d, out.index = best.sample, out.link = best.part;
  out.box = best.group == kBoxGroup ? best.index : static_cast<int>(boxes.size()) + best.index;
  out.lower[best.sample] = best.d;
  return out;
}

std::array<double, kArmParts> ArmMeshModel::part_clearances(const Vector6d& q, const std::vector<Box>& boxes) const {
  std::array<double, kArmParts> out;
  for (int part = 0; part < kArmParts; ++part) {
    std::array<bool, kArmParts> skip;
    skip.fill(true);
    skip[part] = false;
    out[part] = clearance(q, boxes, skip).clearance;
  }
  return out;
}

bool ArmMeshModel::in_contact(const Vector6d& q, int a, int b) const {
  if (!bvh_[a] || !bvh_[b]) return false;
  const std::array<Pose, kArmParts> poses = part_poses(robot_, robot_.frames(q));
  fcl::CollisionRequestd request;  // one contact is enough
  fcl::CollisionResultd result;
  fcl::collide(&bvh_[a]->model, to_fcl(poses[a]), &bvh_[b]->model, to_fcl(poses[b]), request, result);
  return result.isCollision();
}

double ArmMeshModel::pair_distance(const Vector6d& q, int a, int b) const {
  if (!bvh_[a] || !bvh_[b]) return std::numeric_limits<double>::infinity();
  const std::array<Pose, kArmParts> poses = part_poses(robot_, robot_.frames(q));
  fcl::DistanceRequestd request;
  request.distance_tolerance = 1e-9;
  fcl::DistanceResultd result;
  const double d = fcl::distance(&bvh_[a]->model, to_fcl(poses[a]), &bvh_[b]->model, to_fcl(poses[b]), request, result);
  return std::max(d, 0.0);
}

double ArmMeshModel::pair_bound(const Vector6d& q, int a, int b) const {
  if (!bvh_[a] || !bvh_[b]) return std::numeric_limits<double>::infinity();
  const std::array<Pose, kArmParts> poses = part_poses(robot_, robot_.frames(q));
  const auto place = [](const Pose& pose, const Eigen::Vector3d& p) -> Eigen::Vector3d {
    return pose.topLeftCorner<3, 3>() * p + pose.topRightCorner<3, 1>();
  };
  double bound = std::numeric_limits<double>::infinity();
  for (const LinkCapsule& x : bvh_[a]->bound)
    for (const LinkCapsule& y : bvh_[b]->bound)
      bound = std::min(bound, std::sqrt(squared_segment_segment_distance(place(poses[a], x.a), place(poses[a], x.b),
                                                                         place(poses[b], y.a), place(poses[b], y.b))) -
                                  x.radius - y.radius);
  return bound - kMeshBoundSlack;
}

SelfContact ArmMeshModel::self_contact(const Vector6d& q) const {
  if (pairs_.empty()) return {};
  const std::array<Pose, kArmParts> poses = part_poses(robot_, robot_.frames(q));
  for (const SelfCollisionPair& p : pairs_) {
    fcl::CollisionRequestd request;
    fcl::CollisionResultd result;
    fcl::collide(&bvh_[p.first]->model, to_fcl(poses[p.first]), &bvh_[p.second]->model, to_fcl(poses[p.second]),
                 request, result);
    if (result.isCollision()) return SelfContact{p.first, p.second};
  }
  return {};
}

void clearance_batch(const ArmMeshModel& model, const double* q, std::size_t n, const std::vector<Box>& boxes,
                     const Cell* cell, double* out) {
  const auto count = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for schedule(static) if (n >= kParallelConfigurations)
  for (std::ptrdiff_t i = 0; i < count; ++i)
    out[i] = model.clearance(Eigen::Map<const Vector6d>(q + kJoints * i), boxes, cell).clearance;
}

void self_collision_batch(const ArmMeshModel& model, const double* q, std::size_t n, std::uint8_t* out) {
  const auto count = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for schedule(static) if (n >= kParallelConfigurations)
  for (std::ptrdiff_t i = 0; i < count; ++i)
    out[i] = model.self_contact(Eigen::Map<const Vector6d>(q + kJoints * i)).collides() ? 1 : 0;
}

AllowedCollisions sample_allowed_collisions(const Robot& robot, int samples, std::uint64_t seed) {
  if (samples < 1) throw_invalid("samples must be at least 1, got ", samples);
  AllowedCollisions allowed{};
  for (int a = 0; a < kArmParts; ++a)
    for (int b = 0; b < kArmParts; ++b) allowed[a][b] = a != b && adjacent_parts(a, b);
  const ArmMeshModel model(robot.with_allowed_collisions(allowed));
  const std::vector<SelfCollisionPair>& pairs = model.checked_pairs();
  if (pairs.empty()) return allowed;
  // The configurations first, in one sequence, so the draw does not depend on the threads.
  std::mt19937_64 rng(seed);
  std::vector<double> q(static_cast<std::size_t>(samples) * kJoints);
  const JointLimits& limits = robot.limits();
  for (int s = 0; s < samples; ++s)
    for (int j = 0; j < kJoints; ++j)
      q[s * kJoints + j] = limits.lower[j] + uniform01(rng) * (limits.upper[j] - limits.lower[j]);
  std::vector<std::uint8_t> contact(static_cast<std::size_t>(samples) * pairs.size());
#pragma omp parallel for schedule(static)
  for (int s = 0; s < samples; ++s) {
    const Vector6d qs = Eigen::Map<const Vector6d>(q.data() + kJoints * s);
    for (std::size_t p = 0; p < pairs.size(); ++p)
      contact[s * pairs.size() + p] = model.in_contact(qs, pairs[p].first, pairs[p].second) ? 1 : 0;
  }
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    int touching = 0;
    for (int s = 0; s < samples; ++s) touching += contact[s * pairs.size() + p];
    if (touching == 0 || touching == samples)
      allowed[pairs[p].first][pairs[p].second] = allowed[pairs[p].second][pairs[p].first] = true;
  }
  return allowed;
}

}  // namespace bezga
