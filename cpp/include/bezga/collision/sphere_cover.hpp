#pragma once
// Spheres whose union contains a triangle mesh: a lower bound of the mesh's distance to anything
// from one distance lookup per sphere (the cell's field: centre bound minus radius).
//
// The triangles are first cut (each into four by its edges' midpoints) until no edge is longer
// than the mesh's bounding-box diagonal / kCoverPieceDivisions, so that a large triangle is
// spread over several spheres. The pieces are then grouped: starting from one group of all of
// them, the group with the largest sphere is split at the median of its pieces' centroids along
// their widest axis, until there are `spheres` groups (or every group is one piece). Each
// group's sphere is centred on its vertices' bounding box and reaches its farthest vertex (plus
// a rounding margin); a sphere is convex, so it contains each of its pieces, and the union of the
// spheres contains every triangle of the mesh.
#include <Eigen/Core>
#include <vector>

#include "bezga/core/triangle_mesh.hpp"

namespace bezga {

struct BoundingSphere {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // m, in the mesh's frame
  double radius = 0;                                 // m
};

// The pieces' longest edge is at most the mesh's bounding-box diagonal over this.
constexpr int kCoverPieceDivisions = 48;

// The cover of the mesh by at most `spheres` spheres (see the top). Throws InvalidArgument unless
// the mesh is valid (triangle_mesh.hpp) and spheres >= 1.
std::vector<BoundingSphere> fit_sphere_cover(const TriangleMesh& mesh, int spheres);

}  // namespace bezga
