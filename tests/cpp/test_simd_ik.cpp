// branch_validity() on every SIMD variant this build and CPU can run, against the scalar
// reference solve_ik(). Variants are forced through the BEZGA_SIMD environment variable,
// which simd/variant.cpp reads on every call.
//
// What "agree" means: the kernel computes the same angles with xsimd's atan2/asin/sincos,
// which differ from std's by an ulp or so, so a branch whose angle sits right at a limit edge
// may legitimately come out the other way. A branch counts as "at an edge" when moving any of
// the reference's joint angles by 1e-9 changes Robot::joint_within_limits for it; everywhere
// else the decisions must be identical, and edge cases must stay rare.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "bezga/core/math.hpp"
#include "bezga/kinematics/ik.hpp"
#include "bezga/kinematics/robot.hpp"
#include "forced_variant.hpp"

namespace bezga {
namespace {

constexpr double kEdge = 1e-9;

using testing_support::ForcedVariant;
using testing_support::runnable_variants;

// The test robots. "offsets": joint offsets, a lateral shoulder offset d2 + d3 = 0.03, J6 over
// [-2pi, 2pi] (a full turn twice: never limiting) and J4 narrowed so that its angle is checked.
// "mirrored": the opposite alpha signs, a tool with a6, d6 and alpha6 != 0, and J4/J6 short of
// a full turn so that the kernel computes theta4 and theta6 too (J5 admits theta5 = pi, where the
// wrist-singular theta6 takes the other formula). "tilted": mirrored with alpha3
// 5e-10 off -pi/2 (within the 1e-9 the model accepts), so cos(alpha3) is far from the
// rounding of cos(pi/2).
Robot test_robot(const std::string& name) {
  if (name == "paper" || name == "paper-limited") return Robot::preset(name);
  if (name == "offsets") {
    DHTable dh = Robot::preset("paper").dh();
    dh.offset = {0.3, -kPi / 2, 0.1, 0.2, -0.2, 0.5};
    dh.d[1] = 0.05;
    dh.d[2] = -0.02;
    JointLimits lim = Robot::preset("paper-limited").limits();
    lim.lower[3] = -2.8, lim.upper[3] = 3.0;
    lim.lower[5] = -2 * kPi, lim.upper[5] = 2 * kPi;
    return Robot(dh, lim, name);
  }
  DHTable dh;
  dh.alpha = {-kPi / 2, 0, -kPi / 2, kPi / 2, -kPi / 2, 0.3};
  if (name == "tilted") dh.alpha[2] += 5e-10;
  dh.a = {0.05, 0.35, 0.02, 0, 0, 0.01};
  dh.d = {0.4, 0.02, 0.0, 0.28, 0, 0.09};
  dh.offset = {-0.4, 0.2, -0.3, 0.7, 0.1, -0.6};
  JointLimits lim;
  lim.lower = {-2.9, -2.0, -2.5, -1.5, -2.0, -2.5};
  lim.upper = {2.9, 1.2, 2.7, 2.9, 3.5, 1.0};  // J5 reaches theta5 = pi
  return Robot(dh, lim, name);
}
const std::vector<std::string> kRobots = {"paper", "paper-limited", "offsets", "mirrored", "tilted"};

Pose pose_of(const Eigen::Matrix3d& r, const double* p) {
  Pose t = Pose::Identity();
  t.topLeftCorner<3, 3>() = r;
  t.topRightCorner<3, 1>() = Eigen::Map<const Eigen::Vector3d>(p);
  return t;
}

struct Reference {
  std::vector<std::uint8_t> valid, at_edge;  // n x 8
  std::size_t valid_count = 0, edge_count = 0;
};

Reference reference(const Robot& robot, const Eigen::Matrix3d& rotation, const std::vector<double>& positions) {
  const std::size_t n = positions.size() / 3;
  Reference ref;
  ref.valid.resize(8 * n);
  ref.at_edge.resize(8 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const IkSolution s = solve_ik(robot, pose_of(rotation, &positions[3 * i]));
    for (int b = 0; b < kBranches; ++b) {
      bool edge = false;
      if (s.reachable[b])
        for (int j = 0; j < kJoints; ++j) {
          const bool here = robot.joint_within_limits(j, s.q[b][j]);
          edge = edge || here != robot.joint_within_limits(j, s.q[b][j] + kEdge) ||
                 here != robot.joint_within_limits(j, s.q[b][j] - kEdge);
        }
      ref.valid[8 * i + b] = s.valid[b];
      ref.at_edge[8 * i + b] = edge;
      ref.valid_count += s.valid[b];
      ref.edge_count += edge;
    }
  }
  return ref;
}

// Runs branch_validity on `variant` and counts decisions that differ from the reference away
// from limit edges; reports the first few.
std::size_t disagreements(const std::string& variant, const Robot& robot, const Eigen::Matrix3d& rotation,
                          const std::vector<double>& positions, const Reference& ref) {
  const std::size_t n = positions.size() / 3;
  std::vector<std::uint8_t> valid(8 * n, 7);
  {
    ForcedVariant forced(variant);
    EXPECT_EQ(simd_variant(), variant);
    branch_validity(robot, rotation, positions.data(), n, valid.data());
  }
  std::size_t bad = 0;
  for (std::size_t k = 0; k < 8 * n; ++k) {
    EXPECT_TRUE(valid[k] == 0 || valid[k] == 1) << "byte " << k << " = " << int(valid[k]);
    if (valid[k] == ref.valid[k] || ref.at_edge[k]) continue;
    if (++bad <= 5) {
      const double* p = &positions[3 * (k / 8)];
      ADD_FAILURE() << variant << " on " << robot.name() << ": point " << k / 8 << " (" << p[0] << ", " << p[1] << ", "
                    << p[2] << ") branch " << kBranchNames[k % 8] << ": kernel " << int(valid[k]) << ", reference "
                    << int(ref.valid[k]);
    }
  }
  return bad;
}

std::vector<double> random_positions(std::size_t n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> xy(-0.8, 0.8), z(-0.3, 1.1);
  std::vector<double> p(3 * n);
  for (std::size_t i = 0; i < n; ++i) p[3 * i] = xy(rng), p[3 * i + 1] = xy(rng), p[3 * i + 2] = z(rng);
  return p;
}

std::vector<Eigen::Matrix3d> test_rotations(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  // R = I puts theta4 at exactly +-pi up to the rounding of cos(pi/2): atan2 of a +-1e-17.
  std::vector<Eigen::Matrix3d> r = {Eigen::Matrix3d::Identity(), rpy_to_rotation(0.2, -0.3, 0.5),
                                    rpy_to_rotation(kPi, 0, 0), rpy_to_rotation(0, kPi / 2, 0),
                                    rpy_to_rotation(1.1, 0.4, -2.3)};
  for (int i = 0; i < 2; ++i) r.push_back(rpy_to_rotation(angle(rng), angle(rng), angle(rng)));
  return r;
}

// Positions sharing one rotation that all put theta5 at exactly `theta5` (0 or pi):
// R = R03(t1, t2 + t3) Rz(t4) N0 Rz(t6) Rx(alpha6) is then fixed by t1 and t2 + t3, so vary t2
// with t2 + t3 held.
std::vector<double> wrist_singular_positions(const Robot& robot, double theta5, int count, std::mt19937_64& rng,
                                             Eigen::Matrix3d& rotation) {
  std::uniform_real_distribution<double> u(-1, 1);
  Vector6d q;
  for (int j = 0; j < kJoints; ++j) q[j] = 1.2 * u(rng);
  q[3] = kPi * u(rng);
  q[4] = theta5 - robot.dh().offset[4];
  rotation = robot.fk(q).topLeftCorner<3, 3>();
  const double t23 = q[1] + q[2];
  std::vector<double> positions;
  for (int i = 0; i < count; ++i) {
    Vector6d qi = q;
    qi[1] = q[1] + 0.8 * u(rng);
    qi[2] = t23 - qi[1];
    const Eigen::Vector3d p = robot.fk(qi).topRightCorner<3, 1>();
    positions.insert(positions.end(), {p.x(), p.y(), p.z()});
  }
  return positions;
}

class SimdIk : public ::testing::TestWithParam<std::string> {};

TEST_P(SimdIk, EveryVariantAgreesWithTheReferenceOnRandomPoints) {
  const Robot robot = test_robot(GetParam());
  const std::vector<std::string> variants = runnable_variants();
  std::mt19937_64 rng(42);
  const std::size_t per_rotation = 20000;  // x 7 rotations = 140k points
  std::size_t total = 0, valid = 0, edges = 0;
  for (const Eigen::Matrix3d& rotation : test_rotations(rng)) {
    const std::vector<double> positions = random_positions(per_rotation, rng);
    const Reference ref = reference(robot, rotation, positions);
    for (const std::string& v : variants) EXPECT_EQ(disagreements(v, robot, rotation, positions, ref), 0u) << v;
    total += 8 * per_rotation, valid += ref.valid_count, edges += ref.edge_count;
  }
  // Not vacuous, and the edge allowance excuses almost nothing.
  EXPECT_GT(valid, total / 50) << "too few valid branches for a meaningful comparison";
  EXPECT_LT(edges, total / 10000) << "edge allowance applied to " << edges << " of " << total;
  std::cout << robot.name() << ": " << valid << " of " << total << " branches valid, " << edges << " at an edge\n";
}

// Families of points exactly at the singularities, where the scalar code takes free angles
// from the reference (0): wrist centre on the base axis, sin theta5 = 0, arm stretched.
class SimdIkSingular : public ::testing::TestWithParam<std::string> {};

TEST_P(SimdIkSingular, EveryVariantAgreesAtSingularities) {
  const Robot robot = test_robot(GetParam());
  const DHTable& dh = robot.dh();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  struct Family {
    const char* what;
    Eigen::Matrix3d rotation;
    std::vector<double> positions;
    std::uint8_t flag;
  };
  std::vector<Family> families;

  // Shoulder: p = R * tool + (0, 0, z) puts the wrist centre exactly on the axis (out of
  // reach with a lateral offset, so only without one).
  const bool lateral = std::abs(robot.geometry().lateral) > 0;
  for (const Eigen::Matrix3d& r :
       std::vector<Eigen::Matrix3d>{Eigen::Matrix3d::Identity(), rpy_to_rotation(0.3, 1.2, -0.4)}) {
    if (lateral) break;
    Family f{"shoulder", r, {}, kShoulderSingular};
    const Eigen::Vector3d w = r * robot.geometry().tool_in_wrist;
    for (int i = 0; i < 400; ++i) {
      const double z = dh.d[0] + 0.6 * u(rng);
      f.positions.insert(f.positions.end(), {w.x(), w.y(), w.z() + z});
    }
    families.push_back(f);
  }
  // Wrist: theta4 + theta6 spread over a full turn, so that theta6 (theta4 from the
  // reference) lands on both sides of J6's limits.
  for (int family = 0; family < 60; ++family) {
    Family f{"wrist", Eigen::Matrix3d::Identity(), {}, kWristSingular};
    f.positions = wrist_singular_positions(robot, family % 2 == 0 ? 0.0 : kPi, 20, rng, f.rotation);
    families.push_back(f);
  }
  // Elbow: theta3 = -phi3 stretches the arm; the wrist centre is frame 4's origin.
  {
    const Eigen::Matrix3d r = rpy_to_rotation(0.5, -0.2, 0.9);
    Family f{"elbow", r, {}, kElbowSingular};
    for (int i = 0; i < 400; ++i) {
      Vector6d q = Vector6d::Zero();
      q[0] = 2 * u(rng), q[1] = 1.5 * u(rng);
      q[2] = -robot.geometry().forearm_angle - dh.offset[2];
      const Eigen::Vector3d p = robot.frames(q)[4].topRightCorner<3, 1>() + r * robot.geometry().tool_in_wrist;
      f.positions.insert(f.positions.end(), {p.x(), p.y(), p.z()});
    }
    families.push_back(f);
  }

  for (const Family& f : families) {
    std::size_t singular = 0;
    const std::size_t n = f.positions.size() / 3;
    for (std::size_t i = 0; i < n; ++i) {
      const IkSolution s = solve_ik(robot, pose_of(f.rotation, &f.positions[3 * i]));
      for (int b = 0; b < kBranches; ++b) singular += s.reachable[b] && (s.singular[b] & f.flag);
    }
    EXPECT_GT(singular, n / 2) << f.what << ": the family should be singular";
    const Reference ref = reference(robot, f.rotation, f.positions);
    for (const std::string& v : runnable_variants())
      EXPECT_EQ(disagreements(v, robot, f.rotation, f.positions, ref), 0u) << f.what << " on " << v;
  }
}

std::string test_name(const ::testing::TestParamInfo<std::string>& info) {
  std::string name = info.param;
  for (char& c : name)
    if (c == '-') c = '_';
  return name;
}
INSTANTIATE_TEST_SUITE_P(Robots, SimdIk, ::testing::ValuesIn(kRobots), test_name);
// Not "tilted": its closed form is not exact, so its FK poses are not exactly singular.
INSTANTIATE_TEST_SUITE_P(Robots, SimdIkSingular, ::testing::Values("paper", "paper-limited", "offsets", "mirrored"),
                         test_name);

// At a wrist singularity theta4 comes from the reference, so q4 = 0 exactly, in both codes.
// With a J4 limit at exactly 0 that is an exact limit touch: kLimitTolerance keeps it inside,
// and here (no rounding anywhere) the kernel must agree without the edge allowance.
TEST(SimdIkEdges, ALimitTouchedExactlyCountsAsInside) {
  const Robot base = test_robot("mirrored");
  for (int side = 0; side < 2; ++side) {
    JointLimits lim = base.limits();
    lim.lower[3] = side == 0 ? 0.0 : -2.9;
    lim.upper[3] = side == 0 ? 2.9 : 0.0;
    const Robot robot(base.dh(), lim, "mirrored-J4-edge");
    std::mt19937_64 rng(13 + side);
    std::size_t touching = 0;
    for (int family = 0; family < 30; ++family) {
      Eigen::Matrix3d rotation;
      const std::vector<double> positions = wrist_singular_positions(robot, 0.0, 8, rng, rotation);
      const std::size_t n = positions.size() / 3;
      std::vector<std::uint8_t> expected(8 * n);
      for (std::size_t i = 0; i < n; ++i) {
        const IkSolution s = solve_ik(robot, pose_of(rotation, &positions[3 * i]));
        for (int b = 0; b < kBranches; ++b) {
          expected[8 * i + b] = s.valid[b];
          touching += s.valid[b] && (s.singular[b] & kWristSingular) && s.q[b][3] == 0.0;
        }
      }
      for (const std::string& v : runnable_variants()) {
        ForcedVariant forced(v);
        std::vector<std::uint8_t> valid(8 * n);
        branch_validity(robot, rotation, positions.data(), n, valid.data());
        for (std::size_t k = 0; k < 8 * n; ++k) ASSERT_EQ(valid[k], expected[k]) << v << " byte " << k;
      }
    }
    EXPECT_GT(touching, 20u) << "the family should touch the J4 limit with valid branches";
  }
}

TEST(SimdIkTails, EveryLengthAndAlignmentMatchesAndNothingPastTheEndIsWritten) {
  const Robot robot = test_robot("paper-limited");
  const Eigen::Matrix3d rotation = rpy_to_rotation(0.2, -0.3, 0.5);
  std::mt19937_64 rng(11);
  // Denser around the arm, so that short runs contain valid branches.
  std::uniform_real_distribution<double> xy(-0.5, 0.5), z(0.1, 0.8);
  std::vector<double> positions(3 * 24);
  for (double& c : positions) c = xy(rng);
  for (std::size_t i = 0; i < 24; ++i) positions[3 * i + 2] = z(rng);
  const Reference ref = reference(robot, rotation, positions);
  ASSERT_GT(ref.valid_count, 10u);
  for (const std::string& v : runnable_variants()) {
    ForcedVariant forced(v);
    for (std::size_t start = 0; start < 4; ++start)
      for (std::size_t n = 0; n <= 17; ++n) {
        std::vector<std::uint8_t> valid(8 * n + 16, 0xAB);
        branch_validity(robot, rotation, positions.data() + 3 * start, n, valid.data());
        for (std::size_t k = 0; k < 8 * n; ++k)
          if (!ref.at_edge[8 * start + k])
            ASSERT_EQ(valid[k], ref.valid[8 * start + k]) << v << " n " << n << " start " << start << " byte " << k;
        for (std::size_t k = 8 * n; k < valid.size(); ++k)
          ASSERT_EQ(valid[k], 0xAB) << v << " wrote past the end, n " << n;
      }
    branch_validity(robot, rotation, nullptr, 0, nullptr);  // n = 0 touches nothing
  }
}

TEST(SimdIkTails, NonFinitePositionsHaveNoValidBranch) {
  const Robot robot = test_robot("paper");  // no limits at all: only reach decides
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> positions;
  for (int i = 0; i < 16; ++i) {
    double p[3] = {0.3, 0.1, 0.5};  // reachable
    if (i % 2 == 0) p[i / 2 % 3] = i % 4 == 0 ? nan : (i % 8 == 2 ? inf : -inf);
    positions.insert(positions.end(), p, p + 3);
  }
  const Reference ref = reference(robot, Eigen::Matrix3d::Identity(), positions);
  for (const std::string& v : runnable_variants()) {
    EXPECT_EQ(disagreements(v, robot, Eigen::Matrix3d::Identity(), positions, ref), 0u) << v;
  }
  for (int i = 0; i < 16; ++i)
    for (int b = 0; b < kBranches; ++b)
      if (i % 2 == 0) EXPECT_EQ(ref.valid[8 * i + b], 0) << i;
  EXPECT_GT(ref.valid_count, 0u);
}

TEST(SimdIkDispatch, DefaultIsTheBestVariantAndTheEnvironmentCanOnlyLowerIt) {
  const std::vector<std::string> variants = runnable_variants();
  ASSERT_FALSE(variants.empty());
  EXPECT_EQ(variants.front(), "scalar");
  const std::string best = variants.back();
  {
    ForcedVariant forced("no-such-variant");
    EXPECT_EQ(simd_variant(), best) << "unknown values are ignored";
  }
  ForcedVariant cleared(nullptr);
  EXPECT_EQ(simd_variant(), best);
  std::cout << "SIMD variants runnable here: " << ::testing::PrintToString(variants) << ", default " << best << "\n";
}

}  // namespace
}  // namespace bezga
