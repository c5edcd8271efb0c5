// The cell's planes: directions and each shape's support along them (support_planes.hpp).
#include "collision/support_planes.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>

namespace bezga {
namespace {

using Vec = Eigen::Vector3d;

// The 26 directions of a cube's faces, edges and corners, unit.
std::vector<Vec> cube_directions() {
  std::vector<Vec> out;
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y)
      for (int z = -1; z <= 1; ++z)
        if (x != 0 || y != 0 || z != 0) out.push_back(Vec(x, y, z).normalized());
  return out;
}

// The normals of the mesh's flat patches holding at least kPatchAreaShare of its area, with
// their areas: triangles grouped by their plane (unit normal and offset, rounded to 1e-9).
std::vector<std::pair<double, Vec>> patch_normals(const TriangleMesh& mesh) {
  constexpr double kRound = 1e9;
  std::map<std::array<long long, 4>, std::pair<double, Vec>> planes;  // key -> (area, normal)
  double total = 0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Vec &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
    const Vec cross = (b - a).cross(c - a);
    const double twice_area = cross.norm();
    if (!(twice_area > 0)) continue;
    const Vec n = cross / twice_area;
    const std::array<long long, 4> key = {std::llround(n.x() * kRound), std::llround(n.y() * kRound),
                                          std::llround(n.z() * kRound), std::llround(n.dot(a) * kRound)};
    auto& entry = planes.try_emplace(key, 0.0, n).first->second;
    entry.first += 0.5 * twice_area;
    total += 0.5 * twice_area;
  }
  std::vector<std::pair<double, Vec>> out;
  for (const auto& [key, entry] : planes)
    if (entry.first >= kPatchAreaShare * total) out.push_back(entry);
  return out;
}

// The shape's support along the unit direction u: the largest u.y over its points.
double support(const Shape& shape, const Vec& u) {
  if (const auto* s = std::get_if<Sphere>(&shape)) return u.dot(s->center) + s->radius;
  if (const auto* c = std::get_if<Cylinder>(&shape)) {
    const Vec axis = c->pose.topLeftCorner<3, 3>().col(2);
    const double along = u.dot(axis);
    return u.dot(c->pose.topRightCorner<3, 1>()) + 0.5 * c->length * std::abs(along) +
           c->radius * std::sqrt(std::max(0.0, 1.0 - along * along));
  }
  double most = -std::numeric_limits<double>::infinity();
  if (const auto* m = std::get_if<MeshObstacle>(&shape)) {
    for (const Vec& v : m->mesh->vertices) most = std::max(most, u.dot(v));
    return most;
  }
  const auto& p = std::get<PointCloud>(shape);
  most = ((*p.points) * u).maxCoeff();
  return most + p.radius;
}

}  // namespace

SupportPlanes::SupportPlanes(const std::vector<Shape>& shapes) {
  std::vector<Vec> directions = cube_directions();
  std::vector<std::pair<double, Vec>> patches;
  for (const Shape& s : shapes)
    if (const auto* m = std::get_if<MeshObstacle>(&s))
      for (const auto& p : patch_normals(*m->mesh)) patches.push_back(p);
  std::stable_sort(patches.begin(), patches.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });  // the largest first
  int added = 0;
  for (const auto& [area, n] : patches) {
    if (added == kMaxPatchNormals) break;
    for (const Vec& u : {n, Vec(-n)}) {
      const bool known = std::any_of(directions.begin(), directions.end(),
                                     [&](const Vec& d) { return (d - u).squaredNorm() < 1e-18; });
      if (!known) directions.push_back(u);
    }
    ++added;
  }
  directions_.resize(static_cast<Eigen::Index>(directions.size()), 3);
  for (std::size_t k = 0; k < directions.size(); ++k) directions_.row(static_cast<Eigen::Index>(k)) = directions[k];
  support_.resize(static_cast<Eigen::Index>(shapes.size()), directions_.rows());
  for (std::size_t s = 0; s < shapes.size(); ++s)
    for (Eigen::Index k = 0; k < directions_.rows(); ++k) {
      const double h = support(shapes[s], directions[static_cast<std::size_t>(k)]);
      // Rounded up for the rounding of the dot products here and in the piece's reach.
      support_(static_cast<Eigen::Index>(s), k) = h + 1e-12 * (1.0 + std::abs(h));
    }
}

double SupportPlanes::bound(const double* lowest, int* direction) const {
  double out = std::numeric_limits<double>::infinity();
  if (direction) *direction = -1;
  const Eigen::Map<const Eigen::RowVectorXd> reach(lowest, directions_.rows());
  for (Eigen::Index s = 0; s < support_.rows(); ++s) {
    Eigen::Index k = 0;
    const double b = (reach - support_.row(s)).maxCoeff(&k);
    if (b < out) {
      out = b;
      if (direction) *direction = static_cast<int>(k);
    }
  }
  return out;
}

void SupportPlanes::capsule_lowest(const Vec& a, const Vec& b, double radius, double* lowest) const {
  for (Eigen::Index k = 0; k < directions_.rows(); ++k) {
    const Vec u = directions_.row(k).transpose();
    lowest[k] = std::min(u.dot(a), u.dot(b)) - radius;
  }
}

}  // namespace bezga
