// The one-dimensional search IK (axes 2 and 3 parallel, axes 5 and 6 meeting, no closed form):
// classification from the table and from a URDF's axes, FK against KDL, round trips on random
// in-limit configurations (every one found among the solutions, every returned branch on the
// pose), the refusal of an arm with neither pair, and the batch entries on the scalar search.
#include <gtest/gtest.h>

#include <cmath>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>
#include <random>
#include <string>
#include <vector>

#include "bezga/core/error.hpp"
#include "bezga/core/math.hpp"
#include "bezga/kinematics/ik.hpp"
#include "bezga/kinematics/robot.hpp"
#include "kinematics/ik_search.hpp"
#include "test_support.hpp"

#ifndef BEZGA_SOURCE_DIR
#error "BEZGA_SOURCE_DIR must be defined (tests/cpp/CMakeLists.txt)"
#endif

namespace bezga {
namespace {

using testing_support::pose_error;
using testing_support::random_within_limits;

std::string crx_urdf() { return std::string(BEZGA_SOURCE_DIR) + "/tests/data/urdf/crx10ia.urdf"; }

// The paper arm with its wrist pulled apart: axis 6 moved 0.05 m along axis 5 and axis 5 0.02 m
// off axis 4, so axes 4, 5 and 6 no longer meet, while axes 5 and 6 still do.
Robot offset_paper_arm() {
  const Robot paper = Robot::preset("paper-limited");
  DHTable dh = paper.dh();
  dh.a[3] = 0.02;
  dh.d[4] = 0.05;
  return Robot(dh, paper.limits(), "offset-paper");
}

Pose search_kdl_fk(const KDL::Chain& chain, const Vector6d& q) {
  KDL::ChainFkSolverPos_recursive solver(chain);
  KDL::JntArray jq(kJoints);
  for (int j = 0; j < kJoints; ++j) jq(j) = q[j];
  KDL::Frame f;
  solver.JntToCart(jq, f);
  Pose t = Pose::Identity();
  for (int r = 0; r < 3; ++r) {
    t(r, 3) = f.p(r);
    for (int c = 0; c < 3; ++c) t(r, c) = f.M(r, c);
  }
  return t;
}

double wrapped_distance(const Vector6d& q, const Vector6d& p) {
  double worst = 0;
  for (int j = 0; j < kJoints; ++j) worst = std::max(worst, std::abs(wrap_angle(q[j] - p[j])));
  return worst;
}

TEST(SearchIk, OffsetWristIsTheSearchFamily) {
  const Robot r = offset_paper_arm();
  EXPECT_EQ(r.ik_family(), IkFamily::kSearchTwoIntersecting);
  EXPECT_STREQ(ik_method_name(r.ik_family()), "1-D search: two intersecting axes");
  EXPECT_EQ(Robot::from_urdf(crx_urdf()).ik_family(), IkFamily::kSearchTwoIntersecting);
  // The closed-form families stay as they were.
  EXPECT_EQ(Robot::preset("paper-limited").ik_family(), IkFamily::kSphericalWrist);
  EXPECT_EQ(Robot::preset("ur5e").ik_family(), IkFamily::kThreeParallelAxes);
}

TEST(SearchIk, ArmWithNeitherPairIsRefusedNamingTheTwoDimensionalSearch) {
  DHTable dh = Robot::preset("paper-limited").dh();
  dh.a[3] = 0.02, dh.d[4] = 0.05;
  dh.a[4] = 0.03;     // axes 5 and 6 apart
  dh.alpha[1] = 0.3;  // axes 2 and 3 not parallel
  JointLimits limits;
  limits.lower.fill(-kPi), limits.upper.fill(kPi);
  try {
    Robot r(dh, limits);
    ADD_FAILURE() << "accepted";
  } catch (const InvalidArgument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("for a spherical wrist"), std::string::npos) << m;
    EXPECT_NE(m.find("axes 2 and 3 are not parallel (robot.alpha[1] = 0.3)"), std::string::npos) << m;
    EXPECT_NE(m.find("needs a two-dimensional search, which is not built"), std::string::npos) << m;
  }
  dh.alpha[1] = 0;  // now only axes 5 and 6 miss
  try {
    Robot r(dh, limits);
    ADD_FAILURE() << "accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("axes 5 and 6 miss each other by 0.03 m (robot.a[4])"), std::string::npos)
        << e.what();
  }
}

TEST(SearchIk, FkAgreesWithKdl) {
  const Robot r = offset_paper_arm();
  KDL::Chain chain;
  for (int j = 0; j < kJoints; ++j)
    chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ),
                                  KDL::Frame::DH(r.dh().a[j], r.dh().alpha[j], r.dh().d[j], r.dh().offset[j])));
  std::mt19937_64 rng(5);
  for (int i = 0; i < 500; ++i) {
    const Vector6d q = random_within_limits(r, rng);
    ASSERT_LT(pose_error(r.fk(q), search_kdl_fk(chain, r.to_canonical(q))), 1e-12);
  }
  // The CRX from its URDF: bezga's D-H arm against KDL's own parse of the file.
  const Robot crx = Robot::from_urdf(crx_urdf());
  KDL::Tree tree;
  ASSERT_TRUE(kdl_parser::treeFromFile(crx_urdf(), tree));
  KDL::Chain crx_chain;
  ASSERT_TRUE(tree.getChain("base_link", "flange", crx_chain));
  for (int i = 0; i < 500; ++i) {
    const Vector6d q = random_within_limits(crx, rng);
    ASSERT_LT(pose_error(crx.fk(q), search_kdl_fk(crx_chain, q)), 1e-12);
  }
}

// n random in-limit configurations: each pose's solutions (search_ik_solutions) hold the
// configuration, each meets the pose, and on every tenth pose solve_ik with the configuration as
// reference returns it in a valid branch; returns the largest number of solutions of one pose, and
// in `missed` the configurations not found.
std::size_t search_round_trip(const Robot& r, int n, std::uint64_t seed, int& missed) {
  std::mt19937_64 rng(seed);
  std::size_t most = 0;
  int misses = 0, reference_misses = 0;
  for (int i = 0; i < n; ++i) {
    const Vector6d q = random_within_limits(r, rng);
    const Pose pose = r.fk(q);
    const std::vector<SearchSolution> all = search_ik_solutions(r.dh(), r.canonical_pose(pose));
    most = std::max(most, all.size());
    bool found = false;
    for (const SearchSolution& s : all) {
      Vector6d user;
      for (int j = 0; j < kJoints; ++j) user[j] = r.signs()[j] * (s.theta[j] - r.dh().offset[j]);
      EXPECT_LT(pose_error(r.fk(user), pose), 1e-9) << "pose " << i;
      found = found || wrapped_distance(user, q) < 1e-7;
    }
    misses += !found;
    if (i % 10 != 0) continue;
    const IkSolution with_reference = solve_ik(r, pose, &q);
    bool returned = false;
    for (int b = 0; b < kBranches; ++b) {
      if (!with_reference.reachable[b]) continue;
      EXPECT_LT(pose_error(r.fk(with_reference.q[b]), pose), 1e-9) << "pose " << i << " branch " << b;
      returned = returned || (with_reference.valid[b] && wrapped_distance(with_reference.q[b], q) < 1e-7);
    }
    reference_misses += !returned;
  }
  EXPECT_EQ(reference_misses, 0) << r.name();
  missed = misses;
  return most;
}

TEST(SearchIk, RoundTripsFindEveryConfiguration) {
  // Configurations whose joint 1 lies beside a fold of subproblem 4 or 3 (where its two solutions
  // meet and e is steep), or on an island of solutions narrower than the samples, were lost before
  // the search treated the folds (ik_search.cpp; the counts in bench/RESULTS.md).
  const int n = testing_support::kRoundTripSamples;
  int offset_missed = 0, crx_missed = 0;
  const std::size_t offset_most = search_round_trip(offset_paper_arm(), n, 11, offset_missed);
  const std::size_t crx_most = search_round_trip(Robot::from_urdf(crx_urdf()), n, 12, crx_missed);
  EXPECT_EQ(offset_missed, 0);
  EXPECT_EQ(crx_missed, 0);
  // A general 6R arm has at most 16 solutions; these have more than the eight branches hold.
  EXPECT_LE(offset_most, 16u);
  EXPECT_LE(crx_most, 16u);
  EXPECT_GT(crx_most, 8u);
}

// Configurations once missed: two roots within 1e-7 rad of a fold of the subproblems (e turns
// back between the fold and the first sample beside it; CRX and the offset paper arm), and three
// roots within one sample interval (CRX). Each must be among the pose's solutions.
TEST(SearchIk, RootsBesideAFoldAndThreeInOneSampleAreFound) {
  const Robot crx = Robot::from_urdf(crx_urdf()), offset = offset_paper_arm();
  const std::vector<std::pair<const Robot*, Vector6d>> cases = {
      {&crx, (Vector6d() << 0.51951914142635092, -1.9450220391108308, 1.5935645587652874, -0.082710274275791473,
              -1.1977349633354, 1.353878093849592)
                 .finished()},
      {&crx, (Vector6d() << -0.082093308070009918, 0.89797433491786904, 1.767763026051443, -2.6522469296758149,
              2.9553005447840786, 2.4424437775954919)
                 .finished()},
      {&offset, (Vector6d() << 0.91411425126944978, 0.27399464545789654, 1.2479061315234832, -2.9632290975780764,
                 -1.5212242656815138, 2.9169354268007064)
                    .finished()},
  };
  for (const auto& [r, q] : cases) {
    const std::vector<SearchSolution> all = search_ik_solutions(r->dh(), r->canonical_pose(r->fk(q)));
    double nearest = 1e9;
    for (const SearchSolution& s : all) {
      Vector6d user;
      for (int j = 0; j < kJoints; ++j) user[j] = r->signs()[j] * (s.theta[j] - r->dh().offset[j]);
      nearest = std::min(nearest, wrapped_distance(user, q));
    }
    EXPECT_LT(nearest, 1e-7) << r->name() << " q = " << q.transpose();
  }
}

// The numerical Jacobian's determinant (position and rotation rows) of the arm at q.
double search_jacobian_determinant(const Robot& r, const Vector6d& q) {
  Eigen::Matrix<double, 6, 6> j;
  const double step = 1e-6;
  const Eigen::Matrix3d r0 = r.fk(q).topLeftCorner<3, 3>();
  for (int c = 0; c < kJoints; ++c) {
    Vector6d up = q, down = q;
    up[c] += step, down[c] -= step;
    const Pose a = r.fk(up), b = r.fk(down);
    j.block<3, 1>(0, c) = (a.topRightCorner<3, 1>() - b.topRightCorner<3, 1>()) / (2 * step);
    const Eigen::Matrix3d w = (a.topLeftCorner<3, 3>() - b.topLeftCorner<3, 3>()) / (2 * step) * r0.transpose();
    j(3, c) = w(2, 1), j(4, c) = w(0, 2), j(5, c) = w(1, 0);
  }
  return j.determinant();
}

TEST(SearchIk, TangentialRootAtASingularConfigurationIsFound) {
  // Joint 5 moved to where the Jacobian is singular: two solutions meet there, and on its
  // sub-branch e touches 0 without changing sign (a double root), away from the subproblems'
  // folds. The bisection on sign changes alone cannot find it; the search of e's extremum does.
  const Robot r = offset_paper_arm();
  Vector6d q;
  q << 0.3, -0.4, 0.5, 0.7, 0.1, 0.2;
  double lo = 0.1, hi = 0.16;
  const double det_lo = search_jacobian_determinant(r, q);
  q[4] = hi;
  ASSERT_NE(det_lo < 0, search_jacobian_determinant(r, q) < 0);
  for (int i = 0; i < 60; ++i) {
    q[4] = 0.5 * (lo + hi);
    ((search_jacobian_determinant(r, q) < 0) == (det_lo < 0) ? lo : hi) = q[4];
  }
  const Pose pose = r.fk(q);
  bool found = false;
  for (const SearchSolution& s : search_ik_solutions(r.dh(), r.canonical_pose(pose))) {
    Vector6d user;
    for (int j = 0; j < kJoints; ++j) user[j] = r.signs()[j] * (s.theta[j] - r.dh().offset[j]);
    EXPECT_LT(pose_error(r.fk(user), pose), 1e-9);
    // A double root is flat: the solution is found to about the square root of the precision.
    found = found || wrapped_distance(user, q) < 1e-6;
  }
  EXPECT_TRUE(found);
}

TEST(SearchIk, WithoutReferenceEveryReturnedBranchIsOnThePose) {
  const Robot r = Robot::from_urdf(crx_urdf());
  std::mt19937_64 rng(13);
  for (int i = 0; i < 300; ++i) {
    const Vector6d q = random_within_limits(r, rng);
    const Pose pose = r.fk(q);
    const IkSolution s = solve_ik(r, pose);
    const std::size_t all = search_ik_solutions(r.dh(), r.canonical_pose(pose)).size();
    int reachable = 0;
    for (int b = 0; b < kBranches; ++b) {
      if (!s.reachable[b]) continue;
      ++reachable;
      EXPECT_LT(pose_error(r.fk(s.q[b]), pose), 1e-9);
      if (s.valid[b]) {
        EXPECT_TRUE(r.within_limits(s.q[b]));
      }
    }
    EXPECT_EQ(reachable, static_cast<int>(std::min<std::size_t>(all, kBranches)));
  }
}

TEST(SearchIk, BatchEntriesAreTheScalarSearch) {
  const Robot r = Robot::from_urdf(crx_urdf());
  std::mt19937_64 rng(14);
  const int n = 40;
  std::vector<double> poses(16 * n);
  for (int i = 0; i < n; ++i)
    Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(poses.data() + 16 * i) =
        r.fk(random_within_limits(r, rng));
  std::vector<double> q(n * kBranches * kJoints);
  std::vector<std::uint8_t> valid(n * kBranches);
  solve_ik_batch(r, poses.data(), n, q.data(), valid.data());
  std::vector<std::uint8_t> validity(n * kBranches);
  const Eigen::Matrix3d rotation =
      Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(poses.data()).topLeftCorner<3, 3>();
  std::vector<double> positions(3 * n);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) positions[3 * i + k] = poses[16 * i + 4 * k + 3];
  branch_validity(r, rotation, positions.data(), n, validity.data());
  for (int i = 0; i < n; ++i) {
    const IkSolution s =
        solve_ik(r, Pose(Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(poses.data() + 16 * i)));
    Pose fixed = Pose::Identity();
    fixed.topLeftCorner<3, 3>() = rotation;
    fixed.topRightCorner<3, 1>() = Eigen::Map<const Eigen::Vector3d>(positions.data() + 3 * i);
    const IkSolution v = solve_ik(r, fixed);
    for (int b = 0; b < kBranches; ++b) {
      EXPECT_EQ(valid[i * kBranches + b], s.valid[b]);
      EXPECT_EQ(validity[i * kBranches + b], v.valid[b]);
      for (int j = 0; j < kJoints; ++j) {
        const double x = q[(i * kBranches + b) * kJoints + j];
        EXPECT_TRUE(std::isnan(x) ? std::isnan(s.q[b][j]) : x == s.q[b][j]);
      }
    }
  }
}

}  // namespace
}  // namespace bezga
