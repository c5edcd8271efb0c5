#pragma once
// The smallest clearance along a path's samples, measured exactly only where it can be.
//
// Every pair of a sample and a piece of the arm (a capsule; a part of mesh_distance.hpp) against
// the boxes or the cell has a cheap conservative lower bound: a piece against a box its closed
// form (the capsules, or a mesh's bounding capsules), against the cell the field's bound of its
// capsules (Cell::capsule_bound, Cell::mesh_bound) or, for a mesh, of its fitted spheres
// (sphere_cover.hpp) where that is larger. The boxes are measured exactly at every
// sample where that is the cheap closed form (capsules: arm_clearance_fcl); every other pair is
// measured in order of increasing bound, each exact query starting from the best so far
// (at_most), until the next bound exceeds the best by more than kMeshBoundSlack (FCL's rounding).
// A pair left out can be neither nearer than the answer nor equal to it, so the answer (the
// clearance, the sample, the piece and the obstacle) is the one of measuring every pair at
// every sample in order: per sample what arm_clearance_fcl with Cell::arm_clearance_exact (the
// box first on ties), or ArmMeshModel::clearance, gives, and the first sample on ties.
#include <Eigen/Core>
#include <limits>
#include <vector>

#include "bezga/collision/capsules.hpp"
#include "bezga/collision/cell.hpp"
#include "bezga/collision/obstacles.hpp"
#include "bezga/geometry/bezier.hpp"

namespace bezga {

struct PathClearance {
  double clearance = std::numeric_limits<double>::infinity();  // m; +inf without obstacles
  int index = -1;                                              // the sample, first on ties; -1 without obstacles
  int link = -1;  // the piece's link (capsules) or the part (meshes, 0..kToolPart)
  int box = -1;   // a box's index, or boxes.size() + a shape's index (docs/cell.md)
  // Per sample: a lower bound of its clearance (its bounds less kMeshBoundSlack; exact where
  // every pair of it is measured in closed form), and the exact clearance at `index`.
  std::vector<double> lower;
  int exact_queries = 0;  // exact distance queries made beyond the boxes' closed forms per sample
};

// The smallest exact distance from the points (the tool point along a path) to the cell, with the
// first point on ties: what Cell::point_distance at every point gives (box = the shape's index,
// link -1), measuring only the points whose field bound (Cell::point_bound) is not above the best
// so far by more than kMeshBoundSlack, in increasing order of it. lower holds each point's bound
// (the exact distance at `index`).
PathClearance point_path_clearance(const Eigen::Ref<const Points>& points, const Cell& cell);

// The capsules of each sample (arm_capsules, any pieces left out by the caller) against the boxes
// and the cell (null or empty: boxes only).
PathClearance capsule_path_clearance(const std::vector<ArmCapsules>& samples, const std::vector<Box>& boxes,
                                     const Cell* cell);

}  // namespace bezga
