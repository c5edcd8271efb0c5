// The cell's planes (collision/support_planes.hpp): Cell::mesh_plane_bound and
// Cell::capsule_plane_bound never above the exact distance, exact over a table's top, and the final
// check that uses them equal to measuring every shape at every sample with FCL.
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/distance.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "bezga/collision/cell.hpp"
#include "bezga/collision/mesh_distance.hpp"
#include "bezga/collision/point_cloud_file.hpp"
#include "bezga/kinematics/ik.hpp"
#include "collision/mesh_bvh.hpp"
#include "irb2400_meshes.hpp"
#include "test_support.hpp"
#include "torus_mesh.hpp"

namespace bezga {
namespace {

using Vec = Eigen::Vector3d;
using FclMesh = fcl::BVHModel<fcl::OBBRSSd>;

// A box's surface, each face an n x n grid of quads, turned by `turn` about the box's centre.
std::shared_ptr<TriangleMesh> planes_test_table(const Vec& lo, const Vec& hi, int n, const Eigen::Matrix3d& turn) {
  auto mesh = std::make_shared<TriangleMesh>();
  const Vec centre = 0.5 * (lo + hi);
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (const double side : {lo[axis], hi[axis]}) {
      const int base = static_cast<int>(mesh->vertices.size());
      for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j) {
          Vec p;
          p[axis] = side;
          p[u] = lo[u] + (hi[u] - lo[u]) * i / n;
          p[v] = lo[v] + (hi[v] - lo[v]) * j / n;
          mesh->vertices.push_back(centre + turn * (p - centre));
        }
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const int a = base + i * (n + 1) + j;
          mesh->triangles.emplace_back(a, a + n + 1, a + n + 2);
          mesh->triangles.emplace_back(a, a + n + 2, a + 1);
        }
    }
  }
  return mesh;
}

std::shared_ptr<FclMesh> planes_test_fcl_mesh(const TriangleMesh& mesh) {
  auto model = std::make_shared<FclMesh>();
  std::vector<fcl::Triangle> triangles;
  for (const Eigen::Vector3i& t : mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);
  model->beginModel();
  model->addSubModel(mesh.vertices, triangles);
  model->endModel();
  return model;
}

// A table turned off the axes (so that its faces' normals are no cube direction), a torus on it,
// a sphere, a cylinder and a small point cloud with a radius around the IRB 2400.
std::vector<Shape> planes_test_cell(const Eigen::Matrix3d& turn) {
  std::vector<Shape> shapes;
  shapes.push_back(MeshObstacle{planes_test_table(Vec(0.7, -0.6, 0.0), Vec(1.3, 0.6, 0.35), 12, turn), "table"});
  shapes.push_back(MeshObstacle{test::torus(Vec(1.0, 0.0, 0.45), 0.12, 0.05, 60, 24), "fixture"});
  shapes.push_back(Sphere{Vec(-0.5, 0.6, 1.1), 0.1});
  Cylinder c;
  c.pose.topRightCorner<3, 1>() = Vec(0.2, -0.9, 0.6);
  c.pose.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.7, Vec(1, 0, 0)).toRotationMatrix();
  c.radius = 0.06, c.length = 0.9;
  shapes.push_back(c);
  auto points = std::make_shared<PointRows>(200, 3);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> y(-1.0, 1.0), z(0.0, 1.8);
  for (int i = 0; i < 200; ++i) points->row(i) = Eigen::RowVector3d(-1.2, y(rng), z(rng));
  shapes.push_back(PointCloud{points, 0.01, "wall"});
  return shapes;
}

const Eigen::Matrix3d& planes_test_turn() {
  static const Eigen::Matrix3d turn =
      (Eigen::AngleAxisd(0.3, Vec::UnitZ()) * Eigen::AngleAxisd(0.05, Vec::UnitX())).toRotationMatrix();
  return turn;
}

// The exact distance from the arm mesh at pose to every shape, each measured alone with FCL (a
// point cloud one point at a time), the smallest.
double planes_test_exact(const FclMesh& arm, const fcl::Transform3d& pose, const std::vector<Shape>& shapes,
                         const std::vector<std::shared_ptr<FclMesh>>& meshes) {
  fcl::DistanceRequestd request;
  request.gjk_solver_type = fcl::GST_INDEP;
  request.distance_tolerance = 1e-9;
  double best = std::numeric_limits<double>::infinity();
  const auto measure = [&](const fcl::CollisionGeometryd& g, const fcl::Transform3d& at) {
    fcl::DistanceResultd result;
    best = std::min(best, std::max(0.0, fcl::distance(&arm, pose, &g, at, request, result)));
  };
  for (std::size_t i = 0; i < shapes.size(); ++i) {
    fcl::Transform3d at = fcl::Transform3d::Identity();
    if (const auto* s = std::get_if<Sphere>(&shapes[i])) {
      at.translation() = s->center;
      measure(fcl::Sphered(s->radius), at);
    } else if (const auto* c = std::get_if<Cylinder>(&shapes[i])) {
      measure(fcl::Cylinderd(c->radius, c->length), fcl::Transform3d(c->pose));
    } else if (std::holds_alternative<MeshObstacle>(shapes[i])) {
      measure(*meshes[i], at);
    } else if (const auto* p = std::get_if<PointCloud>(&shapes[i])) {
      for (Eigen::Index r = 0; r < p->points->rows(); ++r) {
        at.translation() = p->points->row(r).transpose();
        measure(fcl::Sphered(std::max(p->radius, 1e-12)), at);
      }
    }
  }
  return best;
}

fcl::Transform3d planes_test_fcl_pose(const Pose& pose) {
  fcl::Transform3d t = fcl::Transform3d::Identity();
  t.linear() = pose.topLeftCorner<3, 3>();
  t.translation() = pose.topRightCorner<3, 1>();
  return t;
}

TEST(CellPlanes, MeshBoundNeverAboveTheExactDistance) {
  // 10^4 random configurations of the IRB 2400: every link mesh's planes' bound at most the
  // cell's exact mesh distance, itself the smallest of every shape measured alone (checked on
  // every 50th configuration, the rest against Cell::mesh_distance).
  const Robot robot = test::irb2400_with_meshes();
  const std::vector<Shape> shapes = planes_test_cell(planes_test_turn());
  const Cell cell(shapes, 0.05, 0.6);
  std::vector<std::shared_ptr<FclMesh>> meshes;
  for (const Shape& s : shapes)
    meshes.push_back(std::holds_alternative<MeshObstacle>(s) ? planes_test_fcl_mesh(*std::get<MeshObstacle>(s).mesh)
                                                             : nullptr);
  std::vector<std::shared_ptr<const MeshBvh>> links;
  std::vector<std::shared_ptr<FclMesh>> link_models;
  for (int j = 0; j < kJoints; ++j) {
    auto bvh = std::make_shared<MeshBvh>();
    const TriangleMesh& m = *robot.link_meshes()[j];
    bvh->vertices.resize(3, static_cast<Eigen::Index>(m.vertices.size()));
    for (std::size_t i = 0; i < m.vertices.size(); ++i) bvh->vertices.col(static_cast<Eigen::Index>(i)) = m.vertices[i];
    links.push_back(bvh);
    link_models.push_back(planes_test_fcl_mesh(m));
  }
  const ArmMeshModel model(robot);
  std::mt19937_64 rng(3);
  int tight = 0;
  for (int trial = 0; trial < 10000; ++trial) {
    const Vector6d q = testing_support::random_within_limits(robot, rng);
    const std::array<Pose, kJoints + 1> frames = robot.frames(q);
    for (int j = 0; j < kJoints; ++j) {
      Vec witness;
      const double bound = cell.mesh_plane_bound(*links[j], frames[j + 1], &witness);
      double exact;
      if (trial % 50 == 0) {
        exact = planes_test_exact(*link_models[j], planes_test_fcl_pose(frames[j + 1]), shapes, meshes);
      } else {
        // One link alone: its only pair is measured (Cell::mesh_distance), whatever its bound.
        std::array<bool, kArmParts> skip;
        skip.fill(true);
        skip[j] = false;
        exact = model.clearance(q, {}, &cell, skip).clearance;
      }
      ASSERT_LE(bound, exact + 1e-9) << "trial " << trial << " link " << j + 1;
      // The witness is a point of the mesh: its distance is at least the mesh's (to FCL's GJK
      // tolerance on the point's distance, which the final check adds to it).
      ASSERT_GE(cell.point_distance(witness).clearance, exact - 1e-6) << "trial " << trial << " link " << j + 1;
      if (exact - bound < 1e-9) ++tight;
    }
  }
  EXPECT_GT(tight, 0) << "the planes never gave the exact distance";
}

TEST(CellPlanes, CapsuleBoundNeverAboveTheExactClearance) {
  const Cell cell(planes_test_cell(planes_test_turn()), 0.05, 0.6);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> x(-1.4, 1.6), z(-0.2, 1.8), length(0.0, 0.6), radius(0.0, 0.2);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 10000; ++trial) {
    Capsule c;
    c.a = Vec(x(rng), x(rng), z(rng));
    c.b = c.a + length(rng) * Vec(normal(rng), normal(rng), normal(rng)).normalized();
    c.radius = radius(rng);
    const CellClearance exact = cell.capsule_clearance(c);
    ASSERT_LE(cell.capsule_plane_bound(c), exact.clearance + 1e-9) << "trial " << trial;
  }
}

TEST(CellPlanes, ExactOverATableTop) {
  // A link mesh held level over the turned table's top, away from its edges and the fixture: the
  // planes' bound is the exact distance (the field's is up to 2 sqrt(3) grid steps below).
  const Robot robot = test::irb2400_with_meshes();
  const Eigen::Matrix3d turn = planes_test_turn();
  std::vector<Shape> shapes = {
      MeshObstacle{planes_test_table(Vec(0.7, -0.6, 0.0), Vec(1.3, 0.6, 0.35), 12, turn), "table"}};
  const Cell cell(shapes, 0.05, 0.6);
  const auto table = planes_test_fcl_mesh(*std::get<MeshObstacle>(shapes[0]).mesh);
  const TriangleMesh& link = *robot.link_meshes()[5];
  auto bvh = std::make_shared<MeshBvh>();
  bvh->vertices.resize(3, static_cast<Eigen::Index>(link.vertices.size()));
  for (std::size_t i = 0; i < link.vertices.size(); ++i)
    bvh->vertices.col(static_cast<Eigen::Index>(i)) = link.vertices[i];
  const auto link_model = planes_test_fcl_mesh(link);
  const Vec top_centre = Vec(1.0, 0.0, 0.175) + turn * Vec(0, 0, 0.175);
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> shift(-0.15, 0.15), height(0.02, 0.3), angle(-kPi, kPi);
  for (int trial = 0; trial < 50; ++trial) {
    Pose pose = Pose::Identity();
    pose.topLeftCorner<3, 3>() =
        (Eigen::AngleAxisd(angle(rng), turn.col(2)) * Eigen::AngleAxisd(angle(rng), Vec::UnitX())).toRotationMatrix();
    pose.topRightCorner<3, 1>() = top_centre + turn * Vec(shift(rng), shift(rng), 0.1 + height(rng));
    const double bound = cell.mesh_plane_bound(*bvh, pose);
    const double exact = planes_test_exact(*link_model, planes_test_fcl_pose(pose), shapes, {table});
    EXPECT_NEAR(bound, exact, 1e-9) << "trial " << trial;
  }
}

// A sweep of the wrist low over the table and past the fixture: the joint angles from a to b.
std::vector<Vector6d> planes_test_sweep(const Robot& robot, const Vec& from, const Vec& to, int n) {
  std::vector<Vector6d> q;
  Pose down = Pose::Identity();
  down.topLeftCorner<3, 3>() = Eigen::AngleAxisd(kPi, Vec::UnitY()).toRotationMatrix();
  for (int i = 0; i < n; ++i) {
    down.topRightCorner<3, 1>() = from + (to - from) * (static_cast<double>(i) / (n - 1));
    const IkSolution s = solve_ik(robot, down);
    for (int b = 0; b < kBranches; ++b)
      if (s.valid[b]) {
        q.push_back(s.q[b]);
        break;
      }
  }
  return q;
}

TEST(CellPlanes, FinalCheckEqualsEveryShapeAtEverySample) {
  // The final check's search (ArmMeshModel::path_clearance, which orders and leaves out pairs by
  // the planes and measures candidates by their witnesses) against every link mesh measured
  // against every shape alone at every sample: the same clearance to 1e-12, sample, link and
  // shape; and it measures a small part of the pairs.
  const Robot robot = test::irb2400_with_meshes();
  const ArmMeshModel model(robot);
  const std::vector<Shape> shapes = planes_test_cell(planes_test_turn());
  const auto cell = std::make_shared<Cell>(shapes, 0.05, 0.6);
  std::vector<std::shared_ptr<FclMesh>> meshes;
  for (const Shape& s : shapes)
    meshes.push_back(std::holds_alternative<MeshObstacle>(s) ? planes_test_fcl_mesh(*std::get<MeshObstacle>(s).mesh)
                                                             : nullptr);
  std::vector<std::shared_ptr<FclMesh>> links;
  for (int j = 0; j < kJoints; ++j) links.push_back(planes_test_fcl_mesh(*robot.link_meshes()[j]));
  std::array<bool, kArmParts> skip{};
  skip[kToolPart] = true;
  const std::array<std::array<Vec, 2>, 3> sweeps = {{{Vec(0.85, -0.5, 0.75), Vec(0.9, 0.5, 0.8)},
                                                     {Vec(0.8, -0.4, 0.7), Vec(1.1, 0.45, 0.7)},
                                                     {Vec(1.0, -0.45, 0.9), Vec(0.95, 0.45, 0.68)}}};
  for (std::size_t w = 0; w < sweeps.size(); ++w) {
    const std::vector<Vector6d> q = planes_test_sweep(robot, sweeps[w][0], sweeps[w][1], 120);
    ASSERT_EQ(q.size(), 120u);
    double smallest = std::numeric_limits<double>::infinity();
    int index = -1, link = -1, shape = -1;
    for (int i = 0; i < static_cast<int>(q.size()); ++i) {
      const std::array<Pose, kJoints + 1> frames = robot.frames(q[i]);
      for (int j = 0; j < kJoints; ++j) {
        const fcl::Transform3d pose = planes_test_fcl_pose(frames[j + 1]);
        for (std::size_t s = 0; s < shapes.size(); ++s) {
          const double d = planes_test_exact(*links[j], pose, {shapes[s]}, {meshes[s]});
          if (d < smallest) smallest = d, index = i, link = j, shape = static_cast<int>(s);
        }
      }
    }
    const PathClearance path = model.path_clearance(q, {}, cell.get(), skip);
    const std::string what = "sweep " + std::to_string(w);
    EXPECT_NEAR(path.clearance, smallest, 1e-12) << what;
    EXPECT_EQ(path.index, index) << what;
    EXPECT_EQ(path.link, link) << what;
    EXPECT_EQ(path.box, shape) << what;
    EXPECT_LT(path.exact_queries, static_cast<int>(q.size()) * kJoints / 10) << what << ": too many exact queries";
  }
}

}  // namespace
}  // namespace bezga
