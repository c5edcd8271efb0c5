#pragma once
// A torus mesh for the tests: an obstacle whose distance from a capsule and from a mesh differ.
#include <Eigen/Core>
#include <cmath>
#include <memory>

#include "bezga/core/math.hpp"
#include "bezga/core/triangle_mesh.hpp"

namespace bezga::test {

// A torus about the z axis through `centre`: major radius R, minor radius r, n x m quads.
inline std::shared_ptr<TriangleMesh> torus(const Eigen::Vector3d& centre, double R, double r, int n, int m) {
  auto mesh = std::make_shared<TriangleMesh>();
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const double u = kTwoPi * i / n, v = kTwoPi * j / m;
      mesh->vertices.push_back(centre + Eigen::Vector3d((R + r * std::cos(v)) * std::cos(u),
                                                        (R + r * std::cos(v)) * std::sin(u), r * std::sin(v)));
    }
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const int a = i * m + j, b = ((i + 1) % n) * m + j, c = ((i + 1) % n) * m + (j + 1) % m, d = i * m + (j + 1) % m;
      mesh->triangles.emplace_back(a, b, c);
      mesh->triangles.emplace_back(a, c, d);
    }
  return mesh;
}

}  // namespace bezga::test
