// Clearance and self-collision certified between samples (analysis/between_samples.hpp) and the
// motion bound it rests on (collision/motion_bound.hpp), on the IRB 2400 with its own meshes and
// the paper arm's capsules.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "bezga/analysis/between_samples.hpp"
#include "bezga/analysis/executable.hpp"
#include "bezga/collision/capsules.hpp"
#include "bezga/collision/mesh_distance.hpp"
#include "bezga/collision/motion_bound.hpp"
#include "bezga/core/error.hpp"
#include "bezga/planning/scenario.hpp"
#include "bezga/planning/status.hpp"
#include "irb2400_meshes.hpp"

namespace bezga {
namespace {

using test::irb2400_file;
using test::irb2400_with_meshes;

const char* const kBetweenSrdf = "abb_irb2400_moveit_config/config/abb_irb2400.srdf";

// Part k's vertices in the world at q (links: their meshes; the tool: its mesh).
std::vector<Eigen::Vector3d> part_vertices(const Robot& robot, const Vector6d& q, int part) {
  const std::array<Pose, kJoints + 1> frames = robot.frames(q);
  const bool tool = part == kToolPart;
  const Pose pose = tool ? Pose(frames[kJoints] * robot.flange()) : frames[part + 1];
  const TriangleMesh& mesh = tool ? *robot.tool_mesh() : *robot.link_meshes()[part];
  std::vector<Eigen::Vector3d> out;
  for (const Eigen::Vector3d& v : mesh.vertices)
    out.push_back(pose.topLeftCorner<3, 3>() * v + pose.topRightCorner<3, 1>());
  return out;
}

// A tool mesh: a box 6 x 6 x 20 cm along the flange's z axis, off the axis by 3 cm.
std::shared_ptr<const TriangleMesh> between_tool_mesh() {
  TriangleMesh mesh;
  for (int c = 0; c < 8; ++c)
    mesh.vertices.emplace_back((c & 1) ? 0.06 : 0.0, (c & 2) ? 0.03 : -0.03, (c & 4) ? 0.2 : 0.0);
  const int faces[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                            {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& f : faces) mesh.triangles.emplace_back(f[0], f[1], f[2]);
  return std::make_shared<const TriangleMesh>(std::move(mesh));
}

TEST(MotionBound, EveryMeshVertexMovesNoFartherThanTheBound) {
  const Robot robot = irb2400_with_meshes().with_tool_mesh(between_tool_mesh());
  const PartMotionBounds bounds = part_motion_bounds(robot);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> angle(-kPi, kPi), step(-0.4, 0.4);
  double tightest = 0;  // the largest displacement / bound seen: the bound is not vacuous
  for (int trial = 0; trial < 60; ++trial) {
    Vector6d q, dq;
    for (int j = 0; j < kJoints; ++j) q[j] = angle(rng), dq[j] = step(rng);
    for (int part = 0; part < kArmParts; ++part) {
      const double bound = bounds.motion(part, dq);
      const std::vector<Eigen::Vector3d> from = part_vertices(robot, q, part);
      for (double t : {0.25, 0.5, 1.0}) {
        const std::vector<Eigen::Vector3d> to = part_vertices(robot, q + t * dq, part);
        for (std::size_t v = 0; v < from.size(); ++v) {
          const double moved = (to[v] - from[v]).norm();
          ASSERT_LE(moved, t * bound + 1e-12) << "part " << part << " vertex " << v << " trial " << trial;
          tightest = std::max(tightest, moved / (t * bound));
        }
      }
    }
  }
  EXPECT_GT(tightest, 0.5);
}

TEST(MotionBound, APartMovesRelativeToAnotherOnlyByTheJointsBetweenThem) {
  const Robot robot = irb2400_with_meshes();
  const PartMotionBounds bounds = part_motion_bounds(robot);
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> angle(-kPi, kPi), step(-0.4, 0.4);
  for (int trial = 0; trial < 40; ++trial) {
    Vector6d q, dq;
    for (int j = 0; j < kJoints; ++j) q[j] = angle(rng), dq[j] = step(rng);
    const std::array<Pose, kJoints + 1> f0 = robot.frames(q), f1 = robot.frames(q + dq);
    for (int a = 0; a < kJoints; ++a)
      for (int b = a + 1; b < kJoints; ++b) {
        // b's vertices in a's frame, before and after.
        const Pose to_a0 = rigid_inverse(f0[a + 1]), to_a1 = rigid_inverse(f1[a + 1]);
        const std::vector<Eigen::Vector3d> v0 = part_vertices(robot, q, b), v1 = part_vertices(robot, q + dq, b);
        for (std::size_t v = 0; v < v0.size(); v += 7) {
          const Eigen::Vector3d p0 = to_a0.topLeftCorner<3, 3>() * v0[v] + to_a0.topRightCorner<3, 1>();
          const Eigen::Vector3d p1 = to_a1.topLeftCorner<3, 3>() * v1[v] + to_a1.topRightCorner<3, 1>();
          ASSERT_LE((p1 - p0).norm(), bounds.relative_motion(a, b, dq) + 1e-12) << a << " " << b;
        }
      }
  }
  Vector6d only_first = Vector6d::Zero();
  only_first[0] = 0.3;
  EXPECT_EQ(bounds.relative_motion(1, 3, only_first), 0.0);  // joint 1 turns links 2 and 4 together
  EXPECT_GT(bounds.motion(3, only_first), 0.0);
}

TEST(MotionBound, TheCapsulesOfAnArmWithoutMeshesAreBoundedToo) {
  const Robot robot = Robot::preset("paper");
  const PartMotionBounds bounds = part_motion_bounds(robot);
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> angle(-kPi, kPi), step(-0.5, 0.5);
  for (int trial = 0; trial < 200; ++trial) {
    Vector6d q, dq;
    for (int j = 0; j < kJoints; ++j) q[j] = angle(rng), dq[j] = step(rng);
    const ArmCapsules a = arm_capsules(robot, q), b = arm_capsules(robot, q + dq);
    ASSERT_EQ(a.count, b.count);
    for (int c = 0; c < a.count; ++c) {
      const double bound = bounds.motion(a.capsule[c].link, dq);
      EXPECT_LE((b.capsule[c].a - a.capsule[c].a).norm(), bound + 1e-12);
      EXPECT_LE((b.capsule[c].b - a.capsule[c].b).norm(), bound + 1e-12);
    }
  }
}

// Only the pair link 2 - link 4 checked: the forearm folding onto the upper arm.
Robot folding_arm() {
  AllowedCollisions allowed{};
  for (int a = 0; a < kArmParts; ++a)
    for (int b = 0; b < kArmParts; ++b) allowed[a][b] = a != b && !((a == 1 && b == 3) || (a == 3 && b == 1));
  return irb2400_with_meshes().with_allowed_collisions(allowed);
}

// Joint 3 from 0.9 to 3.3 rad: link 4 is in contact with link 2 from about 1.17 to 2.96 rad.
constexpr double kBetweenSwing = 2.4;

TEST(BetweenSamples, ALinkPassingThroughAnotherBetweenTwoSamplesIsFound) {
  const Robot robot = folding_arm();
  const ArmMeshModel model(robot);
  ASSERT_EQ(model.checked_pairs().size(), 1u);
  // Joint 3 swings the forearm through the upper arm and out the other side.
  const Vector6d before = (Vector6d() << 0, 0, 0.9, 0, 0, 0).finished();
  const Vector6d after = (Vector6d() << 0, 0, 0.9 + kBetweenSwing, 0, 0, 0).finished();
  ASSERT_FALSE(model.self_contact(before).collides());  // the samples alone: clear
  ASSERT_FALSE(model.self_contact(after).collides());
  ASSERT_TRUE(model.self_contact(0.5 * (before + after)).collides());
  const BetweenSamples b = certify_between_samples(robot, {before, after}, BetweenSamplesInput{});
  EXPECT_TRUE(b.checked);
  EXPECT_EQ(b.self_failure, CertificateFailure::violated);
  EXPECT_EQ(b.self_index, 0);
  EXPECT_EQ(b.self_first, 1);
  EXPECT_EQ(b.self_second, 3);
  EXPECT_EQ(b.self_found, 0.0);
  EXPECT_EQ(b.bisected_segments, 1);
  // Sampled densely enough, the same swing short of the upper arm is certified.
  std::vector<Vector6d> short_of;
  for (int i = 0; i <= 10; ++i) short_of.push_back(before - 0.05 * i * Vector6d::Unit(2));
  const BetweenSamples clear = certify_between_samples(robot, short_of, BetweenSamplesInput{});
  EXPECT_EQ(clear.self_index, -1);
  EXPECT_GT(clear.self_distance_bound, 0.0);
}

// A slab 4 mm thick, 30 cm square, across the path of the arm as joint 1 turns from -a to a.
TEST(BetweenSamples, AnArmSweepingThroughAThinBoxBetweenTwoSamplesIsFound) {
  for (const bool meshes : {false, true}) {
    SCOPED_TRACE(meshes ? "meshes" : "capsules");
    const Robot robot = meshes ? irb2400_with_meshes(irb2400_file(kBetweenSrdf)) : Robot::preset("paper");
    const ArmMeshModel model(robot);
    const Vector6d middle = (Vector6d() << 0, -0.3, 0.2, 0, 0.5, 0).finished();
    // A point on the arm at joint 1 = 0: the paper arm's elbow, the IRB 2400's wrist centre (inside
    // its wrist housing, well away from the base).
    const Eigen::Vector3d elbow = robot.frames(middle)[meshes ? 5 : 3].topRightCorner<3, 1>();
    const Box slab =
        Box::from_limits(elbow.x() - 0.15, -0.002, elbow.z() - 0.15, elbow.x() + 0.15, 0.002, elbow.z() + 0.15);
    const std::vector<Box> boxes = {slab};
    const Vector6d turn = 0.8 * Vector6d::Unit(0);
    const std::vector<Vector6d> q = {middle - turn, middle + turn};
    for (const Vector6d& end : q) ASSERT_GT(model.clearance(end, boxes).clearance, 0.01);  // the samples: clear
    std::array<bool, kArmParts> links_only{};
    links_only[kToolPart] = true;  // a link crosses the slab, not (only) the tool point
    ASSERT_LE(model.clearance(middle, boxes, links_only).clearance, 0.0);
    BetweenSamplesInput input;
    input.boxes = &boxes;
    const BetweenSamples b = certify_between_samples(robot, q, input);
    EXPECT_EQ(b.clearance_failure, CertificateFailure::violated);
    EXPECT_EQ(b.clearance_index, 0);
    EXPECT_EQ(b.clearance_box, 0);
    EXPECT_LT(b.clearance_found, 0.0 + 1e-12);
    EXPECT_GE(b.clearance_part, 0);
    // The same turn on one side of the slab only is certified, with a positive bound.
    const std::vector<Vector6d> aside = {middle + turn, middle + 0.5 * turn};
    const BetweenSamples ok = certify_between_samples(robot, aside, input);
    EXPECT_EQ(ok.clearance_index, -1);
    EXPECT_GE(ok.clearance_bound, 0.0);
  }
}

// The tool point of an arm without a tool mesh, 20 cm beyond the flange, clips a plate 4 mm thick
// and 6 cm square between two samples as joint 1 turns: every link and both samples stay clear.
TEST(BetweenSamples, AToolPointClippingAThinBoxBetweenTwoSamplesIsFound) {
  for (const bool meshes : {false, true}) {
    SCOPED_TRACE(meshes ? "meshes" : "capsules");
    const Robot bare = meshes ? irb2400_with_meshes(irb2400_file(kBetweenSrdf)) : Robot::preset("paper");
    Pose tool = Pose::Identity();
    tool(2, 3) = 0.2;
    const Robot robot = bare.with_tool(tool);
    const ArmMeshModel model(robot);
    ASSERT_FALSE(model.has_mesh(kToolPart));
    const Vector6d middle = (Vector6d() << 0, -0.3, 0.2, 0, 0.5, 0).finished();
    const Eigen::Vector3d tcp = robot.fk(middle).topRightCorner<3, 1>();
    const double y = tcp.y();
    const Box plate =
        Box::from_limits(tcp.x() - 0.03, y - 0.002, tcp.z() - 0.03, tcp.x() + 0.03, y + 0.002, tcp.z() + 0.03);
    const std::vector<Box> boxes = {Box::from_limits(3, 3, 0, 3.1, 3.1, 0.1), plate};  // the plate is box 1
    const Vector6d turn = 0.05 * Vector6d::Unit(0);
    const std::vector<Vector6d> q = {middle - turn, middle + turn};
    for (const Vector6d& end : q) ASSERT_GT(model.clearance(end, boxes).clearance, 0.01);  // the samples: clear
    std::array<bool, kArmParts> links_only{};
    links_only[kToolPart] = true;
    ASSERT_GT(model.clearance(middle, boxes, links_only).clearance, 0.05);  // the links never come near
    std::array<bool, kArmParts> tool_only;
    tool_only.fill(true);
    tool_only[kToolPart] = false;
    ASSERT_EQ(model.clearance(middle, boxes, tool_only).clearance, 0.0);  // the tool point is inside the plate
    BetweenSamplesInput input;
    input.boxes = &boxes;
    input.threshold = 0.005;
    const std::vector<double> links_lower = {model.clearance(q[0], boxes, links_only).clearance,
                                             model.clearance(q[1], boxes, links_only).clearance};
    input.lower = links_lower.data();  // the report's clearance holds the links only
    const BetweenSamples b = certify_between_samples(robot, q, input);
    EXPECT_EQ(b.clearance_failure, CertificateFailure::violated);
    EXPECT_EQ(b.clearance_index, 0);
    EXPECT_EQ(b.clearance_part, kToolPart);
    EXPECT_EQ(b.clearance_box, 1);
    EXPECT_LT(b.clearance_found, 0.005);
    EXPECT_EQ(b.bisected_segments, 1);
    // Beside the plate, out of the tool point's way, the same turn is certified, its bound the tool's.
    std::vector<Box> aside = boxes;
    aside[1] = Box::from_limits(tcp.x() - 0.03, y - 0.002, tcp.z() + 0.04, tcp.x() + 0.03, y + 0.002, tcp.z() + 0.1);
    input.boxes = &aside;
    const std::vector<double> aside_lower = {model.clearance(q[0], aside, links_only).clearance,
                                             model.clearance(q[1], aside, links_only).clearance};
    input.lower = aside_lower.data();
    const BetweenSamples ok = certify_between_samples(robot, q, input);
    EXPECT_EQ(ok.clearance_index, -1);
    EXPECT_GE(ok.clearance_bound, input.threshold);
    EXPECT_LE(ok.clearance_bound, model.clearance(middle, aside, tool_only).clearance);
  }
}

// A short straight path in front of the arm, tool pointing down (as in test_mesh_distance.cpp).
Points between_short_path() {
  Points path(30, 3);
  for (int i = 0; i < 30; ++i) path.row(i) << 0.9, 0.2 - 0.4 * i / 29.0, 1.1;
  return path;
}

TEST(BetweenSamples, ADensePathWithClearEndsIsCertifiedWithoutBisection) {
  const Robot robot = irb2400_with_meshes(irb2400_file(kBetweenSrdf));
  const Box below = Box::from_limits(0.6, -0.5, 0.0, 1.2, 0.5, 0.75);
  Scenario scenario;
  scenario.start = Eigen::Vector3d(0.9, 0.2, 1.1);
  scenario.goal = Eigen::Vector3d(0.9, -0.2, 1.1);
  scenario.rpy = Eigen::Vector3d(0, kPi / 2, 0);
  scenario.points = 30;
  scenario.obstacles = {below};
  ExecutableOptions options;
  options.certified_clearance = scenario.safe_distance;
  const ExecutableReport report =
      analyse_executable(robot, between_short_path(), orientation_path(scenario), {below}, options);
  ASSERT_TRUE(report.executable);
  const BetweenSamples& b = report.between;
  EXPECT_TRUE(b.checked);
  EXPECT_EQ(b.segments, 29);
  EXPECT_EQ(b.bisected_segments, 0);
  EXPECT_EQ(b.clearance_index, -1);
  EXPECT_EQ(b.self_index, -1);
  EXPECT_GE(b.clearance_bound, scenario.safe_distance);
  EXPECT_LE(b.clearance_bound, report.arm_clearance);
  EXPECT_GT(b.self_distance_bound, 0.0);
  EXPECT_LT(b.self_distance_bound, std::numeric_limits<double>::infinity());
  const PathCheck check = check_path(robot, scenario, between_short_path());
  EXPECT_EQ(check.status, Status::executable) << check.reason;
  // Off, nothing is certified and nothing else changes.
  options.certify_between_samples = false;
  const ExecutableReport off =
      analyse_executable(robot, between_short_path(), orientation_path(scenario), {below}, options);
  EXPECT_FALSE(off.between.checked);
  EXPECT_EQ(off.arm_clearance, report.arm_clearance);
  EXPECT_EQ(off.executable, report.executable);
}

TEST(BetweenSamples, TheThresholdMustBeFiniteAndNotNegative) {
  const Robot robot = Robot::preset("paper");
  Points path(2, 3);
  path << 0.3, 0.0, 0.5, 0.3, 0.01, 0.5;
  for (double bad : {-0.1, std::numeric_limits<double>::quiet_NaN()}) {
    ExecutableOptions options;
    options.certified_clearance = bad;
    try {
      analyse_executable(robot, path, OrientationPath(Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity()), {},
                         options);
      FAIL() << "accepted " << bad;
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find("certified_clearance"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace bezga
