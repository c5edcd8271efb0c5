#pragma once
// One mesh of the arm as FCL measures it: its bounding-volume hierarchy, and the capsules and
// spheres that contain it, in the mesh's own frame. mesh_distance.cpp builds one per mesh; cell.cpp measures it
// against the cell's shapes. The capsules give the cheap lower bound that lets a query skip the
// exact distance of a pair that cannot be the closest.
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/math/bv/OBBRSS.h>

#include <vector>

#include "bezga/collision/sphere_cover.hpp"
#include "bezga/kinematics/robot.hpp"

namespace bezga {

struct MeshBvh {
  fcl::BVHModel<fcl::OBBRSSd> model;
  // Every triangle lies inside one of these (capsule_fit.hpp), so the distance from the mesh to
  // anything is at least the least distance from their segments minus their radii.
  std::vector<LinkCapsule> bound;
  // Spheres whose union contains the mesh (sphere_cover.hpp): each looked up in a cell's field,
  // a lower bound of the mesh's distance to the cell, tighter than the capsules' where the
  // capsules are fat (path_clearance.hpp orders a path's pairs by the larger of the two).
  std::vector<BoundingSphere> spheres;
  // The mesh's vertices, one a column: the lowest reach of the mesh along a direction is a
  // vertex's (Cell::mesh_plane_bound).
  Eigen::Matrix3Xd vertices;
};

constexpr int kCoverSpheres = 24;

// The bound's margin for FCL's own rounding: a pair is skipped only when its lower bound exceeds
// the best distance so far by more than this (m), so the skipped pair could not have been kept.
constexpr double kMeshBoundSlack = 1e-6;

}  // namespace bezga
