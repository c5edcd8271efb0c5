// Link capsules and their clearance: closed-form values on hand-made poses, FCL against a
// brute-force sampled distance, the fast hot-loop version against FCL.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "bezga/collision/capsules.hpp"
#include "bezga/core/error.hpp"

namespace bezga {
namespace {

// The smallest point-box distance over 4001 equally spaced points of the segment: at most
// |b - a| / 8000 above the true segment distance (the distance is 1-Lipschitz along it).
double sampled_segment_distance(const Box& box, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  double best = point_box_distance(box, a);
  for (int k = 1; k <= 4000; ++k) best = std::min(best, point_box_distance(box, a + (k / 4000.0) * (b - a)));
  return best;
}

Box random_box(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> centre(-0.5, 0.5), half(0.0, 0.25);
  Eigen::Vector3d c, h;
  for (int k = 0; k < 3; ++k) c[k] = centre(rng), h[k] = half(rng);
  if (rng() % 8 == 0) h[rng() % 3] = 0;  // flat boxes too
  return Box{c - h, c + h};
}

Eigen::Vector3d random_point(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-0.8, 0.8);
  return {u(rng), u(rng), u(rng)};
}

TEST(Capsules, SegmentBoxDistanceMatchesDenseSampling) {
  std::mt19937_64 rng(5);
  int touching = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Box box = random_box(rng);
    Eigen::Vector3d a = random_point(rng), b = random_point(rng);
    if (trial % 10 == 0) b = a;                               // a point
    if (trial % 10 == 1) b = a + Eigen::Vector3d(0.3, 0, 0);  // axis-parallel
    const double exact = segment_box_distance(box, a, b), sampled = sampled_segment_distance(box, a, b);
    ASSERT_LE(exact, sampled + 1e-12) << "trial " << trial;
    ASSERT_GE(exact, sampled - (b - a).norm() / 8000 - 1e-12) << "trial " << trial;
    touching += exact == 0;
  }
  EXPECT_GT(touching, 4);  // some segments cross their box
}

TEST(Capsules, FclCapsuleClearanceMatchesDenseSampling) {
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> radius(0.0, 0.1);
  int penetrating = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Box box = random_box(rng);
    Capsule c{random_point(rng), random_point(rng), trial % 7 == 0 ? 0.0 : radius(rng), 0};
    if (trial % 9 == 0) c.b = c.a;  // a sphere
    const double fcl = capsule_box_clearance_fcl(box, c);
    const double sampled = sampled_segment_distance(box, c.a, c.b) - c.radius;
    ASSERT_NEAR(fcl, sampled, 2e-6 + (c.b - c.a).norm() / 8000) << "trial " << trial;
    penetrating += fcl < 0;
  }
  EXPECT_GT(penetrating, 10);
}

// Paper arm, q = 0 (standard D-H by hand): o0 = 0, o1 = (0.1, 0, 0.37), o2 = (0.4, 0, 0.37),
// o3 = (0.51136, 0, 0.37) with z3 = -z0, o4 = o5 = (0.51136, 0, 0.07), z5 = -z0,
// o6 = (0.51136, 0, -0.035).
TEST(Capsules, PaperArmAtZeroHasTheHandComputedPieces) {
  const Robot robot = Robot::preset("paper");
  const ArmCapsules caps = arm_capsules(robot, Vector6d::Zero());
  const Eigen::Vector3d pieces[][2] = {{{0, 0, 0}, {0, 0, 0.37}},
                                       {{0, 0, 0.37}, {0.1, 0, 0.37}},               // link 1: d1 then a1
                                       {{0.1, 0, 0.37}, {0.4, 0, 0.37}},             // link 2: a2
                                       {{0.4, 0, 0.37}, {0.51136, 0, 0.37}},         // link 3: a3
                                       {{0.51136, 0, 0.37}, {0.51136, 0, 0.07}},     // link 4: d4
                                       {{0.51136, 0, 0.07}, {0.51136, 0, 0.07}},     // link 5: a sphere
                                       {{0.51136, 0, 0.07}, {0.51136, 0, -0.035}}};  // link 6: d6
  const int links[] = {0, 0, 1, 2, 3, 4, 5};
  ASSERT_EQ(caps.count, 7);
  for (int k = 0; k < 7; ++k) {
    EXPECT_LT((caps.capsule[k].a - pieces[k][0]).norm(), 1e-12) << k;
    EXPECT_LT((caps.capsule[k].b - pieces[k][1]).norm(), 1e-12) << k;
    EXPECT_EQ(caps.capsule[k].link, links[k]);
    EXPECT_EQ(caps.capsule[k].radius, robot.link_radii()[links[k]]);
  }
}

TEST(Capsules, ClearanceOfHandMadePosesHasClosedFormValues) {
  const Robot robot = Robot::preset("paper");  // radii 0.08 0.07 0.06 0.05 0.04 0.03
  const ArmCapsules caps = arm_capsules(robot, Vector6d::Zero());
  // A wall at x >= 0.6: links 3, 4, 5 and 6 all reach x = 0.51136; link 3 is the thickest.
  const std::vector<Box> wall = {Box::from_limits(0.6, -1, -1, 0.7, 1, 1)};
  const ArmClearance c = arm_clearance_fcl(caps, wall);
  EXPECT_NEAR(c.clearance, 0.6 - 0.51136 - 0.06, 1e-6);
  EXPECT_EQ(c.link, 2);
  EXPECT_EQ(c.box, 0);
  EXPECT_NEAR(arm_clearance_capped(caps, wall), 0.6 - 0.51136 - 0.06, 1e-12);
  EXPECT_EQ(arm_clearance_capped(caps, wall, 0.01), 0.01);  // capped

  // A box around the elbow o3: links 3 and 4 enter it (depth = their radius), link 2 ends
  // 0.05 short of it with radius 0.07.
  const std::vector<Box> elbow = {Box::from_limits(0.45, -0.1, 0.3, 0.55, 0.1, 0.4), wall[0]};
  const ArmClearance e = arm_clearance_fcl(caps, elbow);
  EXPECT_NEAR(e.clearance, -0.06, 1e-9);
  EXPECT_EQ(e.link, 2);
  EXPECT_EQ(e.box, 0);
  EXPECT_NEAR(arm_clearance_capped(caps, elbow), -0.06, 1e-12);

  // Zero radii: the bare polyline; no boxes: infinity.
  const Robot thin = robot.with_link_radii({0, 0, 0, 0, 0, 0});
  EXPECT_NEAR(arm_clearance_fcl(arm_capsules(thin, Vector6d::Zero()), wall).clearance, 0.6 - 0.51136, 1e-6);
  EXPECT_TRUE(std::isinf(arm_clearance_fcl(caps, {}).clearance));
  EXPECT_EQ(arm_clearance_fcl(caps, {}).link, -1);
  EXPECT_TRUE(std::isinf(arm_clearance_capped(caps, {})));
}

TEST(Capsules, FastClearanceAgreesWithFclOnRandomConfigurations) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(-3.1, 3.1);
  const Robot robot = Robot::preset("paper-limited");
  int skipped_cap = 0;
  for (int trial = 0; trial < 150; ++trial) {
    Vector6d q;
    for (int j = 0; j < kJoints; ++j) q[j] = angle(rng);
    const std::vector<Box> boxes = {random_box(rng), random_box(rng), random_box(rng)};
    const ArmCapsules caps = arm_capsules(robot, q);
    const double fcl = arm_clearance_fcl(caps, boxes).clearance;
    ASSERT_NEAR(arm_clearance_capped(caps, boxes), fcl, 2e-6) << "trial " << trial;
    const double capped = arm_clearance_capped(caps, boxes, 0.05);
    ASSERT_NEAR(capped, std::min(fcl, 0.05), 2e-6) << "trial " << trial;
    skipped_cap += fcl > 0.05;
  }
  EXPECT_GT(skipped_cap, 10);  // the cap mattered in some trials
}

TEST(Capsules, TheBatchModelGivesTheSamePieces) {
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> angle(-3.1, 3.1);
  DHTable dh = Robot::preset("paper").dh();
  dh.offset = {0.3, -1.2, 0.1, 0.2, -0.2, 0.5};
  dh.d[1] = 0.05;  // a lateral offset: link 2 gets a z piece too
  for (const Robot& robot :
       {Robot::preset("paper-limited"),
        Robot(dh, Robot::preset("paper").limits()).with_link_radii({0.1, 0.2, 0.3, 0.4, 0.5, 0.6})}) {
    const ArmCapsuleModel model(robot);
    for (int trial = 0; trial < 50; ++trial) {
      Vector6d q;
      for (int j = 0; j < kJoints; ++j) q[j] = angle(rng);
      const ArmCapsules want = arm_capsules(robot, q), got = model.at(q);
      ASSERT_EQ(got.count, want.count);
      for (int k = 0; k < got.count; ++k) {
        EXPECT_LT((got.capsule[k].a - want.capsule[k].a).norm(), 1e-12);
        EXPECT_LT((got.capsule[k].b - want.capsule[k].b).norm(), 1e-12);
        EXPECT_EQ(got.capsule[k].radius, want.capsule[k].radius);
        EXPECT_EQ(got.capsule[k].link, want.capsule[k].link);
      }
    }
  }
}

TEST(Capsules, LinkRadiiAreValidated) {
  const Robot robot = Robot::preset("paper-limited");
  EXPECT_EQ(robot.link_radii()[0], 0.08);
  EXPECT_EQ(Robot(robot.dh(), robot.limits()).link_radii()[0], 0.0);  // a custom robot: lines
  try {
    robot.with_link_radii({0.1, 0.1, -0.01, 0.1, 0.1, 0.1});
    FAIL() << "a negative radius was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("robot.link_radii[2] (link 3)"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("-0.01"), std::string::npos) << e.what();
  }
  EXPECT_THROW(robot.with_link_radii({0.1, NAN, 0.1, 0.1, 0.1, 0.1}), InvalidArgument);
}

}  // namespace
}  // namespace bezga
