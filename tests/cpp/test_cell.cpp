// The cell (cell.hpp): shape validation, the point-cloud readers, the distance field's bound
// against FCL's exact distance, and the planners' verdicts and reported clearances with shapes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>

#include "bezga/analysis/executable.hpp"
#include "bezga/collision/cell.hpp"
#include "bezga/collision/point_cloud_file.hpp"
#include "bezga/collision/shapes.hpp"
#include "bezga/core/error.hpp"
#include "bezga/core/math.hpp"
#include "bezga/planning/roadmap.hpp"
#include "bezga/planning/scenario.hpp"
#include "bezga/planning/status.hpp"
#include "torus_mesh.hpp"

namespace bezga {
namespace {

using test::torus;

// Points on the surface of the box, `spacing` apart on each face.
std::shared_ptr<PointRows> box_surface(const Box& box, double spacing) {
  std::vector<Eigen::Vector3d> points;
  const Eigen::Vector3d size = box.max - box.min;
  Eigen::Vector3i steps;
  for (int a = 0; a < 3; ++a) steps[a] = std::max(1, static_cast<int>(std::ceil(size[a] / spacing)));
  for (int i = 0; i <= steps[0]; ++i)
    for (int j = 0; j <= steps[1]; ++j)
      for (int k = 0; k <= steps[2]; ++k) {
        const bool face = i == 0 || j == 0 || k == 0 || i == steps[0] || j == steps[1] || k == steps[2];
        if (!face) continue;
        points.push_back(box.min +
                         Eigen::Vector3d(size[0] * i / steps[0], size[1] * j / steps[1], size[2] * k / steps[2]));
      }
  auto out = std::make_shared<PointRows>(static_cast<Eigen::Index>(points.size()), 3);
  for (std::size_t i = 0; i < points.size(); ++i) out->row(static_cast<Eigen::Index>(i)) = points[i].transpose();
  return out;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "(no error)";
}

std::string temp_file(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

TEST(CellShapes, BadInputNamesTheFieldAndValue) {
  EXPECT_NE(message_of([] {
              validate(Shape{Sphere{Eigen::Vector3d::Zero(), 0.0}}, "s");
            }).find("sphere radius must be > 0"),
            std::string::npos);
  auto cloud = std::make_shared<PointRows>(3, 3);
  *cloud << 0, 0, 0, 1, 1, 1, 0, std::nan(""), 1;
  const std::string row = message_of([&] { validate(Shape{PointCloud{cloud, 0.01, "scan"}}, "shapes[1]"); });
  EXPECT_NE(row.find("shapes[1]: point cloud row 2 (0, nan, 1) is not finite"), std::string::npos) << row;
  auto mesh = torus(Eigen::Vector3d::Zero(), 0.3, 0.05, 8, 6);
  mesh->vertices[5].x() = std::nan("");
  const std::string vertex = message_of([&] { validate(Shape{MeshObstacle{mesh, "t"}}, "shapes[0]"); });
  EXPECT_NE(vertex.find("vertex 5 is not finite"), std::string::npos) << vertex;
  Cylinder c{Pose::Identity(), 0.1, -1.0};
  EXPECT_NE(message_of([&] { validate(Shape{c}, "s"); }).find("cylinder length must be > 0"), std::string::npos);
  EXPECT_NE(message_of([] { Cell({}, 0.02, 0.01); }).find("cell cap must be finite and above the resolution"),
            std::string::npos);
}

TEST(CellShapes, PointCloudFilesPlyAndPcd) {
  const std::string ply = temp_file("c.ply",
                                    "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                                    "property float z\nproperty uchar red\nend_header\n0 0.5 1 255\n2 3 4 0\n");
  const PointRows a = read_point_cloud_file(ply);
  ASSERT_EQ(a.rows(), 2);
  EXPECT_EQ(a(1, 2), 4.0);
  EXPECT_EQ(a(0, 1), 0.5);
  std::string binary =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty double x\nproperty double y\n"
      "property double z\nend_header\n";
  const double xyz[3] = {0.25, -1.5, 2.0};
  binary.append(reinterpret_cast<const char*>(xyz), sizeof xyz);
  const PointRows b = read_point_cloud_file(temp_file("b.ply", binary));
  EXPECT_EQ(b(0, 1), -1.5);
  const std::string pcd = temp_file("c.pcd",
                                    "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                                    "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n1 2 3\nnan 0 1\n");
  const std::string nan_row = message_of([&] { read_point_cloud_file(pcd); });
  EXPECT_NE(nan_row.find("c.pcd: row 1 (nan, 0, 1) is not finite"), std::string::npos) << nan_row;
  const std::string truncated =
      temp_file("t.ply",
                "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                "property float z\nend_header\n0 0 0\n");
  EXPECT_NE(message_of([&] { read_point_cloud_file(truncated); }).find("truncated at row 1 of 3"), std::string::npos);
  EXPECT_NE(message_of([&] { read_point_cloud_file(temp_file("x.txt", "hello\n")); }).find("not a PLY or PCD"),
            std::string::npos);
}

// The field's bound never exceeds the exact distance and stays within bound_slack() of it.
TEST(CellField, BoundAgreesWithFclWithinTheStatedSlack) {
  auto cloud = std::make_shared<PointRows>(200, 3);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  for (Eigen::Index i = 0; i < cloud->rows(); ++i) cloud->row(i) << 0.6 + u(rng), u(rng), 0.3 + u(rng);
  Pose axis = Pose::Identity();
  axis.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitX()).toRotationMatrix();
  axis.topRightCorner<3, 1>() = Eigen::Vector3d(-0.5, 0.3, 0.4);
  const Cell cell({Sphere{Eigen::Vector3d(0, 0.6, 0.5), 0.1}, Cylinder{axis, 0.08, 0.5},
                   MeshObstacle{torus(Eigen::Vector3d(0.0, -0.5, 0.4), 0.25, 0.06, 24, 12), "torus"},
                   PointCloud{cloud, 0.02, "scan"}},
                  0.02, 0.4);
  std::uniform_real_distribution<double> p(-1.0, 1.0);
  double worst_excess = 0;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d x(p(rng), p(rng), 0.5 + 0.5 * p(rng));
    const double exact = cell.point_distance(x).clearance;
    const double bound = cell.point_bound(x.data());
    ASSERT_LE(bound, std::min(exact, cell.cap()) + 1e-9) << x.transpose();
    worst_excess = std::max(worst_excess, std::min(exact, cell.cap()) - bound);
    ASSERT_LE(std::min(exact, cell.cap()) - bound, cell.bound_slack() + 1e-9) << x.transpose();
  }
  EXPECT_GT(worst_excess, 0.0);  // a bound, not the exact value
  // The arm: the capped bound never above the exact FCL clearance.
  const Robot robot = Robot::preset("paper-limited");
  std::uniform_real_distribution<double> q(-kPi, kPi);
  for (int i = 0; i < 300; ++i) {
    Vector6d angles;
    for (int j = 0; j < kJoints; ++j) angles[j] = q(rng);
    const ArmCapsules caps = arm_capsules(robot, angles);
    const double exact = cell.arm_clearance_exact(caps).clearance;
    EXPECT_LE(cell.arm_clearance_capped(caps, 0.2), std::min(exact, 0.2) + 1e-9);
    EXPECT_LE(cell.arm_clearance_bound(caps, nullptr).clearance, exact + 1e-9);
  }
}

// A point cloud sampled on a box's surface, spacing below its radius, gives the box's verdict.
TEST(CellRoadmap, PointCloudOfABoxSurfaceGivesTheBoxVerdict) {
  const Robot robot = Robot::preset("paper-limited");
  for (const Box& box :
       {Box::from_limits(0.12, 0.0, 0.52, 0.2, 0.1, 0.58),
        Box{Scenario{}.start - Eigen::Vector3d::Constant(0.06), Scenario{}.start + Eigen::Vector3d::Constant(0.06)}}) {
    Scenario with_box;
    with_box.obstacles = {box};
    Scenario with_cloud;
    with_cloud.cell = std::make_shared<Cell>(std::vector<Shape>{PointCloud{box_surface(box, 0.005), 0.01, "surface"}});
    const RoadmapResult a = plan_roadmap(robot, with_box), b = plan_roadmap(robot, with_cloud);
    EXPECT_EQ(a.code, b.code) << a.reason << "\n" << b.reason;
    EXPECT_EQ(a.solvable, b.solvable);
  }
}

// A path past a torus: the status reports the exact (FCL) mesh clearance, not the field's bound.
TEST(CellStatus, PathAroundAMeshReportsTheExactClearance) {
  const Robot robot = Robot::preset("paper-limited");
  Scenario s;
  const Eigen::Vector3d mid = 0.5 * (s.start + s.goal);
  s.cell = std::make_shared<Cell>(
      std::vector<Shape>{MeshObstacle{torus(mid + Eigen::Vector3d(0.0, 0.0, 0.25), 0.12, 0.03, 32, 16), "torus"}});
  s.safe_distance = 0.01;
  Points path(s.points, 3);
  for (int i = 0; i < s.points; ++i) {
    const double t = static_cast<double>(i) / (s.points - 1);
    path.row(i) = ((1 - t) * s.start + t * s.goal).transpose();
  }
  const PathCheck check = check_path(robot, s, path);
  ASSERT_GE(check.best_branch, 0);
  ASSERT_GE(check.clearance_box, 0);
  // The exact minimum over the stretch, measured here with the cell's FCL structure.
  double exact = std::numeric_limits<double>::infinity(), bound = exact;
  const ExecutableReport report = analyse_executable(robot, path, orientation_path(s), {});
  for (int i = report.first; i <= report.last; ++i) {
    const Vector6d q = report.joint_angles.row(i).transpose();
    const ArmCapsules caps = arm_capsules(robot, q);
    const Eigen::Vector3d tool = path.row(i).transpose();
    exact = std::min({exact, s.cell->arm_clearance_exact(caps).clearance, s.cell->point_distance(tool).clearance});
    bound = std::min(bound, s.cell->arm_clearance_bound(caps, &tool).clearance);
  }
  EXPECT_NEAR(check.clearance, exact, 1e-9);
  EXPECT_LT(bound, exact - 1e-4) << "the field's bound and the mesh distance differ";
  if (check.clearance < s.safe_distance)
    EXPECT_NE(check.reason.find("mesh 0 ('torus')"), std::string::npos) << check.reason;
}

}  // namespace
}  // namespace bezga
