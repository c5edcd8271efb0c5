// The spheres fitted to a mesh (collision/sphere_cover.hpp): they contain every vertex and every
// triangle, and each sphere's field bound never exceeds the mesh's exact distance to a cell; and
// the static pins against a cell decided on the exact distance, not the field's bound.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "bezga/collision/capsules.hpp"
#include "bezga/collision/cell.hpp"
#include "bezga/collision/mesh_distance.hpp"
#include "bezga/collision/point_cloud_file.hpp"
#include "bezga/collision/sphere_cover.hpp"
#include "bezga/core/error.hpp"
#include "bezga/planning/roadmap.hpp"
#include "bezga/planning/scenario.hpp"
#include "irb2400_meshes.hpp"
#include "test_support.hpp"
#include "torus_mesh.hpp"

namespace bezga {
namespace {

using Vec = Eigen::Vector3d;

// Every point of a barycentric grid on each triangle (its vertices and edges included) lies in
// some sphere of the cover.
void expect_cover_holds(const TriangleMesh& mesh, const std::vector<BoundingSphere>& cover, const std::string& what) {
  constexpr int kSteps = 12;
  int outside = 0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Vec &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
    for (int i = 0; i <= kSteps; ++i)
      for (int j = 0; i + j <= kSteps; ++j) {
        const Vec p = a + (b - a) * (double(i) / kSteps) + (c - a) * (double(j) / kSteps);
        bool inside = false;
        for (const BoundingSphere& s : cover) inside = inside || (p - s.centre).norm() <= s.radius;
        outside += inside ? 0 : 1;
      }
  }
  EXPECT_EQ(outside, 0) << what;
}

// A random triangle soup: large and small triangles in a 0.6 m box, some long and thin.
TriangleMesh sphere_cover_random_mesh(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  TriangleMesh mesh;
  for (int t = 0; t < 200; ++t) {
    const Vec a(u(rng), u(rng), u(rng));
    const double scale = t % 4 == 0 ? 1.0 : 0.1;
    for (int k = 0; k < 3; ++k) mesh.vertices.push_back(k == 0 ? a : Vec(a + scale * Vec(u(rng), u(rng), u(rng))));
    mesh.triangles.emplace_back(3 * t, 3 * t + 1, 3 * t + 2);
  }
  return mesh;
}

TEST(SphereCover, ContainsEveryTriangleOfTheIrb2400LinksAndOfARandomMesh) {
  const Robot robot = test::irb2400_with_meshes();
  for (int j = 0; j < kJoints; ++j)
    for (const int n : {1, 24, 320}) {
      const std::vector<BoundingSphere> cover = fit_sphere_cover(*robot.link_meshes()[j], n);
      EXPECT_LE(static_cast<int>(cover.size()), n);
      expect_cover_holds(*robot.link_meshes()[j], cover, "link " + std::to_string(j + 1) + ", " + std::to_string(n));
    }
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const TriangleMesh mesh = sphere_cover_random_mesh(seed);
    expect_cover_holds(mesh, fit_sphere_cover(mesh, 64), "random mesh " + std::to_string(seed));
  }
}

TEST(SphereCover, MoreSpheresAreTighter) {
  // A link's fitted capsules over-approximate it by up to 0.15 m; 320 spheres by much less.
  const Robot robot = test::irb2400_with_meshes();
  const TriangleMesh& link = *robot.link_meshes()[1];
  double coarse = 0, fine = 0;
  for (const BoundingSphere& s : fit_sphere_cover(link, 24)) coarse = std::max(coarse, s.radius);
  for (const BoundingSphere& s : fit_sphere_cover(link, 320)) fine = std::max(fine, s.radius);
  EXPECT_LT(fine, 0.5 * coarse);
}

TEST(SphereCover, BadInputIsRefused) {
  TriangleMesh empty;
  EXPECT_THROW(fit_sphere_cover(empty, 8), InvalidArgument);
  EXPECT_THROW(fit_sphere_cover(sphere_cover_random_mesh(1), 0), InvalidArgument);
}

// Each sphere's field bound (centre bound less radius) never above the part's exact distance.
TEST(SphereCover, FieldBoundIsBelowTheExactDistanceOnRandomConfigurations) {
  const Robot robot = test::irb2400_with_meshes();
  const ArmMeshModel model(robot);
  std::mt19937_64 cloud_rng(5);
  std::uniform_real_distribution<double> y(-0.6, 0.6), z(0.0, 1.4);
  auto wall = std::make_shared<PointRows>(2000, 3);
  for (int r = 0; r < 2000; ++r) (*wall)(r, 0) = 0.95, (*wall)(r, 1) = y(cloud_rng), (*wall)(r, 2) = z(cloud_rng);
  const std::vector<Shape> shapes = {MeshObstacle{test::torus(Vec(0.5, 0.6, 0.9), 0.2, 0.06, 40, 20), "torus"},
                                     PointCloud{wall, 0.01, "wall"}, Sphere{Vec(-0.4, 0.3, 1.2), 0.1}};
  const Cell cell(shapes, 0.05, 0.6);
  std::array<std::vector<BoundingSphere>, kJoints> covers;
  for (int j = 0; j < kJoints; ++j) covers[j] = fit_sphere_cover(*robot.link_meshes()[j], 24);
  std::mt19937_64 rng(17);
  int below = 0, tight = 0;
  constexpr int kTrials = 10000;
  for (int trial = 0; trial < kTrials; ++trial) {
    const Vector6d q = testing_support::random_within_limits(robot, rng);
    const int part = trial % kJoints;
    const Pose pose = robot.frames(q)[part + 1];
    double bound = std::numeric_limits<double>::infinity();
    for (const BoundingSphere& s : covers[part]) {
      const Vec c = pose.topLeftCorner<3, 3>() * s.centre + pose.topRightCorner<3, 1>();
      bound = std::min(bound, cell.point_bound(c.data()) - s.radius);
    }
    std::array<bool, kArmParts> skip;
    skip.fill(true);
    skip[part] = false;
    const double exact = model.clearance(q, {}, &cell, skip).clearance;
    below += bound <= exact ? 1 : 0;
    tight += exact < cell.cap() && exact - bound < 0.25 ? 1 : 0;
  }
  EXPECT_EQ(below, kTrials);
  EXPECT_GT(tight, 0);  // the bound is not vacuous
}

// A fixed piece (the base column) that clears a sphere by more than delta, though the field's
// bound puts it within delta, is not pinned; the same piece nearer than delta is, naming the
// sphere and its exact clearance.
TEST(PinnedExactly, AFixedPieceTheBoundRefusedAndTheExactDistanceAdmitsIsNotPinned) {
  const Robot robot = Robot::preset("paper-limited");
  const std::array<bool, 2 * kJoints> fixed = static_pieces(robot);
  const ArmCapsules pieces = arm_capsules(robot, Vector6d::Zero());
  int column = -1;
  for (int c = 0; c < pieces.count && column < 0; ++c)
    if (fixed[c]) column = c;
  ASSERT_GE(column, 0);
  const Capsule& piece = pieces.capsule[column];
  Scenario base;
  const double delta = base.safe_distance, radius = 0.05;
  // A side of the column, at mid-height, and the sphere's centre at a gap from it.
  const Vec mid = 0.5 * (piece.a + piece.b);
  const Vec axis = (piece.b - piece.a).normalized();
  const Vec side = axis.cross(Vec::UnitX()).norm() > 0.1 ? axis.cross(Vec::UnitX()).normalized() : Vec::UnitY();
  for (const double gap : {delta + 0.01, delta - 0.01}) {
    Scenario s = base;
    s.cell = std::make_shared<Cell>(std::vector<Shape>{Sphere{mid + (piece.radius + gap + radius) * side, radius}}, 0.1,
                                    cell_cap(delta, 0.1));
    const double bound = s.cell->segment_bound(piece.a, piece.b, delta + piece.radius) - piece.radius;
    const CellClearance exact = s.cell->capsule_clearance(piece);
    ASSERT_LT(bound, delta) << "the field's bound must refuse the piece for this test";
    EXPECT_NEAR(exact.clearance, gap, 1e-6);
    const PinnedPieces pinned = pinned_pieces(robot, s);
    const std::string what = "gap " + std::to_string(gap);
    EXPECT_EQ(pinned.piece[column], gap < delta) << what;
    EXPECT_EQ(pinned.warnings.size(), gap < delta ? 1u : 0u) << what;
    if (gap < delta && !pinned.warnings.empty())
      EXPECT_NE(pinned.warnings[0].find("sphere 0"), std::string::npos) << pinned.warnings[0];
  }
}

}  // namespace
}  // namespace bezga
