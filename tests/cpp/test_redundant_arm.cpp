// Seven-joint arms (redundant_arm.hpp): the S-R-S presets' IK round trip at the arm angle, every
// branch reaching the pose at the requested angle, FK against KDL on the URDF's chain, the
// singular poses flagged, and the refusals in words.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>
#include <random>
#include <string>
#include <vector>

#include "bezga/core/error.hpp"
#include "bezga/core/math.hpp"
#include "bezga/kinematics/redundant_arm.hpp"
#include "bezga/kinematics/robot.hpp"
#include "test_support.hpp"

namespace bezga {
namespace {

const std::string kSevenUrdfDir = std::string(BEZGA_SOURCE_DIR) + "/tests/data/urdf/";

Vector7d random_seven(const RedundantArm& arm, std::mt19937_64& rng) {
  Vector7d q;
  for (int j = 0; j < kRedundantJoints; ++j)
    q[j] = std::uniform_real_distribution<double>(arm.limits().lower[j], arm.limits().upper[j])(rng);
  return q;
}

double seven_pose_error(const Pose& a, const Pose& b) { return (a - b).cwiseAbs().maxCoeff(); }

double angle_gap(double a, double b) { return std::abs(wrap_angle(a - b)); }

std::string seven_message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "";
}

class RedundantArmPresets : public ::testing::TestWithParam<std::string> {};

TEST_P(RedundantArmPresets, RoundTripAtTheArmAngleHasNoMiss) {
  const RedundantArm arm = RedundantArm::preset(GetParam());
  ASSERT_EQ(arm.redundancy_kind(), RedundancyKind::kArmAngle);
  std::mt19937_64 rng(25);
  int misses_first = 0, misses_any = 0, bad_branches = 0;
  double worst_first = 0, worst_branch = 0;
  constexpr int kSamples = testing_support::kRoundTripSamples;
  for (int i = 0; i < kSamples; ++i) {
    const Vector7d q = random_seven(arm, rng);
    const Pose pose = arm.fk(q);
    const double psi = arm.redundancy_of(q);
    const RedundantIkSolution from_reference = arm.ik(pose, q);
    const double first = (from_reference.q[0] - q).cwiseAbs().maxCoeff();
    worst_first = std::max(worst_first, first);
    if (!(first <= 1e-9 && from_reference.valid[0])) ++misses_first;
    const RedundantIkSolution at_value = arm.ik(pose, psi);
    bool found = false;
    for (int b = 0; b < kBranches; ++b) {
      if (!at_value.reachable[b]) continue;
      found = found || (at_value.valid[b] && (at_value.q[b] - q).cwiseAbs().maxCoeff() <= 1e-9);
      const double reach = seven_pose_error(arm.fk(at_value.q[b]), pose);
      worst_branch = std::max(worst_branch, reach);
      const bool on_angle = at_value.singular[b] != 0 || angle_gap(arm.redundancy_of(at_value.q[b]), psi) <= 1e-9;
      if (!(reach <= 1e-9 && on_angle)) ++bad_branches;
    }
    if (!found) ++misses_any;
  }
  EXPECT_EQ(misses_first, 0) << "worst first-row error " << worst_first;
  EXPECT_EQ(misses_any, 0);
  EXPECT_EQ(bad_branches, 0) << "worst pose error of a branch " << worst_branch;
}

TEST_P(RedundantArmPresets, FkMatchesKdlOnTheUrdfChain) {
  const std::string path = kSevenUrdfDir + GetParam() + ".urdf";
  const RedundantArm arm = RedundantArm::from_urdf(path);
  EXPECT_EQ(arm.redundancy_kind(), RedundancyKind::kArmAngle);
  KDL::Tree tree;
  ASSERT_TRUE(kdl_parser::treeFromFile(path, tree));
  KDL::Chain chain;
  ASSERT_TRUE(tree.getChain("link_0", "link_ee", chain));
  KDL::ChainFkSolverPos_recursive solver(chain);
  const RedundantArm preset = RedundantArm::preset(GetParam());
  std::mt19937_64 rng(7);
  double worst = 0, worst_preset = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vector7d q = random_seven(arm, rng);
    KDL::JntArray joints(kRedundantJoints);
    for (int j = 0; j < kRedundantJoints; ++j) joints(j) = q[j];
    KDL::Frame f;
    ASSERT_GE(solver.JntToCart(joints, f), 0);
    Pose expected = Pose::Identity();
    for (int r = 0; r < 3; ++r) {
      expected(r, 3) = f.p(r);
      for (int c = 0; c < 3; ++c) expected(r, c) = f.M(r, c);
    }
    worst = std::max(worst, seven_pose_error(arm.fk(q), expected));
    // The preset's flange is the URDF's link_7 frame moved 0.081 m along its axis: the same
    // controller angles give the URDF's link_ee pose (the URDF frames carry no rotation there).
    worst_preset = std::max(worst_preset, seven_pose_error(preset.fk(q), expected));
  }
  EXPECT_LE(worst, 1e-12);
  EXPECT_LE(worst_preset, 1e-12);
  for (int j = 0; j < kRedundantJoints; ++j) {
    EXPECT_DOUBLE_EQ(arm.limits().lower[j], preset.limits().lower[j]);
    EXPECT_NEAR(arm.max_velocity()[j], preset.max_velocity()[j], 1e-12);
  }
}

INSTANTIATE_TEST_SUITE_P(Iiwa, RedundantArmPresets, ::testing::Values("iiwa14", "iiwa7"));

TEST(RedundantArm, ArmAngleTurnsTheElbowAboutTheShoulderWristLine) {
  const RedundantArm arm = RedundantArm::preset("iiwa14");
  const Vector7d q = (Vector7d() << 0.3, 0.7, 0.0, -1.2, 0.4, 0.9, -0.2).finished();
  // With joint 3 at 0 the arm is in its reference plane: arm angle 0 (or pi when the reference
  // configuration reaches the wrist from the other side of axis 1).
  const double psi0 = arm.redundancy_of(q);
  EXPECT_NEAR(std::min(angle_gap(psi0, 0.0), angle_gap(psi0, kPi)), 0.0, 1e-12);
  const Pose pose = arm.fk(q);
  const auto frames_at = [&](const Vector7d& x) { return arm.frames(x); };
  for (double psi : {0.5, -1.0, 2.5}) {
    const RedundantIkSolution s = arm.ik(pose, psi);
    for (int b = 0; b < kBranches; ++b) {
      if (!s.reachable[b]) continue;
      const auto f = frames_at(s.q[b]);
      const Eigen::Vector3d shoulder = f[1].topRightCorner<3, 1>(), elbow = f[3].topRightCorner<3, 1>(),
                            wrist = f[5].topRightCorner<3, 1>();
      const auto f0 = frames_at(q);
      const Eigen::Vector3d elbow0 = f0[3].topRightCorner<3, 1>();
      // The same shoulder and wrist; the elbow turned by psi - psi0 (right-handed about S -> W)
      // from q's when the branch has q's elbow sign.
      EXPECT_LE((wrist - f0[5].topRightCorner<3, 1>()).norm(), 1e-12);
      if (std::sin(s.q[b][3]) * std::sin(q[3]) <= 0) continue;
      const Eigen::Vector3d u = (wrist - shoulder).normalized();
      const Eigen::Vector3d e0 = (elbow0 - shoulder) - (elbow0 - shoulder).dot(u) * u;
      const Eigen::Vector3d e1 = (elbow - shoulder) - (elbow - shoulder).dot(u) * u;
      EXPECT_NEAR(wrap_angle(std::atan2(u.dot(e0.cross(e1)), e0.dot(e1)) - (psi - psi0)), 0.0, 1e-9) << "branch " << b;
    }
  }
}

TEST(RedundantArm, SingularPosesAreFlaggedNeverNan) {
  const RedundantArm arm = RedundantArm::preset("iiwa14");
  // Straight up: the shoulder-wrist line on axis 1, the elbow stretched, axes 5 and 7 in line.
  const Vector7d zero = Vector7d::Zero();
  const RedundantIkSolution up = arm.ik(arm.fk(zero), zero);
  ASSERT_TRUE(up.reachable[0]);
  EXPECT_TRUE(up.singular[0] & kShoulderSingular);
  EXPECT_TRUE(up.singular[0] & kElbowSingular);
  EXPECT_TRUE(up.singular[0] & kWristSingular);
  EXPECT_LE(seven_pose_error(arm.fk(up.q[0]), arm.fk(zero)), 1e-9);
  // The elbow alone stretched.
  const Vector7d stretched = (Vector7d() << 0.2, 0.8, 0.3, 0.0, 0.5, 1.0, 0.1).finished();
  const RedundantIkSolution s = arm.ik(arm.fk(stretched), stretched);
  ASSERT_TRUE(s.reachable[0]);
  EXPECT_TRUE(s.singular[0] & kElbowSingular);
  EXPECT_FALSE(s.singular[0] & kShoulderSingular);
  EXPECT_LE((s.q[0] - stretched).cwiseAbs().maxCoeff(), 1e-6);
  for (int b = 0; b < kBranches; ++b)
    if (s.reachable[b]) EXPECT_TRUE(s.q[b].allFinite()) << "branch " << b;
  // The shoulder-wrist line on axis 1 with a bent elbow.
  const Vector7d folded = (Vector7d() << 0.4, 0.0, 0.0, 0.0, 0.0, 0.7, 0.3).finished();
  const RedundantIkSolution f = arm.ik(arm.fk(folded), folded);
  EXPECT_TRUE(f.singular[0] & kShoulderSingular);
  EXPECT_LE(seven_pose_error(arm.fk(f.q[0]), arm.fk(folded)), 1e-9);
  // Out of reach: no branch, no NaN flags.
  Pose far = Pose::Identity();
  far(0, 3) = 3.0;
  const RedundantIkSolution none = arm.ik(far, 0.0);
  for (int b = 0; b < kBranches; ++b) EXPECT_FALSE(none.reachable[b] || none.valid[b]);
}

TEST(RedundantArm, RefusesBadInputInWords) {
  const RedundantArm arm = RedundantArm::preset("iiwa7");
  Pose bad = arm.fk(Vector7d::Zero());
  bad(0, 0) = std::nan("");
  EXPECT_NE(seven_message_of([&] { arm.ik(bad, 0.0); }).find("T"), std::string::npos);
  EXPECT_NE(seven_message_of([&] { arm.ik(arm.fk(Vector7d::Zero()), std::nan("")); }).find("redundancy must be finite"),
            std::string::npos);
  Vector7d ref = Vector7d::Zero();
  ref[2] = INFINITY;
  EXPECT_NE(seven_message_of([&] { arm.ik(arm.fk(Vector7d::Zero()), ref); }).find("reference[2] must be finite"),
            std::string::npos);
  EXPECT_NE(seven_message_of([] { RedundantArm::preset("iiwa"); }).find("known: iiwa14, iiwa7"), std::string::npos);
  // A table in no kind: an offset elbow and an offset shoulder.
  DHTable7 dh;
  dh.alpha = {-kPi / 2, kPi / 2, kPi / 2, -kPi / 2, -kPi / 2, kPi / 2, 0};
  dh.d = {0.36, 0.05, 0.42, 0, 0.4, 0, 0.126};
  JointLimits7 limits;
  limits.lower.fill(-3);
  limits.upper.fill(3);
  const std::string neither = seven_message_of([&] { RedundantArm(dh, limits, {1, 1, 1, 1, 1, 1, 1}, "odd"); });
  EXPECT_NE(neither.find("not an S-R-S arm (d_2 = 0.05 (must be 0))"), std::string::npos) << neither;
  EXPECT_NE(neither.find("not the Panda's pattern"), std::string::npos) << neither;
  // The Panda's pattern with other lengths: the joint kind, but no solver for it.
  DHTable7 panda;
  panda.alpha = {-kPi / 2, kPi / 2, kPi / 2, -kPi / 2, kPi / 2, kPi / 2, 0};
  panda.a = {0, 0, 0.1, -0.0825, 0, 0.088, 0};
  panda.d = {0.333, 0, 0.316, 0, 0.384, 0, 0.107};
  const std::string joint_kind = seven_message_of([&] {
    RedundantArm(panda, limits, {1, 1, 1, 1, 1, 1, 1}, "panda-like");
  });
  EXPECT_NE(joint_kind.find("Panda's pattern (joint 7 held as the redundancy) with lengths other than the Panda's"),
            std::string::npos)
      << joint_kind;
  limits.lower[3] = 4;
  EXPECT_NE(seven_message_of([&] {
              RedundantArm(dh, limits, {1, 1, 1, 1, 1, 1, 1}, "x");
            }).find("robot.lower[3] = 4 is above"),
            std::string::npos);
}

TEST(RedundantArm, ImportPicksTheChainsRealEndAndNamesTheReader) {
  const std::string panda = std::string(BEZGA_SOURCE_DIR) + "/examples/robots/non-spherical/panda.urdf";
  // The seven-joint reader picks panda_link8 (not panda_link7_sc or panda_link6_sc): the Panda's
  // solver accepts only the flange as the tip.
  const RedundantArm arm = RedundantArm::from_urdf(panda);
  EXPECT_EQ(arm.redundancy_kind(), RedundancyKind::kJoint);
  EXPECT_EQ(arm.held_joint(), 6);
  const Vector7d q = (Vector7d() << 0.3, -0.5, 0.2, -2.0, 0.4, 1.9, 0.6).finished();
  EXPECT_LE((arm.ik(arm.fk(q), q).q[0] - q).cwiseAbs().maxCoeff(), 1e-9);
  UrdfOptions to_link7;
  to_link7.tip_link = "panda_link7";
  const RedundantArm short_tip = RedundantArm::from_urdf(panda, to_link7);
  const std::string wrong_tip = seven_message_of([&] { short_tip.ik(short_tip.fk(q), q); });
  EXPECT_NE(wrong_tip.find("solves the flange (panda_link8)"), std::string::npos) << wrong_tip;
  // The same refusal from the batch, on one pose and on enough poses to run in parallel.
  for (std::size_t n : {std::size_t(1), std::size_t(300)}) {
    std::vector<double> poses(16 * n), values(n, 0.0);
    const Pose p = short_tip.fk(q);
    for (std::size_t i = 0; i < n; ++i)
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) poses[16 * i + 4 * r + c] = p(r, c);
    std::vector<std::uint8_t> valid(8 * n);
    RedundantIkBatchOutput out;
    out.valid = valid.data();
    const std::string batch =
        seven_message_of([&] { redundant_ik_batch(short_tip, poses.data(), n, values.data(), nullptr, out); });
    EXPECT_NE(batch.find("solves the flange (panda_link8)"), std::string::npos) << n << ": " << batch;
  }
  // The six-joint reader says which one reads it.
  const std::string six = seven_message_of([&] { Robot::from_urdf(panda); });
  EXPECT_NE(six.find("'panda_link0' -> 'panda_link8' has 7 moving joints"), std::string::npos) << six;
  EXPECT_NE(six.find("RedundantArm::from_urdf"), std::string::npos) << six;
  // And the seven-joint reader on a six-joint chain names Robot.
  const std::string ur5 = std::string(BEZGA_SOURCE_DIR) + "/examples/robots/non-spherical/ur5.urdf";
  const std::string from_six = seven_message_of([&] { RedundantArm::from_urdf(ur5); });
  EXPECT_NE(from_six.find("Robot::from_urdf"), std::string::npos) << from_six;
}

// The Panda (joint 7 held), from its URDF and from Franka's table in standard D-H form: the round
// trip from a reference, and every branch at q7 reaching the pose with joint 7 at q7.
TEST(RedundantArm, PandaRoundTripAtJointSeven) {
  const std::string path = std::string(BEZGA_SOURCE_DIR) + "/examples/robots/non-spherical/panda.urdf";
  const RedundantArm urdf = RedundantArm::from_urdf(path);
  DHTable7 franka;
  franka.alpha = {-kPi / 2, kPi / 2, kPi / 2, -kPi / 2, kPi / 2, kPi / 2, 0};
  franka.a = {0, 0, 0.0825, -0.0825, 0, 0.088, 0};
  franka.d = {0.333, 0, 0.316, 0, 0.384, 0, 0.107};
  const RedundantArm table(franka, urdf.limits(), {1, 1, 1, 1, 1, 1, 1}, "panda");
  for (const RedundantArm* arm : {&urdf, &table}) {
    EXPECT_EQ(arm->redundancy_kind(), RedundancyKind::kJoint);
    std::mt19937_64 rng(11);
    int misses = 0, bad_branches = 0;
    double worst = 0;
    constexpr int kSamples = 20000;
    for (int i = 0; i < kSamples; ++i) {
      const Vector7d q = random_seven(*arm, rng);
      const Pose pose = arm->fk(q);
      const RedundantIkSolution s = arm->ik(pose, q);
      const double first = (s.q[0] - q).cwiseAbs().maxCoeff();
      worst = std::max(worst, first);
      if (!(first <= 1e-9 && s.valid[0])) ++misses;
      const RedundantIkSolution at = arm->ik(pose, q[6]);
      for (int b = 0; b < kBranches; ++b)
        if (at.reachable[b] &&
            !(seven_pose_error(arm->fk(at.q[b]), pose) <= 1e-9 && angle_gap(at.q[b][6], q[6]) <= 1e-12))
          ++bad_branches;
    }
    EXPECT_EQ(misses, 0) << arm->name() << ": worst first-row error " << worst;
    EXPECT_EQ(bad_branches, 0) << arm->name();
  }
}

TEST(RedundantArm, BatchIsTheScalarSolve) {
  const RedundantArm arm = RedundantArm::preset("iiwa14");
  std::mt19937_64 rng(3);
  constexpr int n = 600;
  std::vector<double> poses(16 * n), values(n), refs(7 * n), q(n * 8 * 7);
  std::vector<std::uint8_t> valid(n * 8), branch(n * 8);
  for (int i = 0; i < n; ++i) {
    const Vector7d x = random_seven(arm, rng);
    const Pose p = arm.fk(x);
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) poses[16 * i + 4 * r + c] = p(r, c);
    values[i] = arm.redundancy_of(x) + 0.1;
    for (int j = 0; j < 7; ++j) refs[7 * i + j] = x[j];
  }
  RedundantIkBatchOutput out;
  out.q = q.data(), out.valid = valid.data(), out.branch = branch.data();
  redundant_ik_batch(arm, poses.data(), n, values.data(), nullptr, out);
  for (int i = 0; i < n; i += 37) {
    Pose p;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) p(r, c) = poses[16 * i + 4 * r + c];
    const RedundantIkSolution s = arm.ik(p, values[i]);
    for (int b = 0; b < kBranches; ++b) {
      EXPECT_EQ(valid[8 * i + b], s.valid[b]);
      for (int j = 0; j < 7; ++j)
        if (s.reachable[b]) EXPECT_NEAR(q[(8 * i + b) * 7 + j], s.q[b][j], 1e-11);  // the kernels: to rounding
    }
  }
  redundant_ik_batch(arm, poses.data(), n, nullptr, refs.data(), out);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < 7; ++j) ASSERT_NEAR(q[(8 * i) * 7 + j], refs[7 * i + j], 1e-9);
  poses[16 * 5] = std::nan("");
  EXPECT_NE(
      seven_message_of([&] { redundant_ik_batch(arm, poses.data(), n, values.data(), nullptr, out); }).find("T[5]"),
      std::string::npos);
}

}  // namespace
}  // namespace bezga
