// Real robots: the seven industrial presets, OPW parameters, joint signs, base and tool frames,
// URDF import (the shipped files under examples/robots/ against KDL's own parse of them), and
// the refusals of arms outside the closed form's family.
#include <gtest/gtest.h>

#include <sys/stat.h>  // mkfifo
#include <unistd.h>    // getpid
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>
#include <random>
#include <string>
#include <vector>

#include "bezga/collision/capsules.hpp"
#include "bezga/core/error.hpp"
#include "bezga/core/math.hpp"
#include "bezga/kinematics/ik.hpp"
#include "bezga/kinematics/robot.hpp"
#include "test_support.hpp"

#ifndef BEZGA_SOURCE_DIR
#error "BEZGA_SOURCE_DIR must be defined (tests/cpp/CMakeLists.txt)"
#endif

namespace bezga {
namespace {

using testing_support::pose_error;
using testing_support::random_within_limits;

const std::vector<std::string> kIndustrial = {"kuka-kr6-r700-sixx", "abb-irb2400", "abb-irb2600", "abb-irb4600",
                                              "fanuc-r2000ib-200r", "fanuc-m10ia", "staubli-tx40"};

std::string example(const std::string& file) { return std::string(BEZGA_SOURCE_DIR) + "/examples/robots/" + file; }

Pose kdl_fk(const KDL::Chain& chain, const Vector6d& q) {
  KDL::ChainFkSolverPos_recursive solver(chain);
  KDL::JntArray jq(kJoints);
  for (int j = 0; j < kJoints; ++j) jq(j) = q[j];
  KDL::Frame f;
  EXPECT_GE(solver.JntToCart(jq, f), 0);
  Pose t = Pose::Identity();
  for (int r = 0; r < 3; ++r) {
    t(r, 3) = f.p(r);
    for (int c = 0; c < 3; ++c) t(r, c) = f.M(r, c);
  }
  return t;
}

// The OPW geometry built directly, independent of the D-H form robot.cpp derives: at
// q_opw = 0 the arm stands upright, joint 1 about z, joints 2, 3 and 5 about y, 4 and 6 about
// z. It takes the OPW angles q_opw = sign q - offset (opw_q).
KDL::Chain opw_chain(const OpwParameters& p) {
  KDL::Chain c;
  using KDL::Frame;
  using KDL::Joint;
  using KDL::Vector;
  const auto joint = [&](Joint::JointType type, int) { return Joint(type); };
  c.addSegment(KDL::Segment(joint(Joint::RotZ, 0), Frame(Vector(p.a1, 0, p.c1))));
  c.addSegment(KDL::Segment(joint(Joint::RotY, 1), Frame(Vector(0, 0, p.c2))));
  c.addSegment(KDL::Segment(joint(Joint::RotY, 2), Frame(Vector(p.a2, p.b, p.c3))));
  c.addSegment(KDL::Segment(joint(Joint::RotZ, 3), Frame::Identity()));
  c.addSegment(KDL::Segment(joint(Joint::RotY, 4), Frame::Identity()));
  c.addSegment(KDL::Segment(joint(Joint::RotZ, 5), Frame(Vector(0, 0, p.c4))));
  return c;
}

Vector6d opw_q(const OpwParameters& p, const Vector6d& q) {
  Vector6d out;
  for (int j = 0; j < kJoints; ++j) out[j] = p.signs[j] * q[j] - p.offsets[j];
  return out;
}

// The presets' OPW parameters, as published (robot_presets.cpp cites the sources).
OpwParameters published_opw(const std::string& name) {
  if (name == "kuka-kr6-r700-sixx")
    return {0.025, -0.035, 0, 0.400, 0.315, 0.365, 0.080, {0, -kPi / 2, 0, 0, 0, 0}, {-1, 1, 1, -1, 1, -1}};
  if (name == "abb-irb2400") return {0.100, -0.135, 0, 0.615, 0.705, 0.755, 0.085, {0, 0, -kPi / 2, 0, 0, 0}};
  if (name == "abb-irb2600") return {0.150, -0.115, 0, 0.445, 0.700, 0.795, 0.085, {0, 0, -kPi / 2, 0, 0, 0}};
  if (name == "abb-irb4600") return {0.175, -0.175, 0, 0.495, 0.900, 0.960, 0.135, {0, 0, -kPi / 2, 0, 0, 0}};
  if (name == "fanuc-r2000ib-200r") return {0.720, -0.225, 0, 0.600, 1.075, 1.280, 0.235, {0, 0, -kPi / 2, 0, 0, 0}};
  if (name == "fanuc-m10ia")
    return {0.15, -0.20, 0, 0.45, 0.60, 0.64, 0.10, {0, 0, -kPi / 2, 0, 0, kPi}, {1, 1, -1, -1, -1, -1}};
  if (name == "staubli-tx40") return {0, 0, 0.035, 0.320, 0.225, 0.225, 0.065, {0, 0, -kPi / 2, 0, 0, 0}};
  throw std::runtime_error("no OPW parameters for " + name);
}

// A world base and tool, far from identity.
Pose some_base() {
  Pose b = Pose::Identity();
  b.topLeftCorner<3, 3>() = rpy_to_rotation(0.3, -0.2, 1.1);
  b.topRightCorner<3, 1>() = Eigen::Vector3d(0.5, -0.3, 0.2);
  return b;
}
Pose some_tool() {
  Pose t = Pose::Identity();
  t.topLeftCorner<3, 3>() = rpy_to_rotation(-0.4, 0.6, 0.2);
  t.topRightCorner<3, 1>() = Eigen::Vector3d(0.02, -0.05, 0.15);
  return t;
}

// ---------------------------------------------------------------------------------------------
// Presets.

class Industrial : public ::testing::TestWithParam<std::string> {};

TEST_P(Industrial, ForwardAgreesWithKdlOfThePublishedOpwGeometry) {
  const Robot r = Robot::preset(GetParam());
  const OpwParameters opw = published_opw(GetParam());
  const KDL::Chain chain = opw_chain(opw);
  std::mt19937_64 rng(11);
  for (int i = 0; i < 2000; ++i) {
    const Vector6d q = random_within_limits(r, rng);
    ASSERT_LT(pose_error(r.fk(q), kdl_fk(chain, opw_q(opw, q))), 1e-12) << GetParam() << " at q = " << q.transpose();
  }
}

// Also the robots with base and tool frames: IK of world poses, every branch, 10,000 joint vectors.
TEST_P(Industrial, InverseContainsTheJointVectorAndEveryBranchReproducesThePose) {
  for (const bool frames : {false, true}) {
    Robot r = Robot::preset(GetParam());
    if (frames) r = r.with_base(some_base()).with_tool(some_tool());
    std::mt19937_64 rng(12);
    for (int i = 0; i < 10000; ++i) {
      const Vector6d q = random_within_limits(r, rng);
      const Pose t = r.fk(q);
      const IkSolution s = solve_ik(r, t);
      bool found = false;
      for (int b = 0; b < kBranches; ++b) {
        if (!s.valid[b]) continue;
        ASSERT_LT(pose_error(r.fk(s.q[b]), t), 1e-9) << GetParam() << " branch " << kBranchNames[b] << " sample " << i;
        double worst = 0;
        for (int j = 0; j < kJoints; ++j) worst = std::max(worst, std::abs(wrap_angle(s.q[b][j] - q[j])));
        // A base and tool add rounding (~1e-15 m) that ill-conditioned poses amplify (the
        // TX40 folds its forearm onto its shoulder: a2 = 0 and c2 = c3).
        found = found || worst < (frames ? 1e-8 : 1e-9);
      }
      ASSERT_TRUE(found) << GetParam() << (frames ? " with frames" : "")
                         << ": q not among the valid branches at sample " << i << ": " << q.transpose();
    }
  }
}

TEST_P(Industrial, CarriesLimitsSpeedsAndRadii) {
  const Robot r = Robot::preset(GetParam());
  for (int j = 0; j < kJoints; ++j) {
    EXPECT_LT(r.limits().lower[j], r.limits().upper[j]);
    EXPECT_GT(r.max_velocity()[j], 0.5) << "rad/s";
    EXPECT_LT(r.max_velocity()[j], 30.0) << "rad/s";
    EXPECT_DOUBLE_EQ(r.max_acceleration()[j], kAccelerationPerVelocity * r.max_velocity()[j]);
    EXPECT_GT(r.link_radii()[j], 0);
  }
  EXPECT_GT(r.link_radii()[0], r.link_radii()[5]);  // tapering towards the tool
}

// The paper arm's radii scaled to the arm's upper arm plus forearm (c2 + c3 of the published
// OPW parameters): 0.08 ... 0.03 m at the paper arm's 0.6 m, twice that at 1.2 m.
TEST_P(Industrial, LinkRadiiAreThePaperArmsScaledToItsArmLength) {
  const Robot r = Robot::preset(GetParam());
  const OpwParameters opw = published_opw(GetParam());
  const double arm_length = opw.c2 + opw.c3;
  for (int j = 0; j < kJoints; ++j) {
    EXPECT_EQ(r.link_radii()[j], paper_link_radii_for(arm_length)[j]) << "link " << j + 1;
    EXPECT_NEAR(r.link_radii()[j], kPaperLinkRadii[j] * arm_length / 0.6, 1e-15) << "link " << j + 1;
  }
}

INSTANTIATE_TEST_SUITE_P(Presets, Industrial, ::testing::ValuesIn(kIndustrial), [](const auto& info) {
  std::string n = info.param;
  for (char& c : n) c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return n;
});

TEST(Industrial, KukaKr6MatchesTheMoveItPoseOfOpwKinematicsSignCorrectionTest) {
  // opw_kinematics test/sign_corrections_tests.cpp: forward kinematics of q = 0.2 rad on every
  // joint, copied there from MoveIt (single precision, so 1e-5).
  const Robot r = Robot::preset("kuka-kr6-r700-sixx");
  Pose expected = Pose::Identity();
  expected.topLeftCorner<3, 3>() << -0.5965795, 0.000371195, 0.8025539, -0.2724458, 0.9405218, -0.202958, -0.7548948,
      -0.3397331, -0.5609949;
  expected.topRightCorner<3, 1>() = Eigen::Vector3d(0.7341169, -0.1520347, 0.182639);
  EXPECT_LT(pose_error(r.fk(Vector6d::Constant(0.2)), expected), 1e-5);
}

TEST(Industrial, ReversedJointSwapsAndNegatesItsLimits) {
  const Robot r = Robot::preset("kuka-kr6-r700-sixx");  // joint 1 reversed, limits [-170, 170] deg
  const Robot m = Robot::preset("fanuc-m10ia");         // joint 3 reversed, limits [-3.14, 4.61]
  EXPECT_EQ(r.signs()[0], -1.0);
  EXPECT_EQ(m.canonical_limits().lower[2], -4.61);
  EXPECT_EQ(m.canonical_limits().upper[2], 3.14);
  EXPECT_TRUE(m.joint_within_limits(2, 4.5));
  EXPECT_FALSE(r.joint_within_limits(0, 175 * kPi / 180));  // and -185 deg is outside too
  EXPECT_EQ(r.canonical_limits().lower[0], -r.limits().upper[0]);
}

TEST(Industrial, AntiparallelJointsAreAcceptedAndWordedAsParallel) {
  // The M-10iA written as a plain D-H table with alpha_2 = pi (joint 3 the other way).
  DHTable dh;
  dh.alpha = {-kPi / 2, kPi, -kPi / 2, -kPi / 2, kPi / 2, 0};
  dh.a = {0.15, 0.6, 0.2, 0, 0, 0};
  dh.d = {0.45, 0, 0, -0.64, 0, 0.1};
  const Robot r(dh, Robot::preset("paper").limits(), "antiparallel");
  EXPECT_EQ(r.signs()[2], -1.0);
  EXPECT_EQ(r.dh().alpha[1], 0.0);
  std::mt19937_64 rng(3);
  for (int i = 0; i < 200; ++i) {
    const Vector6d q = random_within_limits(r, rng);
    DHTable user = dh;  // FK of the table as written, by KDL
    KDL::Chain chain;
    for (int j = 0; j < kJoints; ++j)
      chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ),
                                    KDL::Frame::DH(user.a[j], user.alpha[j], user.d[j], user.offset[j])));
    ASSERT_LT(pose_error(r.fk(q), kdl_fk(chain, q)), 1e-12);
  }
  dh.alpha[1] = 1.0;
  try {
    Robot bad(dh, Robot::preset("paper").limits());
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("0 or pi (joints 2 and 3 parallel, same or opposite sense)"),
              std::string::npos)
        << e.what();
  }
}

// ---------------------------------------------------------------------------------------------
// Base and tool frames.

TEST(Frames, IkOfAWorldPoseIsTheFlangeIkOfTheMappedPose) {
  for (const std::string& name :
       {std::string("kuka-kr6-r700-sixx"), std::string("fanuc-m10ia"), std::string("paper")}) {
    const Robot flange = Robot::preset(name);
    const Pose b = some_base(), t = some_tool();
    const Robot world = flange.with_base(b).with_tool(t);
    std::mt19937_64 rng(5);
    for (int i = 0; i < 500; ++i) {
      const Vector6d q = random_within_limits(world, rng);
      const Pose pose = world.fk(q);
      ASSERT_LT(pose_error(pose, b * flange.fk(q) * t), 1e-12);
      const IkSolution sw = solve_ik(world, pose, &q);
      const IkSolution sf = solve_ik(flange, rigid_inverse(b) * pose * rigid_inverse(t), &q);
      for (int k = 0; k < kBranches; ++k) {
        ASSERT_EQ(sw.valid[k], sf.valid[k]) << name << " branch " << k;
        ASSERT_EQ(sw.reachable[k], sf.reachable[k]);
        if (sw.reachable[k]) ASSERT_LT((sw.q[k] - sf.q[k]).cwiseAbs().maxCoeff(), 1e-9) << name << " branch " << k;
      }
    }
  }
}

TEST(Frames, BatchKernelsAgreeWithSolveIkThroughTheMappingLayer) {
  const Robot r = Robot::preset("fanuc-m10ia").with_base(some_base()).with_tool(some_tool());
  const Eigen::Matrix3d rot = rpy_to_rotation(0.4, 0.1, -0.7);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const std::size_t n = 403;
  std::vector<double> p(3 * n), q(n * 48);
  std::vector<std::uint8_t> valid(n * 8), valid_angles(n * 8), singular(n * 8);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d x = some_base().topRightCorner<3, 1>() + Eigen::Vector3d(u(rng), u(rng), u(rng) + 0.5);
    Eigen::Map<Eigen::Vector3d>{&p[3 * i]} = x;
  }
  branch_validity(r, rot, p.data(), n, valid.data());
  branch_angles(r, rot, p.data(), n, q.data(), valid_angles.data(), singular.data());
  int any = 0;
  for (std::size_t i = 0; i < n; ++i) {
    Pose pose = Pose::Identity();
    pose.topLeftCorner<3, 3>() = rot;
    pose.topRightCorner<3, 1>() = Eigen::Map<Eigen::Vector3d>(&p[3 * i]);
    const IkSolution s = solve_ik(r, pose);
    for (int b = 0; b < kBranches; ++b) {
      ASSERT_EQ(valid[i * 8 + b], s.valid[b]) << "point " << i << " branch " << b << " on " << simd_variant();
      ASSERT_EQ(valid_angles[i * 8 + b], s.valid[b]);
      any += s.valid[b];
      if (s.reachable[b])
        for (int j = 0; j < kJoints; ++j) ASSERT_NEAR(wrap_angle(q[(i * 8 + b) * 6 + j] - s.q[b][j]), 0.0, 1e-9);
    }
  }
  EXPECT_GT(any, 50);
}

TEST(Frames, RefuseANonRigidTransform) {
  Pose t = Pose::Identity();
  t(0, 0) = 2;
  EXPECT_THROW(Robot::preset("paper").with_tool(t), InvalidArgument);
  EXPECT_THROW(Robot::preset("paper").with_base(t), InvalidArgument);
}

TEST(Speeds, WithJointSpeedLimitsNamesTheBadValue) {
  const Robot r = Robot::preset("paper");
  Joints v{1, 1, 1, 1, 1, 1}, a{2, 2, 2, 2, 2, 2};
  EXPECT_EQ(r.with_joint_speed_limits(v, a).max_velocity()[3], 1.0);
  v[3] = 0;
  try {
    r.with_joint_speed_limits(v, a);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("robot.max_velocity[3]"), std::string::npos) << e.what();
  }
  v[3] = 1;
  a[5] = std::nan("");
  try {
    r.with_joint_speed_limits(v, a);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("robot.max_acceleration[5]"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------------
// URDF import.

struct Shipped {
  std::string file, preset;
};
const std::vector<Shipped> kShipped = {{"kuka-kr6-r700-sixx.urdf", "kuka-kr6-r700-sixx"},
                                       {"fanuc-m10ia.urdf", "fanuc-m10ia"}};

KDL::Chain kdl_chain_of(const std::string& path, const std::string& tip) {
  KDL::Tree tree;
  EXPECT_TRUE(kdl_parser::treeFromFile(path, tree));
  KDL::Chain chain;
  EXPECT_TRUE(tree.getChain(tree.getRootSegment()->first, tip, chain));
  return chain;
}

TEST(Urdf, ShippedFilesAgreeWithKdlOfTheSameFile) {
  for (const Shipped& s : kShipped) {
    const Robot r = Robot::from_urdf(example(s.file));
    const KDL::Chain chain = kdl_chain_of(example(s.file), "tool0");
    std::mt19937_64 rng(21);
    for (int i = 0; i < 2000; ++i) {
      const Vector6d q = random_within_limits(r, rng);
      ASSERT_LT(pose_error(r.fk(q), kdl_fk(chain, q)), 1e-12) << s.file << " q = " << q.transpose();
    }
  }
}

TEST(Urdf, ShippedFilesEqualTheirPresets) {
  for (const Shipped& s : kShipped) {
    const Robot u = Robot::from_urdf(example(s.file)), p = Robot::preset(s.preset);
    EXPECT_EQ(u.name(), s.preset);
    for (int j = 0; j < kJoints; ++j) {
      EXPECT_EQ(u.limits().lower[j], p.limits().lower[j]) << s.file << " joint " << j;
      EXPECT_EQ(u.limits().upper[j], p.limits().upper[j]);
      EXPECT_EQ(u.max_velocity()[j], p.max_velocity()[j]);
    }
    std::mt19937_64 rng(22);
    int compared = 0;
    for (int i = 0; i < 1000; ++i) {
      const Vector6d q = random_within_limits(p, rng);
      ASSERT_LT(pose_error(u.fk(q), p.fk(q)), 1e-12) << s.file;
      // The same valid branches: every valid solution of one is a valid solution of the other.
      const Pose t = p.fk(q);
      const IkSolution su = solve_ik(u, t), sp = solve_ik(p, t);
      int nu = 0, np = 0;
      for (int b = 0; b < kBranches; ++b) nu += su.valid[b], np += sp.valid[b];
      ASSERT_EQ(nu, np) << s.file << " sample " << i;
      for (int b = 0; b < kBranches; ++b) {
        if (!su.valid[b]) continue;
        bool match = false;
        for (int c = 0; c < kBranches; ++c)
          if (sp.valid[c] && (su.q[b] - sp.q[c]).cwiseAbs().maxCoeff() < 1e-9) match = true;
        ASSERT_TRUE(match) << s.file << " sample " << i << " branch " << kBranchNames[b];
        ++compared;
      }
    }
    EXPECT_GT(compared, 1000);
  }
}

// Each part of the arm knows the URDF links behind it: what an SRDF's pairs and messages name.
TEST(Urdf, LinkNamesFollowTheChain) {
  const Robot u = Robot::from_urdf(example("kuka-kr6-r700-sixx.urdf"));
  EXPECT_EQ(u.link_names().base, std::vector<std::string>{"base_link"});
  for (int j = 0; j < 5; ++j)
    EXPECT_EQ(u.link_names().moving[j], std::vector<std::string>{"link_" + std::to_string(j + 1)});
  EXPECT_EQ(u.link_names().moving[5], (std::vector<std::string>{"link_6", "flange", "tool0"}));
  EXPECT_TRUE(Robot::preset("paper").link_names().base.empty());
}

// A URDF arm gets the same rule as a preset, from its derived upper arm and forearm. Its forearm
// is the elbow-to-wrist-centre distance, hypot(c3, a2 of OPW) where a preset takes c3, so the
// shipped KUKA file's radii are its preset's to within that (0.25% for the KR 6's 35 mm offset).
TEST(Urdf, LinkRadiiFollowThePresetsRule) {
  const Robot u = Robot::from_urdf(example("kuka-kr6-r700-sixx.urdf"));
  const Robot p = Robot::preset("kuka-kr6-r700-sixx");
  const Joints expected = paper_link_radii_for(u.dh().a[1] + u.geometry().forearm);
  for (int j = 0; j < kJoints; ++j) {
    EXPECT_EQ(u.link_radii()[j], expected[j]) << "link " << j + 1;
    EXPECT_NEAR(u.link_radii()[j], p.link_radii()[j], 3e-3 * p.link_radii()[j]) << "link " << j + 1;
    EXPECT_GT(u.link_radii()[j], p.link_radii()[j]) << "link " << j + 1;  // hypot(c3, offset) > c3
  }
  EXPECT_EQ(paper_link_radii_for(kPaperArmLength), kPaperLinkRadii);
}

TEST(Urdf, CollisionShapesBecomeLinkCapsulesThatContainThem) {
  const Robot r = Robot::from_urdf(example("kuka-kr6-r700-sixx.urdf"));
  for (int j = 0; j < kJoints; ++j) EXPECT_TRUE(r.link_capsules()[j].present) << "link " << j + 1;
  const Robot m = Robot::from_urdf(example("fanuc-m10ia.urdf"));
  EXPECT_FALSE(m.link_capsules()[0].present);  // link_1 has no collision shape: kinematic segments
  EXPECT_TRUE(m.link_capsules()[1].present);
  // The upper arm's cylinder (radius 0.06, 0.315 long along link_2's x from joint 2) at random
  // q: points on its rim lie inside the capsule arm_capsules gives for link 2.
  const KDL::Chain chain = kdl_chain_of(example("kuka-kr6-r700-sixx.urdf"), "tool0");
  std::mt19937_64 rng(23);
  for (int i = 0; i < 100; ++i) {
    const Vector6d q = random_within_limits(r, rng);
    KDL::Chain to_link2;
    for (int s = 0; s < 2; ++s) to_link2.addSegment(chain.getSegment(s));
    KDL::ChainFkSolverPos_recursive solver(to_link2);
    KDL::JntArray jq(2);
    jq(0) = q[0], jq(1) = q[1];
    KDL::Frame f;
    solver.JntToCart(jq, f);
    const ArmCapsules caps = arm_capsules(r, q);
    const Capsule* c2 = nullptr;
    for (int k = 0; k < caps.count; ++k)
      if (caps.capsule[k].link == 1) c2 = &caps.capsule[k];
    ASSERT_NE(c2, nullptr);
    for (double x : {0.0, 0.315})
      for (double phi = 0; phi < 2 * kPi; phi += 0.5) {
        const KDL::Vector w = f * KDL::Vector(x, 0.06 * std::cos(phi), 0.06 * std::sin(phi));
        const Eigen::Vector3d p(w.x(), w.y(), w.z());
        const Eigen::Vector3d ab = c2->b - c2->a;
        const double s = std::clamp((p - c2->a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
        ASSERT_LE((p - (c2->a + s * ab)).norm(), c2->radius + 1e-12);
      }
  }
}

// Temporary URDF files for the refusals.
class TempUrdf {
 public:
  // The process id in the name: ctest runs each test in its own process, two at a time, and a
  // name from the counter alone let one test read the chain another had just written.
  explicit TempUrdf(const std::string& text)
      : path_(testing::TempDir() + "bezga_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++) + ".urdf") {
    std::ofstream(path_) << text;
  }
  ~TempUrdf() { std::remove(path_.c_str()); }
  const std::string& path() const { return path_; }

 private:
  static inline int counter_ = 0;
  std::string path_;
};

struct J {
  std::string name, type, xyz, axis;
};
std::string chain_urdf(const std::vector<J>& joints) {
  std::string s = "<?xml version=\"1.0\"?>\n<robot name=\"test\">\n  <link name=\"base_link\"/>\n";
  for (std::size_t i = 0; i < joints.size(); ++i) s += "  <link name=\"l" + std::to_string(i + 1) + "\"/>\n";
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const J& j = joints[i];
    s += "  <joint name=\"" + j.name + "\" type=\"" + j.type + "\">\n    <origin xyz=\"" + j.xyz +
         "\" rpy=\"0 0 0\"/>\n    <parent link=\"" + (i == 0 ? std::string("base_link") : "l" + std::to_string(i)) +
         "\"/>\n    <child link=\"l" + std::to_string(i + 1) + "\"/>\n    <axis xyz=\"" + j.axis +
         "\"/>\n    <limit lower=\"-3\" upper=\"3\" effort=\"0\" velocity=\"2\"/>\n  </joint>\n";
  }
  return s + "</robot>\n";
}

std::string refusal(const std::string& text) {
  const TempUrdf f(text);
  try {
    Robot::from_urdf(f.path());
  } catch (const InvalidArgument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(f.path()), std::string::npos) << "the message names the file: " << m;
    return m;
  }
  ADD_FAILURE() << "accepted";
  return "";
}

const std::vector<J> kGood = {{"j1", "revolute", "0 0 0.4", "0 0 1"},   {"j2", "revolute", "0.025 0 0", "0 1 0"},
                              {"j3", "revolute", "0.315 0 0", "0 1 0"}, {"j4", "revolute", "0 0 0.035", "1 0 0"},
                              {"j5", "revolute", "0.365 0 0", "0 1 0"}, {"j6", "revolute", "0.08 0 0", "1 0 0"}};

TEST(Urdf, AGoodChainWrittenByHandIsAccepted) {
  const TempUrdf f(chain_urdf(kGood));
  const Robot r = Robot::from_urdf(f.path());
  EXPECT_EQ(r.name(), "test");
}

TEST(Urdf, UrStyleOffsetWristIsTheThreeParallelFamily) {
  // UR5 joint origins (ros-industrial universal_robot ur5): axes 2, 3, 4 parallel, the wrist
  // offset by d5 and d6: no spherical wrist, but the three-parallel closed form.
  const TempUrdf f(chain_urdf({{"shoulder_pan_joint", "revolute", "0 0 0.089159", "0 0 1"},
                               {"shoulder_lift_joint", "revolute", "0 0.13585 0", "0 1 0"},
                               {"elbow_joint", "revolute", "0.425 -0.1197 0", "0 1 0"},
                               {"wrist_1_joint", "revolute", "0.39225 0 0", "0 1 0"},
                               {"wrist_2_joint", "revolute", "0 0.093 0", "0 0 -1"},
                               {"wrist_3_joint", "revolute", "0 0 -0.09465", "0 1 0"}}));
  EXPECT_EQ(Robot::from_urdf(f.path()).ik_family(), IkFamily::kThreeParallelAxes);
}

TEST(Urdf, OffsetWristOutsideEveryFamilyIsRefusedNamingTheAxes) {
  // The same with wrist 2 tilted off perpendicular to wrist 1: no family, the spherical words.
  const std::string m = refusal(chain_urdf({{"shoulder_pan_joint", "revolute", "0 0 0.089159", "0 0 1"},
                                            {"shoulder_lift_joint", "revolute", "0 0.13585 0", "0 1 0"},
                                            {"elbow_joint", "revolute", "0.425 -0.1197 0", "0 1 0"},
                                            {"wrist_1_joint", "revolute", "0.39225 0 0", "0 1 0"},
                                            {"wrist_2_joint", "revolute", "0 0.093 0", "0 0.1 -1"},
                                            {"wrist_3_joint", "revolute", "0 0 -0.09465", "0 1 0"}}));
  EXPECT_NE(m.find("wrist_"), std::string::npos) << m;
  EXPECT_NE(m.find("spherical wrist"), std::string::npos) << m;
  EXPECT_NE(m.find("axes 4 and 6 ('wrist_1_joint', 'wrist_3_joint') miss each other by 0.0946"), std::string::npos)
      << m;
}

TEST(Urdf, SevenJointsAreRefusedListingThem) {
  std::vector<J> joints = kGood;
  joints.push_back({"j7", "revolute", "0.05 0 0", "0 0 1"});
  const std::string m = refusal(chain_urdf(joints));
  EXPECT_NE(m.find("has 7 moving joints (j1, j2, j3, j4, j5, j6, j7)"), std::string::npos) << m;
  EXPECT_NE(m.find("needs 6"), std::string::npos) << m;
}

TEST(Urdf, PrismaticJointIsRefusedByName) {
  std::vector<J> joints = kGood;
  joints[2] = {"slide_3", "prismatic", "0.315 0 0", "1 0 0"};
  const std::string m = refusal(chain_urdf(joints));
  EXPECT_NE(m.find("joint 'slide_3' is prismatic"), std::string::npos) << m;
}

TEST(Urdf, NonParallelShoulderAndElbowAreRefusedNamingTheProperty) {
  std::vector<J> joints = kGood;
  joints[2].axis = "0 1 0.1";
  const std::string m = refusal(chain_urdf(joints));
  EXPECT_NE(m.find("axes 2 and 3 ('j2', 'j3') are"), std::string::npos) << m;
  EXPECT_NE(m.find("from parallel"), std::string::npos) << m;
}

TEST(Urdf, MalformedXmlGivesTheFileAndLine) {
  std::string text = chain_urdf(kGood);
  text.replace(text.find("</joint>"), 8, "</joint");  // an unclosed tag on line 8
  const std::string m = refusal(text);
  EXPECT_NE(m.find(".urdf:"), std::string::npos) << m;
  EXPECT_NE(m.find("not valid XML"), std::string::npos) << m;
}

TEST(Urdf, UrdfErrorsGiveTheParsersMessageAndTheElementsLine) {
  std::string text = chain_urdf(kGood);
  text.replace(text.find("<parent link=\"l2\"/>"), 20, "<parent link=\"nowhere\"/>");
  const std::string m = refusal(text);
  EXPECT_NE(m.find("nowhere"), std::string::npos) << m;
  EXPECT_NE(m.find(".urdf:"), std::string::npos) << "the line of the joint: " << m;
}

TEST(Urdf, ChainChoiceAndMissingLinks) {
  const TempUrdf f(chain_urdf(kGood));
  EXPECT_NO_THROW(Robot::from_urdf(f.path(), UrdfOptions{"base_link", "l6"}));
  try {
    Robot::from_urdf(f.path(), UrdfOptions{"base_link", "tool9"});
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("no link 'tool9'"), std::string::npos) << e.what();
  }
  try {
    Robot::from_urdf(f.path(), UrdfOptions{"base_link", "l5"});
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("has 5 moving joints"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Robot::from_urdf("/nonexistent/robot.urdf"), InvalidArgument);
}

}  // namespace
}  // namespace bezga

namespace bezga {
namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// The KR 6 file with `extra` fixed links chained after its tip (tool0).
std::string kr6_with_links_after_the_tip(int extra) {
  std::string text = read_text(example("kuka-kr6-r700-sixx.urdf"));
  std::string chain;
  for (int i = 0; i < extra; ++i) {
    const std::string parent = i == 0 ? "tool0" : "extra_" + std::to_string(i - 1),
                      child = "extra_" + std::to_string(i);
    chain += "<link name=\"" + child + "\"/><joint name=\"fix_" + child + "\" type=\"fixed\"><parent link=\"" + parent +
             "\"/><child link=\"" + child + "\"/></joint>\n";
  }
  return text.insert(text.rfind("</robot>"), chain);
}

// kdl_parser recursed once per link and overflowed the stack at 10 000: the count is refused
// before it runs, naming the file, the count and the limit.
TEST(UrdfLimits, ADeepTreeIsRefusedBeforeTheParserRecurses) {
  std::string m = refusal(kr6_with_links_after_the_tip(10'000));
  EXPECT_NE(m.find("the URDF has 10009 links, more than the limit of 1000"), std::string::npos) << m;
  m = refusal(kr6_with_links_after_the_tip(100'000));  // four elements a link: the element count says no first
  EXPECT_NE(m.find("more than 100000 XML elements, the limit for a URDF"), std::string::npos) << m;
  const TempUrdf within(kr6_with_links_after_the_tip(900));
  EXPECT_EQ(Robot::from_urdf(within.path()).name(), "kuka-kr6-r700-sixx");
}

std::string with_attributes(int n) {
  std::string text = chain_urdf(kGood), attributes;
  for (int i = 0; i < n; ++i) attributes += " a" + std::to_string(i) + "=\"1\"";
  return text.insert(text.find("<link name=\"base_link\"") + 5, attributes);
}

// tinyxml2 is quadratic in one element's attributes (200 000 did not finish in 180 s).
TEST(UrdfLimits, AttributesElementsAndSizeAreCountedBeforeParsing) {
  const auto start = std::chrono::steady_clock::now();
  std::string m = refusal(with_attributes(200'000));
  EXPECT_NE(m.find(".urdf:3: an element with more than 64 attributes, the limit for a URDF"), std::string::npos) << m;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);
  EXPECT_NE(refusal(with_attributes(65)).find("more than 64 attributes"), std::string::npos);
  // Attributes in comments and quoted '=' signs are not counted.
  std::string quiet = chain_urdf(kGood);
  quiet.insert(quiet.find("<robot"), "<!-- " + std::string(200, '=') + " <a b=\"1\"> -->\n");
  quiet.replace(quiet.find("name=\"test\""), 11, "name=\"t=e=s=t\"");
  {
    const TempUrdf f(quiet);
    EXPECT_EQ(Robot::from_urdf(f.path()).name(), "t=e=s=t");
  }
  std::string many = chain_urdf(kGood);
  std::string empties;
  for (std::size_t i = 0; i < kMaxUrdfElements; ++i) empties += "<x/>";
  many.insert(many.find("</robot>"), empties);
  m = refusal(many);
  EXPECT_NE(m.find("more than 100000 XML elements, the limit for a URDF"), std::string::npos) << m;
  std::string big = chain_urdf(kGood);
  big.insert(big.find("<robot"), "<!--" + std::string(kMaxUrdfBytes, ' ') + "-->\n");
  m = refusal(big);
  EXPECT_NE(m.find("bytes, more than the limit of 16777216 for a URDF"), std::string::npos) << m;
}

// A FIFO blocked the read and a device never ended: only regular files are read.
TEST(UrdfLimits, OnlyRegularFilesAreRead) {
  const std::string fifo = testing::TempDir() + "bezga_fifo_" + std::to_string(::getpid()) + ".urdf";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (const std::string& path : {fifo, std::string("/dev/zero")}) {
    try {
      Robot::from_urdf(path);
      ADD_FAILURE() << path;
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(path + ": not a regular file"), std::string::npos) << e.what();
    }
  }
  std::remove(fifo.c_str());
}

std::string with_collision(const std::string& geometry) {
  std::string text = chain_urdf(kGood);
  return text.replace(text.find("<link name=\"l3\"/>"), 17,
                      "<link name=\"l3\"><collision><geometry>" + geometry + "</geometry></collision></link>");
}

// A NaN or inf size was dropped without a word, a negative length became a long capsule.
TEST(UrdfLimits, BadCollisionShapesAreRefusedNamingTheLink) {
  for (const std::string& geometry :
       {std::string("<cylinder length=\"nan\" radius=\"0.1\"/>"),
        std::string("<cylinder length=\"0.3\" radius=\"inf\"/>"), std::string("<box size=\"nan 1 1\"/>"),
        std::string("<sphere radius=\"-inf\"/>")}) {
    const std::string m = refusal(with_collision(geometry));
    EXPECT_NE(m.find("link 'l3'"), std::string::npos) << geometry << ": " << m;
  }
  std::string m = refusal(with_collision("<cylinder length=\"-10\" radius=\"0.1\"/>"));
  EXPECT_NE(
      m.find(
          "link 'l3': collision cylinder length must be finite, at least 0 and at most 10000 m in magnitude, got -10"),
      std::string::npos)
      << m;
  m = refusal(with_collision("<box size=\"0.1 -0.2 0.3\"/>"));
  EXPECT_NE(m.find("link 'l3': collision box size"), std::string::npos) << m;
  const TempUrdf fine(with_collision("<cylinder length=\"0.3\" radius=\"0.05\"/>"));
  EXPECT_TRUE(Robot::from_urdf(fine.path()).link_capsules()[2].present);
}

// q + 2*pi*k drifted from the pose of q (8.5 mm at 1e14 rad, 1.7 m at 1e18) and left the limits.
TEST(NearestAlternative, AnglesBeyondTheExactRangeAreRefused) {
  const Robot r = Robot::preset("paper-limited");
  for (double huge : {1e7, 1e14, 1e18, -1e300, std::numeric_limits<double>::infinity()}) {
    Vector6d q = Vector6d::Zero();
    q[0] = huge;
    try {
      r.nearest_alternative(q, Vector6d::Zero());
      ADD_FAILURE() << huge;
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find("q[0] (joint 1) must be at most 1000000 rad in magnitude"),
                std::string::npos)
          << e.what();
    }
  }
  // At the edge of the range the result is within the limits and keeps the pose.
  Vector6d q = Vector6d::Constant(0.3);
  q[0] = kMaxAlternativeAngle - 0.5;
  const Vector6d alt = r.nearest_alternative(q, Vector6d::Zero());
  EXPECT_TRUE(r.within_limits(alt)) << alt.transpose();
  EXPECT_LT((r.fk(alt) - r.fk(q)).cwiseAbs().maxCoeff(), 1e-9);
  Vector6d missing = Vector6d::Zero();
  missing[3] = std::nan("");
  EXPECT_TRUE(std::isnan(r.nearest_alternative(missing, Vector6d::Zero())[3]));
}

}  // namespace
}  // namespace bezga
