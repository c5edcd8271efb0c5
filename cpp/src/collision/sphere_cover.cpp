// A mesh's cover by spheres (sphere_cover.hpp).
#include "bezga/collision/sphere_cover.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "bezga/core/error.hpp"

namespace bezga {
namespace {

using Vec = Eigen::Vector3d;
using Piece = std::array<Vec, 3>;

// Cuts the triangle into four by its edges' midpoints until no edge is longer than `longest`.
void cut(const Piece& t, double longest, std::vector<Piece>& out) {
  const double edge = std::max({(t[0] - t[1]).norm(), (t[1] - t[2]).norm(), (t[2] - t[0]).norm()});
  if (!(edge > longest)) {
    out.push_back(t);
    return;
  }
  const Vec ab = 0.5 * (t[0] + t[1]), bc = 0.5 * (t[1] + t[2]), ca = 0.5 * (t[2] + t[0]);
  cut(Piece{t[0], ab, ca}, longest, out);
  cut(Piece{ab, t[1], bc}, longest, out);
  cut(Piece{ca, bc, t[2]}, longest, out);
  cut(Piece{ab, bc, ca}, longest, out);
}

// The pieces [begin, end) of one group and the sphere around them.
struct Group {
  std::size_t begin, end;
  BoundingSphere sphere;
};

BoundingSphere sphere_around(const std::vector<Piece>& pieces, std::size_t begin, std::size_t end) {
  Vec lo = Vec::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (std::size_t i = begin; i < end; ++i)
    for (const Vec& v : pieces[i]) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  BoundingSphere s{0.5 * (lo + hi), 0.0};
  for (std::size_t i = begin; i < end; ++i)
    for (const Vec& v : pieces[i]) s.radius = std::max(s.radius, (v - s.centre).norm());
  // A margin for the rounding of the norm here and of the sphere's placement in the world.
  s.radius += 1e-9 + 1e-12 * s.centre.norm();
  return s;
}

}  // namespace

std::vector<BoundingSphere> fit_sphere_cover(const TriangleMesh& mesh, int spheres) {
  validate(mesh, "sphere cover mesh");
  if (spheres < 1) throw_invalid("sphere cover: spheres must be at least 1, got ", spheres);
  Vec lo = Vec::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Vec& v : mesh.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  const double longest = (hi - lo).norm() / kCoverPieceDivisions;
  std::vector<Piece> pieces;
  for (const Eigen::Vector3i& t : mesh.triangles)
    cut(Piece{mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]}, longest, pieces);
  const auto centroid = [](const Piece& p) -> Vec { return (p[0] + p[1] + p[2]) / 3.0; };
  std::vector<Group> groups{Group{0, pieces.size(), sphere_around(pieces, 0, pieces.size())}};
  while (static_cast<int>(groups.size()) < spheres) {
    // The largest sphere that can still be split.
    auto widest = groups.end();
    for (auto g = groups.begin(); g != groups.end(); ++g)
      if (g->end - g->begin > 1 && (widest == groups.end() || g->sphere.radius > widest->sphere.radius)) widest = g;
    if (widest == groups.end()) break;
    const Group g = *widest;
    Vec clo = Vec::Constant(std::numeric_limits<double>::infinity()), chi = -clo;
    for (std::size_t i = g.begin; i < g.end; ++i) {
      const Vec c = centroid(pieces[i]);
      clo = clo.cwiseMin(c), chi = chi.cwiseMax(c);
    }
    Eigen::Index axis = 0;
    (chi - clo).maxCoeff(&axis);
    const std::size_t mid = g.begin + (g.end - g.begin) / 2;
    std::nth_element(pieces.begin() + static_cast<std::ptrdiff_t>(g.begin),
                     pieces.begin() + static_cast<std::ptrdiff_t>(mid),
                     pieces.begin() + static_cast<std::ptrdiff_t>(g.end),
                     [&](const Piece& a, const Piece& b) { return centroid(a)[axis] < centroid(b)[axis]; });
    *widest = Group{g.begin, mid, sphere_around(pieces, g.begin, mid)};
    groups.push_back(Group{mid, g.end, sphere_around(pieces, mid, g.end)});
  }
  std::vector<BoundingSphere> out;
  out.reserve(groups.size());
  for (const Group& g : groups) out.push_back(g.sphere);
  return out;
}

}  // namespace bezga
