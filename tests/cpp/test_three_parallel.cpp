// The three-parallel-axes family (the Universal Robots arms): classification from the table and
// from the URDF's axes, FK against KDL, the closed form's eight branches (round trips, every
// branch on the pose, singular poses flagged), the UR e-Series presets and the batch entries.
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
#include "bezga/kinematics/fk.hpp"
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

const std::vector<std::string> kUniversal = {"ur3e", "ur5e", "ur10e", "ur16e"};

std::string ur5_urdf() { return std::string(BEZGA_SOURCE_DIR) + "/examples/robots/non-spherical/ur5.urdf"; }
// The file names its meshes, which are not shipped (its SOURCE.md): the kinematics without them.
Robot ur5_without_meshes() {
  UrdfOptions options;
  options.missing_meshes = MissingMeshes::fall_back;
  return Robot::from_urdf(ur5_urdf(), options);
}

// The largest |q_j - p_j| over the joints, each taken modulo 2 pi.
double angle_distance(const Vector6d& q, const Vector6d& p) {
  double worst = 0;
  for (int j = 0; j < kJoints; ++j) worst = std::max(worst, std::abs(wrap_angle(q[j] - p[j])));
  return worst;
}

// The valid branch of s nearest q (modulo 2 pi), or -1 when none is valid.
int nearest_valid_branch(const IkSolution& s, const Vector6d& q, double& distance) {
  int best = -1;
  distance = std::numeric_limits<double>::infinity();
  for (int b = 0; b < kBranches; ++b) {
    if (!s.valid[b]) continue;
    const double d = angle_distance(s.q[b], q);
    if (d < distance) distance = d, best = b;
  }
  return best;
}

TEST(ThreeParallel, FamiliesAreDecidedFromTheTable) {
  EXPECT_EQ(Robot::preset("paper-limited").ik_family(), IkFamily::kSphericalWrist);
  EXPECT_EQ(Robot::preset("abb-irb2400").ik_family(), IkFamily::kSphericalWrist);
  for (const std::string& name : kUniversal) EXPECT_EQ(Robot::preset(name).ik_family(), IkFamily::kThreeParallelAxes);
  EXPECT_STREQ(ik_method_name(IkFamily::kSphericalWrist), "closed form: spherical wrist");
  EXPECT_STREQ(ik_method_name(IkFamily::kThreeParallelAxes), "closed form: three parallel axes");
}

TEST(ThreeParallel, OffsetWristWithAxes5And6ApartIsRefused) {
  // a5 != 0: axes 5 and 6 do not meet, so neither family: the spherical wrist's words.
  DHTable dh;
  dh.alpha = {kPi / 2, 0, 0, kPi / 2, -kPi / 2, 0};
  dh.a = {0, -0.425, -0.3922, 0, 0.05, 0};
  dh.d = {0.1625, 0, 0, 0.1333, 0.0997, 0.0996};
  JointLimits limits;
  limits.lower.fill(-kPi), limits.upper.fill(kPi);
  try {
    Robot r(dh, limits);
    ADD_FAILURE() << "accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("robot.a[4] (joint 5) must be 0 for a spherical wrist"), std::string::npos)
        << e.what();
  }
}

TEST(ThreeParallel, AntiparallelForearmFoldsToTheSameChain) {
  // Joints 3 and 4 antiparallel (alpha_3 = pi): folded into joint 4's sign, the same FK.
  DHTable dh;
  dh.alpha = {kPi / 2, 0, kPi, -kPi / 2, -kPi / 2, 0};
  dh.a = {0.05, -0.425, -0.3922, 0.02, 0, 0};
  dh.d = {0.1625, 0.03, 0.01, 0.1333, 0.0997, 0.0996};
  dh.offset = {0.1, -0.2, 0.3, 0.05, 0, 0.4};
  JointLimits limits;
  limits.lower.fill(-kPi), limits.upper.fill(kPi);
  const Robot r(dh, limits);
  ASSERT_EQ(r.ik_family(), IkFamily::kThreeParallelAxes);
  EXPECT_EQ(r.signs()[3], -1.0);
  KDL::Chain chain;
  for (int j = 0; j < kJoints; ++j)
    chain.addSegment(
        KDL::Segment(KDL::Joint(KDL::Joint::RotZ), KDL::Frame::DH(dh.a[j], dh.alpha[j], dh.d[j], dh.offset[j])));
  KDL::ChainFkSolverPos_recursive solver(chain);
  std::mt19937_64 rng(5);
  for (int i = 0; i < 1000; ++i) {
    const Vector6d q = random_within_limits(r, rng);
    KDL::JntArray jq(kJoints);
    for (int j = 0; j < kJoints; ++j) jq(j) = q[j];
    KDL::Frame f;
    ASSERT_GE(solver.JntToCart(jq, f), 0);
    Pose t = Pose::Identity();
    for (int a = 0; a < 3; ++a) {
      t(a, 3) = f.p(a);
      for (int b = 0; b < 3; ++b) t(a, b) = f.M(a, b);
    }
    ASSERT_LT(pose_error(r.fk(q), t), 1e-12) << q.transpose();
    // The folded arm's IK still reaches the pose and finds q.
    const IkSolution s = solve_ik(r, t);
    double distance;
    ASSERT_GE(nearest_valid_branch(s, q, distance), 0) << q.transpose();
    ASSERT_LT(distance, 1e-9) << q.transpose();
  }
}

TEST(ThreeParallel, Ur5UrdfIsAcceptedAndAgreesWithKdl) {
  const Robot r = ur5_without_meshes();
  ASSERT_EQ(r.ik_family(), IkFamily::kThreeParallelAxes);
  KDL::Tree tree;
  ASSERT_TRUE(kdl_parser::treeFromFile(ur5_urdf(), tree));
  KDL::Chain chain;
  ASSERT_TRUE(tree.getChain(tree.getRootSegment()->first, "tool0", chain));
  KDL::ChainFkSolverPos_recursive solver(chain);
  std::mt19937_64 rng(25);
  for (int i = 0; i < 2000; ++i) {
    const Vector6d q = random_within_limits(r, rng);
    KDL::JntArray jq(kJoints);
    for (int j = 0; j < kJoints; ++j) jq(j) = q[j];
    KDL::Frame f;
    ASSERT_GE(solver.JntToCart(jq, f), 0);
    Pose t = Pose::Identity();
    for (int a = 0; a < 3; ++a) {
      t(a, 3) = f.p(a);
      for (int b = 0; b < 3; ++b) t(a, b) = f.M(a, b);
    }
    ASSERT_LT(pose_error(r.fk(q), t), 1e-12) << "q = " << q.transpose();
  }
}

// UR's published D-H tables of the e-Series arms (Universal Robots, "DH parameters for calculations
// of kinematics and dynamics", the lengths docs/robots.md lists), written out here: each preset's FK
// (q the controller's joint vector) is KDL's of its published table to 1e-12.
struct UrPublishedTable {
  const char* name;
  double d1, a2, a3, d4, d5, d6;
};

TEST(ThreeParallel, PresetsAgreeWithKdlOfTheirPublishedTables) {
  const std::vector<UrPublishedTable> published = {{"ur3e", 0.15185, -0.24355, -0.2132, 0.13105, 0.08535, 0.0921},
                                                   {"ur5e", 0.1625, -0.425, -0.3922, 0.1333, 0.0997, 0.0996},
                                                   {"ur10e", 0.1807, -0.6127, -0.57155, 0.17415, 0.11985, 0.11655},
                                                   {"ur16e", 0.1807, -0.4784, -0.36, 0.17415, 0.11985, 0.11655}};
  ASSERT_EQ(published.size(), kUniversal.size());
  for (const UrPublishedTable& p : published) {
    const Robot r = Robot::preset(p.name);
    const double alpha[kJoints] = {kPi / 2, 0, 0, kPi / 2, -kPi / 2, 0};
    const double a[kJoints] = {0, p.a2, p.a3, 0, 0, 0}, d[kJoints] = {p.d1, 0, 0, p.d4, p.d5, p.d6};
    KDL::Chain chain;
    for (int j = 0; j < kJoints; ++j)
      chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ), KDL::Frame::DH(a[j], alpha[j], d[j], 0.0)));
    KDL::ChainFkSolverPos_recursive solver(chain);
    std::mt19937_64 rng(17);
    for (int i = 0; i < 2000; ++i) {
      const Vector6d q = random_within_limits(r, rng);
      KDL::JntArray jq(kJoints);
      for (int j = 0; j < kJoints; ++j) jq(j) = q[j];
      KDL::Frame f;
      ASSERT_GE(solver.JntToCart(jq, f), 0);
      Pose t = Pose::Identity();
      for (int row = 0; row < 3; ++row) {
        t(row, 3) = f.p(row);
        for (int col = 0; col < 3; ++col) t(row, col) = f.M(row, col);
      }
      ASSERT_LT(pose_error(r.fk(q), t), 1e-12) << p.name << ", q = " << q.transpose();
    }
  }
}

// 10^5 random in-limit configurations (10^4 under the sanitizers): FK, IK without a reference (some valid branch is q
// modulo 2 pi) and with q as the reference (some branch is q itself).
void expect_round_trips(const Robot& r, std::uint64_t seed, double tolerance) {
  std::mt19937_64 rng(seed);
  int misses = 0, reference_misses = 0;
  for (int i = 0; i < testing_support::kRoundTripSamples; ++i) {
    const Vector6d q = random_within_limits(r, rng);
    const Pose pose = r.fk(q);
    double distance;
    if (nearest_valid_branch(solve_ik(r, pose), q, distance) < 0 || !(distance < tolerance)) ++misses;
    const IkSolution with_reference = solve_ik(r, pose, &q);
    double exact = std::numeric_limits<double>::infinity();
    for (int b = 0; b < kBranches; ++b)
      if (with_reference.valid[b]) exact = std::min(exact, (with_reference.q[b] - q).cwiseAbs().maxCoeff());
    if (!(exact < tolerance)) ++reference_misses;
  }
  EXPECT_EQ(misses, 0) << r.name();
  EXPECT_EQ(reference_misses, 0) << r.name();
}

TEST(ThreeParallel, RoundTripsOfTheUrPresetsMissNothing) {
  for (const std::string& name : kUniversal) expect_round_trips(Robot::preset(name), 41, 1e-9);
}

TEST(ThreeParallel, RoundTripsOfTheUr5UrdfMissNothing) {
  // The file's rpy="1.570796327" tilts axes 2, 4 and 5 by 2e-10 rad from the family's right
  // angles, and the closed form solves the exact family: the angles come back to about
  // 2e-10 / |sin q5| rad (joints 4 and 6 are ill-conditioned near the wrist singularity), the
  // pose they reach to 1e-9 m. So: on 10^5 configurations the valid branch nearest q reaches
  // the pose of q.
  const Robot r = ur5_without_meshes();
  std::mt19937_64 rng(43);
  int misses = 0;
  for (int i = 0; i < testing_support::kRoundTripSamples; ++i) {
    const Vector6d q = random_within_limits(r, rng);
    const Pose pose = r.fk(q);
    const IkSolution s = solve_ik(r, pose);
    double distance;
    const int b = nearest_valid_branch(s, q, distance);
    if (b < 0 || !(pose_error(r.fk(s.q[b]), pose) < 1e-9)) ++misses;
  }
  EXPECT_EQ(misses, 0);
}

TEST(ThreeParallel, EveryBranchReturnedReachesThePose) {
  for (const std::string& name : kUniversal) {
    const Robot r = Robot::preset(name);
    std::mt19937_64 rng(47);
    int reached = 0;
    for (int i = 0; i < 10000; ++i) {
      const Pose pose = r.fk(random_within_limits(r, rng));
      const IkSolution s = solve_ik(r, pose);
      for (int b = 0; b < kBranches; ++b) {
        if (!s.reachable[b]) {
          ASSERT_TRUE(s.q[b].array().isNaN().all());
          continue;
        }
        ++reached;
        ASSERT_LT(pose_error(r.fk(s.q[b]), pose), 1e-9) << name << " branch " << b;
      }
    }
    EXPECT_GT(reached, 4 * 10000) << name;  // most poses of a UR have 8 branches
  }
}

TEST(ThreeParallel, BranchOrderIsAsDocumented) {
  const Robot r = Robot::preset("ur5e");
  const Vector6d q0 = (Vector6d() << 0.3, -1.1, 1.2, -0.7, 1.1, 0.4).finished();
  const IkSolution s = solve_ik(r, r.fk(q0));
  for (int b = 0; b < kBranches; ++b) {
    ASSERT_TRUE(s.reachable[b]) << b;
    const int elbow = (b >> 1) & 1, wrist = b & 1;
    EXPECT_EQ(std::sin(s.q[b][2]) >= 0, elbow == 0) << b;  // offsets 0: q is the D-H angle
    EXPECT_EQ(std::sin(s.q[b][4]) >= 0, wrist == 0) << b;
  }
  // The two shoulders differ in joint 1; q0 is one of the eight.
  EXPECT_GT(std::abs(wrap_angle(s.q[0][0] - s.q[4][0])), 0.1);
  double distance;
  nearest_valid_branch(s, q0, distance);
  EXPECT_LT(distance, 1e-12);
}

// The branches of the pose at q flagged `flag`, at least one; all reach the pose, and with q as
// the reference one of them is q.
void expect_singular(const Robot& r, const Vector6d& q, std::uint8_t flag) {
  const Pose pose = r.fk(q);
  const IkSolution s = solve_ik(r, pose, &q);
  int flagged = 0;
  double nearest = std::numeric_limits<double>::infinity();
  for (int b = 0; b < kBranches; ++b) {
    if (!s.reachable[b]) continue;
    EXPECT_LT(pose_error(r.fk(s.q[b]), pose), 1e-9) << "branch " << b << " q = " << q.transpose();
    if (s.singular[b] & flag) ++flagged;
    nearest = std::min(nearest, (s.q[b] - q).cwiseAbs().maxCoeff());
  }
  EXPECT_GE(flagged, 1) << "q = " << q.transpose();
  EXPECT_LT(nearest, 1e-6) << "q = " << q.transpose();
}

TEST(ThreeParallel, WristSingularPosesAreFlaggedAndTakeJoint6FromTheReference) {
  const Robot r = Robot::preset("ur5e");
  for (double q5 : {0.0, kPi, -kPi})
    expect_singular(r, (Vector6d() << 0.2, -1.0, 1.3, -0.5, q5, 0.7).finished(), kWristSingular);
  // Without a reference the free joint 6 is 0, and the pose is still met.
  const Vector6d q = (Vector6d() << 0.2, -1.0, 1.3, -0.5, 0.0, 0.7).finished();
  const IkSolution s = solve_ik(r, r.fk(q));
  for (int b = 0; b < kBranches; ++b)
    if (s.reachable[b] && (s.singular[b] & kWristSingular)) {
      EXPECT_EQ(s.q[b][5], 0.0);
      EXPECT_LT(pose_error(r.fk(s.q[b]), r.fk(q)), 1e-9);
    }
  // A regular pose is not flagged.
  const IkSolution regular = solve_ik(r, r.fk((Vector6d() << 0.2, -1.0, 1.3, -0.5, 0.9, 0.7).finished()));
  for (int b = 0; b < kBranches; ++b) EXPECT_EQ(regular.singular[b], 0) << b;
}

TEST(ThreeParallel, ElbowSingularPosesAreFlagged) {
  const Robot r = Robot::preset("ur10e");
  expect_singular(r, (Vector6d() << -0.4, -0.8, 0.0, 0.6, 1.0, -0.3).finished(), kElbowSingular);
}

TEST(ThreeParallel, ShoulderSingularPosesAreFlagged) {
  // The wrist point (frame 5's origin) in the plane of axes 1 and 2: found by bisection on
  // joint 2, where its distance from that plane changes sign.
  const Robot r = Robot::preset("ur5e");
  Vector6d q = (Vector6d() << 0.5, -1.2, 2.0, -0.4, 0.8, 0.2).finished();
  const auto side = [&](double q2) {
    Vector6d p = q;
    p[1] = q2;
    const std::array<Pose, kJoints + 1> f = r.frames(p);
    return f[5].topRightCorner<3, 1>().dot(f[1].block<3, 1>(0, 0));  // along x1, normal to that plane
  };
  double lo = -kPi, hi = 0;
  ASSERT_LT(side(lo) * side(hi), 0);
  for (int i = 0; i < 200 && hi - lo > 1e-15; ++i) {
    const double mid = 0.5 * (lo + hi);
    (side(lo) * side(mid) <= 0 ? hi : lo) = mid;
  }
  q[1] = 0.5 * (lo + hi);
  ASSERT_LT(std::abs(side(q[1])), 1e-12);
  expect_singular(r, q, kShoulderSingular);
}

TEST(ThreeParallel, BatchEntriesAgreeWithTheScalarSolver) {
  const Robot r = Robot::preset("ur5e").with_tool([] {
    Pose t = Pose::Identity();
    t(2, 3) = 0.12;
    return t;
  }());
  std::mt19937_64 rng(53);
  const std::size_t n = 257;
  std::vector<double> q(6 * n), poses(16 * n), fk_poses(16 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vector6d qi = random_within_limits(r, rng);
    Eigen::Map<Vector6d>(q.data() + 6 * i) = qi;
    Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(poses.data() + 16 * i) = r.fk(qi);
  }
  fk_batch(r, q.data(), n, fk_poses.data());
  for (std::size_t i = 0; i < 16 * n; ++i) ASSERT_NEAR(fk_poses[i], poses[i], 1e-12) << i;
  std::vector<double> angles(n * kBranches * kJoints);
  std::vector<std::uint8_t> valid(n * kBranches), reachable(n * kBranches), singular(n * kBranches);
  solve_ik_batch(r, poses.data(), n, IkBatchOutput{angles.data(), valid.data(), reachable.data(), singular.data()});
  for (std::size_t i = 0; i < n; ++i) {
    const IkSolution s =
        solve_ik(r, Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(poses.data() + 16 * i));
    for (int b = 0; b < kBranches; ++b) {
      const std::size_t k = i * kBranches + b;
      ASSERT_EQ(valid[k], s.valid[b]);
      ASSERT_EQ(reachable[k], s.reachable[b]);
      ASSERT_EQ(singular[k], s.singular[b]);
      // The SIMD kernel's angles (test_simd_three_parallel.cpp holds them to 1e-12 where the pose
      // is well-conditioned): here only that they are the same solution.
      if (s.reachable[b]) ASSERT_LT(angle_distance(Eigen::Map<const Vector6d>(&angles[k * kJoints]), s.q[b]), 1e-9);
    }
  }
  // One rotation, many positions: branch_validity and branch_angles.
  const Eigen::Matrix3d rotation = r.fk(random_within_limits(r, rng)).topLeftCorner<3, 3>();
  std::vector<double> positions(3 * n);
  for (std::size_t i = 0; i < n; ++i)
    Eigen::Map<Eigen::Vector3d>(positions.data() + 3 * i) = r.fk(random_within_limits(r, rng)).topRightCorner<3, 1>();
  std::vector<std::uint8_t> valid_only(n * kBranches);
  branch_validity(r, rotation, positions.data(), n, valid_only.data());
  branch_angles(r, rotation, positions.data(), n, angles.data(), valid.data(), singular.data());
  int any_valid = 0;
  for (std::size_t i = 0; i < n; ++i) {
    Pose pose = Pose::Identity();
    pose.topLeftCorner<3, 3>() = rotation;
    pose.topRightCorner<3, 1>() = Eigen::Map<const Eigen::Vector3d>(positions.data() + 3 * i);
    const IkSolution s = solve_ik(r, pose);
    for (int b = 0; b < kBranches; ++b) {
      ASSERT_EQ(valid_only[i * kBranches + b], s.valid[b]);
      ASSERT_EQ(valid[i * kBranches + b], s.valid[b]);
      any_valid += s.valid[b];
    }
  }
  EXPECT_GT(any_valid, 0);
}

TEST(ThreeParallel, ReachExcessIsZeroForReachedPosesAndGrowsBeyond) {
  const Robot r = Robot::preset("ur5e");
  std::mt19937_64 rng(59);
  for (int i = 0; i < 1000; ++i) {
    const Pose pose = r.fk(random_within_limits(r, rng));
    ASSERT_EQ(r.reach_excess(pose.topLeftCorner<3, 3>(), pose.topRightCorner<3, 1>()), 0.0);
  }
  EXPECT_GT(r.reach_excess(Eigen::Matrix3d::Identity(), Eigen::Vector3d(3, 0, 0)), 1.5);
}

}  // namespace
}  // namespace bezga
