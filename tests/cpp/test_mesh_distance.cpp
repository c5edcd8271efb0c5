// Exact mesh distance and self-collision of the arm (collision/mesh_distance.hpp), its allowed
// pairs (kinematics/srdf.hpp) and both in the status, on the IRB 2400 with its own meshes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <tuple>
#include <vector>

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/distance.h>

#include "bezga/analysis/executable.hpp"
#include "bezga/collision/capsules.hpp"
#include "bezga/collision/cell.hpp"
#include "bezga/collision/mesh_distance.hpp"
#include "bezga/collision/point_cloud_file.hpp"
#include "bezga/core/error.hpp"
#include "bezga/kinematics/srdf.hpp"
#include "bezga/planning/scenario.hpp"
#include "bezga/planning/status.hpp"
#include "irb2400_meshes.hpp"
#include "torus_mesh.hpp"

namespace bezga {
namespace {

using test::irb2400_file;
using test::irb2400_with_meshes;

const std::string kSrdf = "abb_irb2400_moveit_config/config/abb_irb2400.srdf";

// Closest point of triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double denom = 1 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// The distance of a triangle to a box, brute force over feature pairs (the closest points of two
// convex polytopes lie on a vertex-face or edge-edge pair): the triangle's vertices and edges
// against the box in closed form, the box's corners against the triangle.
double triangle_box_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                             const Box& box) {
  double best = std::min({point_box_distance(box, a), point_box_distance(box, b), point_box_distance(box, c)});
  best = std::min(
      {best, segment_box_distance(box, a, b), segment_box_distance(box, b, c), segment_box_distance(box, c, a)});
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d p((corner & 1) ? box.max.x() : box.min.x(), (corner & 2) ? box.max.y() : box.min.y(),
                            (corner & 4) ? box.max.z() : box.min.z());
    best = std::min(best, (closest_on_triangle(p, a, b, c) - p).norm());
  }
  return best;
}

// The arm's mesh distance to the box at q, by brute force over every triangle of every link.
double brute_force_clearance(const Robot& robot, const Vector6d& q, const Box& box) {
  const std::array<Pose, kJoints + 1> frames = robot.frames(q);
  double best = std::numeric_limits<double>::infinity();
  for (int j = 0; j < kJoints; ++j) {
    const TriangleMesh& mesh = *robot.link_meshes()[j];
    std::vector<Eigen::Vector3d> world(mesh.vertices.size());
    for (std::size_t v = 0; v < world.size(); ++v)
      world[v] = frames[j + 1].topLeftCorner<3, 3>() * mesh.vertices[v] + frames[j + 1].topRightCorner<3, 1>();
    for (const Eigen::Vector3i& t : mesh.triangles)
      best = std::min(best, triangle_box_distance(world[t[0]], world[t[1]], world[t[2]], box));
  }
  return best;
}

// A box in front of the IRB 2400, clear of the arm at the test configurations.
const Box kBox = Box::from_limits(0.9, -0.3, 0.0, 1.3, 0.3, 0.4);

TEST(Irb2400Meshes, UrdfLinkFramesAreTheDhFramesCarriedByAConstant) {
  const Robot robot = irb2400_with_meshes();
  const std::array<Pose, kJoints + 1> zero_frames = robot.frames(Vector6d::Zero());
  const std::array<Pose, kJoints> zero_urdf = test::irb2400_urdf_link_frames(Vector6d::Zero());
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    Vector6d q;
    for (int j = 0; j < kJoints; ++j) q[j] = angle(rng);
    const std::array<Pose, kJoints + 1> frames = robot.frames(q);
    const std::array<Pose, kJoints> urdf = test::irb2400_urdf_link_frames(q);
    for (int j = 0; j < kJoints; ++j) {
      const Pose carried = frames[j + 1] * rigid_inverse(zero_frames[j + 1]) * zero_urdf[j];
      EXPECT_LT((carried - urdf[j]).cwiseAbs().maxCoeff(), 1e-12) << "link " << j + 1 << " trial " << trial;
    }
  }
}

TEST(MeshDistance, ClearanceEqualsBruteForceTriangleDistance) {
  const Robot robot = irb2400_with_meshes();
  const ArmMeshModel model(robot);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> angle(-0.8, 0.8);
  for (int trial = 0; trial < 6; ++trial) {
    Vector6d q;
    for (int j = 0; j < kJoints; ++j) q[j] = angle(rng);
    const ArmClearance exact = model.clearance(q, {kBox});
    const double reference = brute_force_clearance(robot, q, kBox);
    ASSERT_GT(reference, 0) << "trial " << trial;
    EXPECT_NEAR(exact.clearance, reference, 1e-6) << "trial " << trial;
    EXPECT_EQ(exact.box, 0);
  }
}

TEST(MeshDistance, MeshThroughABoxGivesZero) {
  const Robot robot = irb2400_with_meshes();
  const Vector6d q = Vector6d::Zero();
  const Eigen::Vector3d wrist = robot.frames(q)[4].topRightCorner<3, 1>();
  const Box through{wrist - Eigen::Vector3d::Constant(0.05), wrist + Eigen::Vector3d::Constant(0.05)};
  EXPECT_EQ(ArmMeshModel(robot).clearance(q, {through}).clearance, 0.0);
}

TEST(MeshDistance, WithoutMeshesTheLinksAreTheirCapsules) {
  const Robot robot = Robot::preset("paper-limited");
  const ArmMeshModel model(robot);
  EXPECT_FALSE(model.has_any_mesh());
  EXPECT_TRUE(model.checked_pairs().empty());
  const Box box = Box::from_limits(0.2, 0.3, 0.3, 0.4, 0.5, 0.6);
  const Vector6d q = (Vector6d() << 0.3, -0.4, 0.5, 0.1, 0.7, 0.0).finished();
  std::array<bool, kArmParts> links_only{};
  links_only[kToolPart] = true;
  const ArmClearance capsules = arm_clearance_fcl(arm_capsules(robot, q), {box});
  const ArmClearance exact = model.clearance(q, {box}, links_only);
  EXPECT_EQ(exact.clearance, capsules.clearance);
  EXPECT_EQ(exact.link, capsules.link);
  // The tool point counts when not left out.
  const Eigen::Vector3d tcp = robot.fk(q).topRightCorner<3, 1>();
  EXPECT_EQ(model.clearance(q, {box}).clearance, std::min(capsules.clearance, point_box_distance_fcl(box, tcp)));
}

TEST(MeshDistance, BatchIsTheSingleAnswerWhateverTheThreads) {
  const Robot robot = irb2400_with_meshes();
  const ArmMeshModel model(robot);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> angle(-1.5, 1.5);
  const std::size_t n = 2 * kParallelConfigurations;
  std::vector<double> q(n * kJoints);
  for (double& v : q) v = angle(rng);
  std::vector<double> clearance(n);
  std::vector<std::uint8_t> collides(n);
  clearance_batch(model, q.data(), n, {kBox}, nullptr, clearance.data());
  self_collision_batch(model, q.data(), n, collides.data());
  for (std::size_t i = 0; i < n; ++i) {
    const Vector6d qi = Eigen::Map<const Vector6d>(q.data() + kJoints * i);
    EXPECT_EQ(clearance[i], model.clearance(qi, {kBox}).clearance);
    EXPECT_EQ(collides[i] != 0, model.self_contact(qi).collides());
  }
}

// Joint 3 beyond its upper limit (1.1345 rad): the forearm folded back onto the upper arm.
const Vector6d kFolded = (Vector6d() << 0, 0, 1.4, 0, 0, 0).finished();

TEST(SelfCollision, TheFoldedArmTouchesTheUpperArm) {
  const ArmMeshModel model(irb2400_with_meshes());
  EXPECT_TRUE(model.in_contact(kFolded, 1, 3));  // link 2 and link 4
  EXPECT_FALSE(model.in_contact(Vector6d::Zero(), 1, 3));
  const SelfContact contact = model.self_contact(kFolded);
  ASSERT_TRUE(contact.collides());
  EXPECT_EQ(contact.first, 1);
  EXPECT_EQ(contact.second, 3);
  EXPECT_EQ(part_name(contact.first), "link 2");
}

TEST(SelfCollision, TheSrdfsDisabledPairsAreNotChecked) {
  const Robot robot = irb2400_with_meshes(irb2400_file(kSrdf));
  const AllowedCollisions& allowed = robot.allowed_collisions();
  EXPECT_TRUE(allowed[1][3] && allowed[3][1]);  // link_2 - link_4: "Never"
  EXPECT_TRUE(allowed[3][5]);                   // link_4 - link_6: "Default"
  EXPECT_FALSE(allowed[0][3]);                  // link_1 - link_4: not in the SRDF
  const ArmMeshModel model(robot);
  ASSERT_EQ(model.checked_pairs().size(), 3u);  // link 1 against links 4, 5, 6
  for (const SelfCollisionPair& p : model.checked_pairs()) EXPECT_EQ(p.first, 0);
  EXPECT_TRUE(model.in_contact(kFolded, 1, 3));          // the pair still touches ...
  EXPECT_FALSE(model.self_contact(kFolded).collides());  // ... and does not count
}

TEST(SelfCollision, SrdfErrorsNameTheFileAndTheLink) {
  UrdfOptions options;
  options.package_dirs = {irb2400_file("")};
  const Robot robot = Robot::from_urdf(irb2400_file("abb_irb2400_support/urdf/irb2400.urdf"), options);
  const std::string path = ::testing::TempDir() + "bezga_other.srdf";
  std::ofstream(path) << "<robot name=\"x\">\n<disable_collisions link1=\"link_1\" link2=\"wrist\"/>\n</robot>\n";
  try {
    allowed_collisions_from_srdf(path, robot.link_names());
    FAIL() << "an unknown link was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("line 2: link2 'wrist' is no link of the robot"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }
  EXPECT_THROW(allowed_collisions_from_srdf(path + ".missing", robot.link_names()), InvalidArgument);
  EXPECT_THROW(allowed_collisions_from_srdf(irb2400_file(kSrdf), Robot::preset("paper").link_names()), InvalidArgument);
}

TEST(SelfCollision, SampledPairsAreSeededAndHoldTheAdjacentOnes) {
  const Robot robot = irb2400_with_meshes();
  const AllowedCollisions a = sample_allowed_collisions(robot, 300, 9);
  EXPECT_EQ(a, sample_allowed_collisions(robot, 300, 9));
  for (int j = 0; j + 1 < kJoints; ++j) EXPECT_TRUE(a[j][j + 1]);
  EXPECT_TRUE(a[3][5]);  // link 4 - link 6 touch in every configuration: allowed, as the SRDF's "Default"
  EXPECT_THROW(sample_allowed_collisions(robot, 0), InvalidArgument);
}

// A short straight path in front of the arm, tool pointing down, and the status of it.
Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> short_path() {
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> path(30, 3);
  for (int i = 0; i < 30; ++i) path.row(i) << 0.9, 0.2 - 0.4 * i / 29.0, 1.1;
  return path;
}

Scenario path_scenario(std::vector<Box> boxes) {
  Scenario s;
  s.start = Eigen::Vector3d(0.9, 0.2, 1.1);
  s.goal = Eigen::Vector3d(0.9, -0.2, 1.1);
  s.rpy = Eigen::Vector3d(0, kPi / 2, 0);
  s.points = 30;
  s.obstacles = std::move(boxes);
  return s;
}

TEST(SelfCollisionStatus, APathThatSelfCollidesIsNotExecutableAndTheReasonNamesThePair) {
  const Robot robot = irb2400_with_meshes();  // no allowed pairs: link 4 and link 6 touch everywhere
  const PathCheck check = check_path(robot, path_scenario({}), short_path());
  EXPECT_EQ(check.status, Status::not_found);
  EXPECT_EQ(check.self_collision_index, check.first);
  EXPECT_EQ(check.self_collision_first, 3);
  EXPECT_EQ(check.self_collision_second, 5);
  EXPECT_NE(check.reason.find("link 4 collides with link 6 at point 0 (self-collision)"), std::string::npos)
      << check.reason;
  const PathCheck allowed = check_path(irb2400_with_meshes(irb2400_file(kSrdf)), path_scenario({}), short_path());
  EXPECT_EQ(allowed.self_collision_index, -1);
  EXPECT_EQ(allowed.reason.find("self-collision"), std::string::npos) << allowed.reason;
}

TEST(SelfCollisionStatus, TheFinalCheckMeasuresTheMeshesExactlyAndSaysTheCapsulesBeside) {
  const Robot robot = irb2400_with_meshes(irb2400_file(kSrdf));
  const Box below = Box::from_limits(0.6, -0.5, 0.0, 1.2, 0.5, 0.75);
  const Scenario scenario = path_scenario({below});
  const ExecutableReport report = analyse_executable(robot, short_path(), orientation_path(scenario), {below});
  ASSERT_TRUE(report.executable);
  double reference = std::numeric_limits<double>::infinity();
  for (int i = report.first; i <= report.last; i += 1) {
    const Vector6d q = report.joint_angles.row(i).transpose();
    const double brute = brute_force_clearance(robot, q, below);
    EXPECT_NEAR(report.clearance[i], brute, 1e-6) << "point " << i;
    reference = std::min(reference, brute);
  }
  EXPECT_NEAR(report.arm_clearance, reference, 1e-6);
  const PathCheck check = decide_status(robot, scenario, short_path(), report);
  EXPECT_NEAR(check.clearance, std::min(reference, check.tool_clearance), 1e-6);
  EXPECT_NE(check.capsule_clearance, check.clearance);  // the D-H capsules say another number
}

// --- the meshes against the cell's shapes -------------------------------------------------------

// Link j's mesh (or the tool's, j = kToolPart) at q in world coordinates.
TriangleMesh world_mesh(const Robot& robot, const Vector6d& q, int j) {
  const std::array<Pose, kJoints + 1> frames = robot.frames(q);
  const Pose pose = j == kToolPart ? Pose(frames[kJoints] * robot.flange()) : frames[j + 1];
  TriangleMesh mesh = j == kToolPart ? *robot.tool_mesh() : *robot.link_meshes()[j];
  for (Eigen::Vector3d& v : mesh.vertices) v = pose.topLeftCorner<3, 3>() * v + pose.topRightCorner<3, 1>();
  return mesh;
}

// A point `gap` beyond link j's mesh at q along `direction` (unit): from its farthest vertex.
Eigen::Vector3d beyond_link(const Robot& robot, const Vector6d& q, int j, const Eigen::Vector3d& direction,
                            double gap) {
  const TriangleMesh mesh = world_mesh(robot, q, j);
  Eigen::Vector3d far = mesh.vertices.front();
  for (const Eigen::Vector3d& v : mesh.vertices)
    if (v.dot(direction) > far.dot(direction)) far = v;
  return far + gap * direction;
}

// The smallest distance from the point to the arm's meshes, by brute force over every triangle,
// and the link it comes from.
std::pair<double, int> brute_force_point_distance(const Robot& robot, const Vector6d& q, const Eigen::Vector3d& p) {
  std::pair<double, int> best{std::numeric_limits<double>::infinity(), -1};
  for (int j = 0; j < kJoints; ++j) {
    const TriangleMesh mesh = world_mesh(robot, q, j);
    for (const Eigen::Vector3i& t : mesh.triangles) {
      const Eigen::Vector3d &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
      const double d = (closest_on_triangle(p, a, b, c) - p).norm();
      if (d < best.first) best = {d, j};
    }
  }
  return best;
}

fcl::BVHModel<fcl::OBBRSSd> fcl_model(const TriangleMesh& mesh) {
  fcl::BVHModel<fcl::OBBRSSd> model;
  std::vector<fcl::Triangle> triangles;
  for (const Eigen::Vector3i& t : mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);
  model.beginModel();
  model.addSubModel(mesh.vertices, triangles);
  model.endModel();
  return model;
}

// FCL's mesh-to-mesh distance from the arm's meshes (world coordinates, built here) to the
// obstacle mesh, and the link it comes from.
std::pair<double, int> fcl_mesh_to_mesh(const Robot& robot, const Vector6d& q, const TriangleMesh& obstacle) {
  const fcl::BVHModel<fcl::OBBRSSd> other = fcl_model(obstacle);
  std::pair<double, int> best{std::numeric_limits<double>::infinity(), -1};
  for (int j = 0; j < kJoints; ++j) {
    const fcl::BVHModel<fcl::OBBRSSd> link = fcl_model(world_mesh(robot, q, j));
    fcl::DistanceRequestd request;
    fcl::DistanceResultd result;
    const double d =
        fcl::distance(&link, fcl::Transform3d::Identity(), &other, fcl::Transform3d::Identity(), request, result);
    if (d < best.first) best = {d, j};
  }
  return best;
}

const Vector6d kReach = (Vector6d() << 0.3, 0.2, -0.1, 0.4, 0.6, 0.2).finished();

// The capsules' exact clearance to the cell (what the final check said before the meshes).
double capsule_clearance(const Robot& robot, const Cell& cell, const Vector6d& q) {
  return cell.arm_clearance_exact(arm_capsules(robot, q)).clearance;
}

TEST(MeshDistanceCell, AMeshObstacleIsFclsMeshToMeshDistance) {
  const Robot robot = irb2400_with_meshes();
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  const auto ring = test::torus(beyond_link(robot, kReach, 2, up, 0.06), 0.08, 0.02, 32, 16);
  const Cell cell({MeshObstacle{ring, "torus"}});
  const ArmClearance exact = ArmMeshModel(robot).clearance(kReach, {}, &cell);
  const auto [reference, link] = fcl_mesh_to_mesh(robot, kReach, *ring);
  ASSERT_GT(reference, 0.01);
  EXPECT_NEAR(exact.clearance, reference, 1e-6);
  EXPECT_EQ(exact.link, link);
  EXPECT_EQ(exact.box, 0);  // shape 0, no boxes before it
  EXPECT_GT(std::abs(exact.clearance - capsule_clearance(robot, cell, kReach)), 1e-3);
  // Behind a box the shape's index comes after the boxes.
  const ArmClearance with_box = ArmMeshModel(robot).clearance(kReach, {kBox}, &cell);
  EXPECT_EQ(with_box.clearance, exact.clearance);
  EXPECT_EQ(with_box.box, 1);
}

TEST(MeshDistanceCell, ASphereAndAPointCloudAreTheirBruteForceDistance) {
  const Robot robot = irb2400_with_meshes();
  const Eigen::Vector3d side = Eigen::Vector3d(0.0, 1.0, 0.3).normalized();
  const Eigen::Vector3d centre = beyond_link(robot, kReach, 3, side, 0.07);
  const Cell sphere({Sphere{centre, 0.03}});
  const ArmClearance a = ArmMeshModel(robot).clearance(kReach, {}, &sphere);
  const auto [to_centre, link] = brute_force_point_distance(robot, kReach, centre);
  ASSERT_GT(to_centre - 0.03, 0.01);
  EXPECT_NEAR(a.clearance, to_centre - 0.03, 1e-6);
  EXPECT_EQ(a.link, link);
  EXPECT_GT(std::abs(a.clearance - capsule_clearance(robot, sphere, kReach)), 1e-3);

  auto points = std::make_shared<PointRows>(300, 3);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> spread(0.0, 0.02);
  const Eigen::Vector3d blob = beyond_link(robot, kReach, 1, -Eigen::Vector3d::UnitX(), 0.15);
  for (Eigen::Index i = 0; i < points->rows(); ++i)
    points->row(i) = (blob + Eigen::Vector3d(spread(rng), spread(rng), spread(rng))).transpose();
  const double radius = 0.01;
  const Cell cloud({PointCloud{points, radius, "blob"}});
  const ArmClearance b = ArmMeshModel(robot).clearance(kReach, {}, &cloud);
  double reference = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < points->rows(); ++i)
    reference = std::min(reference, brute_force_point_distance(robot, kReach, points->row(i).transpose()).first);
  reference -= radius;
  ASSERT_GT(reference, 0.005);
  EXPECT_NEAR(b.clearance, reference, 1e-6);
  EXPECT_GT(std::abs(b.clearance - capsule_clearance(robot, cloud, kReach)), 1e-3);
}

// The fast search (bounds first, pairs skipped) gives the answer of measuring every pair.
TEST(MeshDistanceCell, TheBoundedSearchIsTheAllPairsAnswer) {
  Robot robot = irb2400_with_meshes();
  auto tool = std::make_shared<TriangleMesh>(*test::torus(Eigen::Vector3d(0, 0, 0.08), 0.04, 0.015, 12, 8));
  robot = robot.with_tool_mesh(tool);
  const std::vector<Box> boxes = {
      Box::from_limits(0.6, -0.4, 0.0, 1.0, 0.4, 0.5), Box::from_limits(-0.5, 0.7, 0.0, 0.5, 0.9, 1.6),
      Box::from_limits(-0.9, -0.3, 1.6, -0.5, 0.3, 2.0), Box::from_limits(0.3, -1.0, 0.8, 0.7, -0.7, 1.2)};
  auto points = std::make_shared<PointRows>(400, 3);
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(-0.15, 0.15);
  for (Eigen::Index i = 0; i < points->rows(); ++i) points->row(i) << 0.2 + u(rng), -0.7 + u(rng), 0.6 + u(rng);
  const std::vector<Shape> shapes = {
      Sphere{Eigen::Vector3d(0.7, 0.5, 1.3), 0.1},
      MeshObstacle{test::torus(Eigen::Vector3d(-0.6, -0.5, 1.0), 0.2, 0.05, 24, 12), "torus"},
      PointCloud{points, 0.02, "scan"}};
  const Cell cell(shapes);
  std::vector<std::unique_ptr<Cell>> single;
  for (const Shape& s : shapes) single.push_back(std::make_unique<Cell>(std::vector<Shape>{s}));
  const ArmMeshModel model(robot);
  const JointLimits& limits = robot.limits();
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int from_shapes = 0;
  for (int trial = 0; trial < 150; ++trial) {
    Vector6d q;
    for (int j = 0; j < kJoints; ++j) q[j] = limits.lower[j] + unit(rng) * (limits.upper[j] - limits.lower[j]);
    // Every pair on its own, in the order boxes, then shapes; part; index: the first smallest.
    std::tuple<double, int, int> all{std::numeric_limits<double>::infinity(), -1, -1};  // distance, part, obstacle
    for (int group = 0; group < 2; ++group)
      for (int part = 0; part < kArmParts; ++part) {
        std::array<bool, kArmParts> skip;
        skip.fill(true);
        skip[part] = false;
        const std::size_t count = group == 0 ? boxes.size() : shapes.size();
        for (std::size_t k = 0; k < count; ++k) {
          const ArmClearance c = group == 0 ? model.clearance(q, {boxes[k]}, nullptr, skip)
                                            : model.clearance(q, {}, single[k].get(), skip);
          const int obstacle = static_cast<int>(group == 0 ? k : boxes.size() + k);
          if (c.clearance < std::get<0>(all)) all = {c.clearance, part, obstacle};
        }
      }
    const ArmClearance fast = model.clearance(q, boxes, &cell);
    EXPECT_EQ(fast.clearance, std::get<0>(all)) << "trial " << trial;
    EXPECT_EQ(fast.link, std::get<1>(all)) << "trial " << trial;
    EXPECT_EQ(fast.box, std::get<2>(all)) << "trial " << trial;
    // Box-only: the answer of today's all-pairs loop over the boxes.
    std::tuple<double, int, int> boxes_only{std::numeric_limits<double>::infinity(), -1, -1};
    for (int part = 0; part < kArmParts; ++part)
      for (std::size_t k = 0; k < boxes.size(); ++k) {
        std::array<bool, kArmParts> skip;
        skip.fill(true);
        skip[part] = false;
        const double d = model.clearance(q, {boxes[k]}, skip).clearance;
        if (d < std::get<0>(boxes_only)) boxes_only = {d, part, static_cast<int>(k)};
      }
    const ArmClearance box_fast = model.clearance(q, boxes);
    EXPECT_EQ(box_fast.clearance, std::get<0>(boxes_only)) << "trial " << trial;
    EXPECT_EQ(box_fast.link, std::get<1>(boxes_only)) << "trial " << trial;
    EXPECT_EQ(box_fast.box, std::get<2>(boxes_only)) << "trial " << trial;
    from_shapes += fast.box >= static_cast<int>(boxes.size());
  }
  EXPECT_GT(from_shapes, 0);  // the shapes were the closest in some configurations
}

// A path past a torus above the forearm: the status's clearance is FCL's mesh-to-mesh distance,
// not the fitted capsules' one, and the reason names the link and the mesh.
TEST(MeshDistanceCell, APathPastAMeshReportsTheMeshClearance) {
  const Robot robot = irb2400_with_meshes(irb2400_file(kSrdf));
  Scenario scenario = path_scenario({});
  const ExecutableReport free = analyse_executable(robot, short_path(), orientation_path(scenario), {});
  ASSERT_TRUE(free.executable);
  const Vector6d middle = free.joint_angles.row((free.first + free.last) / 2).transpose();
  const auto ring = test::torus(beyond_link(robot, middle, 2, Eigen::Vector3d::UnitZ(), 0.05), 0.08, 0.02, 32, 16);
  scenario.cell = std::make_shared<Cell>(std::vector<Shape>{MeshObstacle{ring, "torus"}});
  scenario.safe_distance = 0.005;
  const PathCheck check = check_path(robot, scenario, short_path());
  ASSERT_EQ(check.first, free.first);
  double reference = std::numeric_limits<double>::infinity();
  int reference_link = -1, reference_point = -1;
  for (int i = free.first; i <= free.last; ++i) {
    const auto [d, link] = fcl_mesh_to_mesh(robot, free.joint_angles.row(i).transpose(), *ring);
    if (d < reference) reference = d, reference_link = link, reference_point = i;
  }
  ASSERT_GT(reference, 0.01);
  ASSERT_LT(reference, check.tool_clearance);
  EXPECT_NEAR(check.clearance, reference, 1e-6);
  EXPECT_EQ(check.clearance_link, reference_link);
  EXPECT_EQ(check.clearance_index, reference_point);
  EXPECT_EQ(check.clearance_box, 0);
  EXPECT_GT(check.clearance - check.capsule_clearance, 1e-3);  // the capsules hold the mesh: closer
  EXPECT_EQ(check.status, Status::executable) << check.reason;
  EXPECT_NE(check.reason.find("(mesh; fitted capsules"), std::string::npos) << check.reason;
  // Too close for a larger safe distance: the reason names the link, the point and the mesh.
  scenario.safe_distance = reference + 0.01;
  const PathCheck near = check_path(robot, scenario, short_path());
  EXPECT_EQ(near.status, Status::not_found);
  EXPECT_NE(near.reason.find(part_name(reference_link) + " at point " + std::to_string(reference_point) +
                             ") to mesh 0 ('torus')"),
            std::string::npos)
      << near.reason;
}

}  // namespace
}  // namespace bezga
