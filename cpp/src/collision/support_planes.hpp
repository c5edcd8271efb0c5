#pragma once
// A lower bound of the distance from a piece of the arm to each shape of a cell, from planes
// (cell.cpp): for a unit direction u, every point y of a shape has u.y <= h(u), the shape's
// support along u, and every point x of the piece has u.x >= l(u), the piece's lowest reach
// along u, so |x - y| >= u.(x - y) >= l(u) - h(u). Per shape the bound is the largest of these
// over the directions, and over the cell the smallest over the shapes.
//
// The directions: the 26 of a cube's faces, edges and corners, and both normals of the cell
// meshes' large flat patches (a group of coplanar triangles holding at least kPatchAreaShare of
// its mesh's area: a table's top, a fence panel's faces), each shape's support along each one
// computed once when the cell is built. Where a piece faces a patch (a wrist gliding over a table
// top) the bound along the patch's normal is the height of the piece's lowest point above the
// patch's plane: the exact distance whenever that point is over the patch, where the field's
// bound is up to 2 sqrt(3) grid steps below it.
//
// A piece gives its lowest reach per direction: a mesh through its vertices (the lowest reach of
// a triangle is at a vertex), a capsule through its segment's ends less its radius.
#include <Eigen/Core>
#include <vector>

#include "bezga/collision/shapes.hpp"

namespace bezga {

// A flat patch's share of its mesh's area for its normals to join the directions.
constexpr double kPatchAreaShare = 0.01;
// At most this many patch normals (the largest patches first), each with its opposite.
constexpr int kMaxPatchNormals = 24;

class SupportPlanes {
 public:
  using Directions = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

  // The directions and every shape's support along each (validated shapes, cell.cpp).
  explicit SupportPlanes(const std::vector<Shape>& shapes);

  // One unit direction a row.
  const Directions& directions() const { return directions_; }
  int count() const { return static_cast<int>(directions_.rows()); }

  // The bound over the shapes from the piece's lowest reach along each direction (count()
  // values): min over shapes of max over directions of lowest[k] - support(shape, k). +inf
  // without shapes. direction, when given, receives the direction that gives the bound (-1
  // without shapes): along it the piece's lowest point is the likeliest to be its nearest.
  double bound(const double* lowest, int* direction = nullptr) const;

  // The lowest reach of the capsule around segment a-b of radius r along each direction.
  void capsule_lowest(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius, double* lowest) const;

 private:
  Directions directions_;
  // support_(shape, k): the shape's support along direction k, rounded up.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> support_;
};

}  // namespace bezga
