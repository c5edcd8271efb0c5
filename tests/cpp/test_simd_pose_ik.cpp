// The general-pose batch IK (solve_ik_batch, simd/pose_kernel.hpp) and the batch FK (fk_batch,
// simd/fk_kernel.hpp) on every SIMD variant this build and CPU run, against the scalar
// references solve_ik, Robot::fk / frames and KDL.
//
// What "agree" means for the IK: the same reachability and singularity flags; the same
// validity except where a joint angle sits within 1e-9 of a limit edge (the kernel's
// trigonometry is xsimd's, not std's, so such a branch may go either way); and the same angles
// to kAngleTolerance. Where the pose is ill-conditioned (near a singularity the angles of any
// closed form move by rounding / distance to it: at an elbow singularity theta3 is a square
// root of a rounding error) the angles may differ more, but then the kernel's solution must
// still reach the pose (FK residual <= kResidual); such branches must be rare in random
// poses. Flag differences are allowed only where a pose sits within rounding of a threshold,
// and must stay rare too.
#include <gtest/gtest.h>

#include <omp.h>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iostream>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "bezga/core/error.hpp"
#include "bezga/core/math.hpp"
#include "bezga/kinematics/fk.hpp"
#include "bezga/kinematics/ik.hpp"
#include "bezga/kinematics/kernel_items.hpp"
#include "bezga/kinematics/robot.hpp"
#include "forced_variant.hpp"

namespace bezga {
namespace {

using testing_support::ForcedVariant;
using testing_support::runnable_variants;

constexpr double kPoseEdge = 1e-9;
constexpr double kAngleTolerance = 1e-11;
constexpr double kResidual = 1e-9;

// The mirrored test arm: alpha signs flipped, a tool offset, alpha6 != 0, limits not symmetric.
DHTable mirrored_dh() {
  DHTable m;
  m.alpha = {-kPi / 2, 0, -kPi / 2, kPi / 2, -kPi / 2, 0.3};
  m.a = {0.05, 0.35, 0.02, 0, 0, 0.01};
  m.d = {0.4, 0.02, 0.0, 0.28, 0, 0.09};
  m.offset = {-0.4, 0.2, -0.3, 0.7, 0.1, -0.6};
  return m;
}

JointLimits mirrored_limits() {
  JointLimits ml;
  ml.lower = {-2.9, -2.0, -2.5, -1.5, -2.0, -2.5};
  ml.upper = {2.9, 1.2, 2.7, 2.9, 3.5, 1.0};
  return ml;
}

// Every preset (the industrial ones too, as they are added), and the awkward test arms of
// test_simd_ik.cpp: joint offsets with a lateral shoulder offset, and mirrored alpha signs
// with a tool offset and alpha6 != 0.
std::vector<Robot> test_robots() {
  std::vector<Robot> robots;
  for (const std::string& name : Robot::preset_names()) robots.push_back(Robot::preset(name));
  DHTable dh = Robot::preset("paper").dh();
  dh.offset = {0.3, -kPi / 2, 0.1, 0.2, -0.2, 0.5};
  dh.d[1] = 0.05, dh.d[2] = -0.02;
  JointLimits lim = Robot::preset("paper-limited").limits();
  lim.lower[3] = -2.8, lim.upper[3] = 3.0;
  robots.emplace_back(dh, lim, "offsets");
  robots.emplace_back(mirrored_dh(), mirrored_limits(), "mirrored");
  return robots;
}

Pose rigid(const Eigen::Matrix3d& r, const Eigen::Vector3d& t) {
  Pose p = Pose::Identity();
  p.topLeftCorner<3, 3>() = r;
  p.topRightCorner<3, 1>() = t;
  return p;
}

// A copy of `robot` under another name (the IK compares name the robot in their messages).
Robot renamed(const Robot& robot, const std::string& name) {
  return Robot(robot.dh(), robot.limits(), robot.signs(), name)
      .with_mount_and_flange(robot.mount(), robot.flange())
      .with_base(robot.base())
      .with_tool(robot.tool());
}

// Robots the kernels reach only through the mapping layer (simd/ik_batch.cpp, simd/fk_batch.cpp):
// frames, reversed joints, joints 2 and 3 antiparallel, and all of them at once. (Some presets in test_robots()
// have reversed joints too.) The frames are rigid transforms with every entry non-trivial.
std::vector<Robot> mapped_robots() {
  const Pose base = rigid(rpy_to_rotation(0.3, -0.2, 0.7), {0.3, -0.2, 0.1});
  const Pose tool = rigid(rpy_to_rotation(-0.4, 0.25, -0.2), {0.02, -0.01, 0.12});
  const Pose mount = rigid(rpy_to_rotation(0.0, 0.0, 0.5), {0.0, 0.0, 0.05});
  const Pose flange = rigid(rpy_to_rotation(0.1, 0.0, 0.0), {0.0, 0.0, 0.01});
  std::vector<Robot> robots;
  robots.push_back(renamed(Robot::preset("paper-limited"), "paper-limited with base").with_base(base));
  robots.push_back(renamed(Robot::preset("paper-limited"), "paper-limited with tool").with_tool(tool));
  // A KUKA preset (its joints 1, 4 and 6 reversed) mounted, with a tool, and URDF-style frames.
  robots.push_back(renamed(Robot::preset("kuka-kr6-r700-sixx"), "kr6 with base, tool, mount and flange")
                       .with_base(base)
                       .with_tool(tool)
                       .with_mount_and_flange(mount, flange));
  // Reversed joints only (no frames), on the mirrored arm with limits that are not symmetric.
  robots.emplace_back(mirrored_dh(), mirrored_limits(), Joints{-1, 1, -1, -1, 1, -1}, "reversed");
  // Joints 2 and 3 antiparallel (alpha_2 = pi: folded into joint 3 reversed), with a tool.
  DHTable a = Robot::preset("paper").dh();
  a.alpha[1] = kPi;
  a.d[2] = 0.03;
  a.offset[2] = 0.2;
  robots.push_back(Robot(a, Robot::preset("paper-limited").limits(), "antiparallel").with_tool(tool));
  return robots;
}

Eigen::Matrix3d random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
  return q.normalized().toRotationMatrix();
}

Vector6d random_q(const Robot& robot, std::mt19937_64& rng, double widen = 0.3) {
  Vector6d q;
  for (int j = 0; j < kJoints; ++j) {
    std::uniform_real_distribution<double> u(std::max(-kPi, robot.limits().lower[j]) - widen,
                                             std::min(kPi, robot.limits().upper[j]) + widen);
    q[j] = u(rng);
  }
  return q;
}

void append(std::vector<double>& poses, const Pose& t) {
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) poses.push_back(t(r, c));
}

// Random poses: half from FK of random joint vectors (mostly reachable), half a random
// rotation at a random position around the arm (many out of reach).
std::vector<double> random_poses(const Robot& robot, std::size_t n, std::mt19937_64& rng) {
  std::vector<double> poses;
  poses.reserve(16 * n);
  std::uniform_real_distribution<double> xy(-1.0, 1.0), z(-0.5, 1.5);
  for (std::size_t i = 0; i < n; ++i) {
    if (i % 2 == 0) {
      append(poses, robot.fk(random_q(robot, rng)));
    } else {
      Pose t = Pose::Identity();
      t.topLeftCorner<3, 3>() = random_rotation(rng);
      t.topRightCorner<3, 1>() = Eigen::Vector3d(xy(rng), xy(rng), z(rng));
      append(poses, t);
    }
  }
  return poses;
}

struct Batch {
  std::vector<double> q;
  std::vector<std::uint8_t> valid, reachable, singular;
  explicit Batch(std::size_t n) : q(48 * n, -7.0), valid(8 * n, 7), reachable(8 * n, 7), singular(8 * n, 7) {}
  IkBatchOutput out() { return {q.data(), valid.data(), reachable.data(), singular.data()}; }
};

struct Agreement {
  std::size_t branches = 0, reachable = 0, valid = 0, edges = 0, flag_differences = 0, reach_differences = 0,
              valid_differences = 0, angle_failures = 0, ill_conditioned = 0;
  double worst_regular = 0, worst_singular = 0, worst_residual = 0;
};

bool at_edge(const Robot& robot, const Vector6d& q) {
  for (int j = 0; j < kJoints; ++j) {
    const bool here = robot.joint_within_limits(j, q[j]);
    if (here != robot.joint_within_limits(j, q[j] + kPoseEdge) ||
        here != robot.joint_within_limits(j, q[j] - kPoseEdge))
      return true;
  }
  return false;
}

// Runs solve_ik_batch on `variant` and compares it with solve_ik pose by pose.
Agreement compare(const std::string& variant, const Robot& robot, const std::vector<double>& poses,
                  const Vector6d* reference, const std::string& what, double residual = kResidual,
                  bool report_valid_differences = true) {
  const std::size_t n = poses.size() / 16;
  Batch b(n);
  {
    ForcedVariant forced(variant);
    EXPECT_EQ(simd_variant(), variant);
    solve_ik_batch(robot, poses.data(), n, b.out(), reference ? reference->data() : nullptr);
  }
  Agreement a;
  for (std::size_t i = 0; i < n; ++i) {
    const Pose pose = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(&poses[16 * i]);
    const IkSolution s = solve_ik(robot, pose, reference);
    for (int br = 0; br < kBranches; ++br) {
      const std::size_t k = 8 * i + br;
      ++a.branches;
      if (b.reachable[k] != s.reachable[br]) {
        ++a.reach_differences;
        continue;
      }
      if (!s.reachable[br]) {
        for (int j = 0; j < kJoints; ++j) EXPECT_TRUE(std::isnan(b.q[6 * k + j])) << what << " pose " << i;
        EXPECT_EQ(b.valid[k], 0);
        continue;
      }
      ++a.reachable;
      a.valid += s.valid[br];
      if (b.singular[k] != s.singular[br]) {
        ++a.flag_differences;
        continue;
      }
      const bool edge = at_edge(robot, s.q[br]);
      a.edges += edge;
      if (b.valid[k] != s.valid[br] && !edge) {
        if (++a.valid_differences <= 3 && report_valid_differences)
          ADD_FAILURE() << variant << " " << what << " on " << robot.name() << ": pose " << i << " branch "
                        << kBranchNames[br] << " valid " << int(b.valid[k]) << " vs " << s.valid[br];
      }
      const bool elbow = s.singular[br] != 0;
      double err = 0;
      for (int j = 0; j < kJoints; ++j) {
        double d = std::abs(b.q[6 * k + j] - s.q[br][j]);
        // Without a reference both wrap into (-pi, pi]: an angle at the seam may land on either side.
        if (!reference) d = std::min(d, std::abs(wrap_angle(b.q[6 * k + j] - s.q[br][j])));
        err = std::max(err, d);
      }
      double& worst = elbow ? a.worst_singular : a.worst_regular;
      worst = std::max(worst, err);
      bool ok = err <= kAngleTolerance;
      if (!ok) {
        const Vector6d qk = Eigen::Map<const Vector6d>(&b.q[6 * k]);
        a.worst_residual = std::max(a.worst_residual, (robot.fk(qk) - pose).cwiseAbs().maxCoeff());
        ok = (robot.fk(qk) - pose).cwiseAbs().maxCoeff() <= residual;
        a.ill_conditioned += ok;
      }
      if (!ok) {
        if (++a.angle_failures <= 3)
          ADD_FAILURE() << variant << " " << what << " on " << robot.name() << ": pose " << i << " branch "
                        << kBranchNames[br] << " angles differ by " << err << " (flags " << int(s.singular[br]) << ")\n"
                        << "kernel " << Eigen::Map<const Vector6d>(&b.q[6 * k]).transpose() << "\nsolve_ik "
                        << s.q[br].transpose();
      }
    }
  }
  return a;
}

void expect_agreement(const Agreement& a, const std::string& what, std::size_t rare_divisor, bool singular_family) {
  EXPECT_EQ(a.angle_failures, 0u) << what;
  if (!singular_family) EXPECT_LE(a.ill_conditioned, a.branches / 10000) << what;
  EXPECT_EQ(a.valid_differences, 0u) << what;
  EXPECT_LE(a.reach_differences + a.flag_differences, a.branches / rare_divisor)
      << what << ": " << a.reach_differences << " reachability and " << a.flag_differences
      << " singularity flag differences of " << a.branches;
}

// 100k poses per robot in the plain build; the sanitizer build (ASan at -O1, several times slower)
// runs 10k of them: it looks for memory and UB errors, which do not need the full count.
#if defined(__SANITIZE_ADDRESS__)
constexpr std::size_t kRandomPosesPerRobot = 10000;
#else
constexpr std::size_t kRandomPosesPerRobot = 100000;
#endif

// Every preset with kRandomPosesPerRobot poses, and the mapped robots with a quarter of that
// each (25k; the presets with reversed joints go through the mapping layer too).
std::vector<std::pair<Robot, std::size_t>> random_pose_robots() {
  std::vector<std::pair<Robot, std::size_t>> out;
  for (const Robot& robot : test_robots()) out.emplace_back(robot, kRandomPosesPerRobot);
  for (const Robot& robot : mapped_robots()) out.emplace_back(robot, kRandomPosesPerRobot / 4);
  return out;
}

TEST(SimdPoseIk, EveryVariantAgreesWithSolveIkOnRandomPosesOfEveryRobot) {
  std::mt19937_64 rng(2026);
  for (const auto& [robot, count] : random_pose_robots()) {
    const std::vector<double> poses = random_poses(robot, count, rng);
    const Vector6d reference = random_q(robot, rng, 0.0);
    for (const std::string& v : runnable_variants()) {
      for (const bool with_reference : {false, true}) {
        const std::string what = robot.name() + (with_reference ? " with reference" : "");
        const Agreement a = compare(v, robot, poses, with_reference ? &reference : nullptr, what);
        expect_agreement(a, v + " " + what, kRandomPosesPerRobot, false);
        EXPECT_GT(a.valid, a.branches / 20) << "too few valid branches for a meaningful comparison";
        EXPECT_LT(a.edges, a.branches / 10000);
        if (v == runnable_variants().back())
          std::cout << v << " " << what << ": " << a.reachable << " reachable, " << a.valid << " valid of "
                    << a.branches << ", worst angle difference " << a.worst_regular << " (" << a.worst_singular
                    << " on singular branches), " << a.ill_conditioned << " ill-conditioned, "
                    << a.reach_differences + a.flag_differences << " flag differences\n";
      }
    }
  }
}

// The folded-elbow family of an arm whose forearm equals a2 (staubli-tx40): see its test below.
template <class Family>
bool on_joint2_axis(const Robot& robot, const Family& f) {
  return f.what == "folded elbow" && std::abs(robot.geometry().a2 - robot.geometry().forearm) < 1e-9;
}

// Families of poses exactly at (or within rounding of) the singular configurations.
TEST(SimdPoseIk, EveryVariantAgreesOnTheSingularFamilies) {
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Robot> robots = test_robots();
  for (const Robot& robot : mapped_robots()) robots.push_back(robot);
  for (const Robot& robot : robots) {
    // The families are built in canonical D-H terms and mapped into the user's: a joint angle
    // through its sign, a canonical flange pose through the frames (world = base mount T
    // flange tool). The free angles at these singularities come from the reference, so this is
    // where the reference's mapping to canonical angles is tested.
    const DHTable& dh = robot.dh();
    const Robot::Geometry& g = robot.geometry();
    const Joints& sign = robot.signs();
    const Pose world_from_frame0 = robot.base() * robot.mount(), frame6_to_tool = robot.flange() * robot.tool();
    struct Family {
      std::string what;
      std::vector<double> poses;
      std::uint8_t flag;
    };
    std::vector<Family> families;
    for (const double theta5 : {0.0, kPi}) {
      Family f{theta5 == 0 ? "theta5 = 0" : "theta5 = pi", {}, kWristSingular};
      for (int i = 0; i < 2000; ++i) {
        Vector6d q = random_q(robot, rng);
        q[4] = sign[4] * (theta5 - dh.offset[4]);
        append(f.poses, robot.fk(q));
      }
      families.push_back(f);
    }
    if (g.lateral == 0) {  // with a lateral offset the base axis is out of reach
      Family f{"wrist centre on the base axis", {}, kShoulderSingular};
      for (int i = 0; i < 2000; ++i) {
        Pose t = Pose::Identity();
        t.topLeftCorner<3, 3>() = random_rotation(rng);
        t.topRightCorner<3, 1>() =
            t.topLeftCorner<3, 3>() * g.tool_in_wrist + Eigen::Vector3d(0, 0, dh.d[0] + 0.6 * u(rng));
        append(f.poses, world_from_frame0 * t * frame6_to_tool);
      }
      families.push_back(f);
    }
    for (const double gamma : {0.0, kPi}) {
      Family f{gamma == 0 ? "stretched elbow" : "folded elbow", {}, kElbowSingular};
      for (int i = 0; i < 2000; ++i) {
        Vector6d q = random_q(robot, rng);
        q[2] = sign[2] * (gamma - g.forearm_angle - dh.offset[2]);
        append(f.poses, robot.fk(q));
      }
      families.push_back(f);
    }
    const Vector6d reference = random_q(robot, rng, 0.0);
    for (const Family& f : families) {
      std::size_t singular = 0, reachable = 0;
      for (std::size_t i = 0; i < f.poses.size() / 16; ++i) {
        const IkSolution s =
            solve_ik(robot, Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(&f.poses[16 * i]));
        for (int b = 0; b < kBranches; ++b)
          singular += s.reachable[b] && (s.singular[b] & f.flag), reachable += s.reachable[b];
      }
      EXPECT_GT(singular, reachable / 8) << robot.name() << " " << f.what << ": the family should be singular";
      for (const std::string& v : runnable_variants())
        for (const bool with_reference : {false, true}) {
          const std::string what = robot.name() + " " + f.what + (with_reference ? " with reference" : "");
          // Exactly at a threshold rounding decides, in either code: allow 1 in 200 flag differences.
          if (!on_joint2_axis(robot, f)) {
            expect_agreement(compare(v, robot, f.poses, with_reference ? &reference : nullptr, what), v + " " + what,
                             200, true);
            continue;
          }
          // a2 = L3 (staubli-tx40) with the elbow folded: the wrist centre sits on joint 2's axis
          // and on the cylinder of radius |d2 + d3| round the base axis, both at once. theta1
          // comes from asin(k / rho) with k / rho = 1 up to rounding (an error of sqrt(ulp), 1e-8
          // rad, in either code), theta2 is free, and whether the wrist centre counts as on the
          // axis is a 1e-9 m threshold on a distance whose rounding is of that size. So the two
          // codes may pick different solutions here; each must still reach the pose (to the 1e-8
          // rad the ill-conditioning allows, times the arm's reach), and they may differ on
          // validity (the free theta2 inside the limits or not) and on the flags in a few branches in a
          // hundred (measured: under 1 in 100).
          const Agreement a = compare(v, robot, f.poses, with_reference ? &reference : nullptr, what, 1e-8, false);
          EXPECT_EQ(a.angle_failures, 0u) << v << " " << what << ": worst residual " << a.worst_residual;
          EXPECT_LE(a.valid_differences + a.reach_differences + a.flag_differences, a.branches / 50)
              << v << " " << what << ": " << a.valid_differences << " validity, " << a.reach_differences
              << " reachability and " << a.flag_differences << " singularity flag differences of " << a.branches;
          EXPECT_GT(a.reachable, a.branches / 4) << v << " " << what;
          if (v == runnable_variants().back())
            std::cout << v << " " << what << ": " << a.valid_differences << " validity, " << a.reach_differences
                      << " reachability, " << a.flag_differences << " flag differences of " << a.branches
                      << " branches; worst residual where angles differ " << a.worst_residual << "\n";
        }
    }
  }
}

TEST(SimdPoseIk, EveryLengthMatchesTheReferenceAndNothingPastTheEndIsWritten) {
  for (const Robot& robot : {Robot::preset("paper-limited"), mapped_robots()[2]}) {
    std::mt19937_64 rng(5);
    const std::vector<double> poses = random_poses(robot, 24, rng);
    for (const std::string& v : runnable_variants()) {
      ForcedVariant forced(v);
      for (std::size_t start = 0; start < 3; ++start)
        for (std::size_t n = 0; n <= 17; ++n) {
          Batch b(n + 2);
          IkBatchOutput out = b.out();
          solve_ik_batch(robot, poses.data() + 16 * start, n, out);
          for (std::size_t i = 0; i < n; ++i) {
            const IkSolution s = solve_ik(
                robot, Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(&poses[16 * (start + i)]));
            for (int br = 0; br < kBranches; ++br)
              ASSERT_EQ(b.reachable[8 * i + br], s.reachable[br]) << v << " n " << n;
          }
          for (std::size_t k = 8 * n; k < b.valid.size(); ++k) ASSERT_EQ(b.valid[k], 7) << v << " wrote past the end";
          for (std::size_t k = 48 * n; k < b.q.size(); ++k) ASSERT_EQ(b.q[k], -7.0) << v << " wrote past the end";
        }
    }
  }
}

// The angles go out line by line, shifted in registers when the array does not start on a
// 64-byte line, and by non-temporal stores for large calls (pose_kernel.hpp store, transpose.hpp
// copy_lines): the same bits at every start within a line, streamed or not, and nothing written
// before the start or past the end.
TEST(SimdPoseIk, AnglesAreTheSameBitsWhereverTheOutputStartsAndWhenStreamed) {
  const Robot robot = mapped_robots()[2];
  std::mt19937_64 rng(21);
  const std::size_t n = 33000 + 5;  // above the streaming threshold (simd/ik_batch.cpp kStreamPoses)
  const std::vector<double> poses = random_poses(robot, n, rng);
  for (const std::string& v : runnable_variants()) {
    ForcedVariant forced(v);
    Batch reference(n);  // in calls of 1000 poses: never streamed
    for (std::size_t i = 0; i < n; i += 1000) {
      IkBatchOutput out = reference.out();
      out.q += 48 * i, out.valid += 8 * i, out.reachable += 8 * i, out.singular += 8 * i;
      solve_ik_batch(robot, poses.data() + 16 * i, std::min<std::size_t>(1000, n - i), out);
    }
    for (const std::size_t count : {n, std::size_t(56)})  // 56: no scalar tail, as in the reference
      for (std::size_t shift = 0; shift < 8; ++shift) {
        std::vector<double> storage(48 * count + 32, -7.0);
        double* base = storage.data();
        while (reinterpret_cast<std::uintptr_t>(base) % 64) ++base;
        double* q = base + 8 + shift;  // 8 guard values before, at least 8 after
        std::vector<std::uint8_t> valid(8 * count), reachable(8 * count), singular(8 * count);
        solve_ik_batch(robot, poses.data(), count, IkBatchOutput{q, valid.data(), reachable.data(), singular.data()});
        EXPECT_EQ(std::memcmp(q, reference.q.data(), sizeof(double) * 48 * count), 0)
            << v << " shift " << shift << " n " << count;
        EXPECT_EQ(std::memcmp(valid.data(), reference.valid.data(), 8 * count), 0) << v << " shift " << shift;
        EXPECT_EQ(std::memcmp(singular.data(), reference.singular.data(), 8 * count), 0) << v << " shift " << shift;
        EXPECT_EQ(std::memcmp(reachable.data(), reference.reachable.data(), 8 * count), 0) << v << " shift " << shift;
        for (const double* g = storage.data(); g < q; ++g) ASSERT_EQ(*g, -7.0) << v << " wrote before the start";
        for (const double* g = q + 48 * count; g < storage.data() + storage.size(); ++g)
          ASSERT_EQ(*g, -7.0) << v << " wrote past the end, shift " << shift;
      }
  }
}

TEST(SimdPoseIk, TheFirstBadPoseIsNamedOnEveryVariant) {
  const Robot robot = Robot::preset("paper");
  std::mt19937_64 rng(9);
  for (const std::string& v : runnable_variants()) {
    ForcedVariant forced(v);
    for (const std::size_t bad : {std::size_t(0), std::size_t(5), std::size_t(17), std::size_t(20000)}) {
      std::vector<double> poses = random_poses(robot, 20003, rng);
      struct Case {
        int index;
        double value;
        const char* message;
      };
      for (const Case& c : {Case{3, std::numeric_limits<double>::quiet_NaN(), "must be finite"},
                            Case{7, std::numeric_limits<double>::infinity(), "must be finite"},
                            Case{0, 2.0, "not orthonormal"}, Case{13, 0.5, "last row"}}) {
        std::vector<double> p = poses;
        p[16 * bad + c.index] = c.value;
        if (c.index == 0)
          p[16 * (bad + 1) + 1] = std::numeric_limits<double>::quiet_NaN();  // a later one is not reported
        Batch b(20003);
        try {
          solve_ik_batch(robot, p.data(), 20003, b.out());
          ADD_FAILURE() << v << ": no error for pose " << bad;
        } catch (const InvalidArgument& e) {
          const std::string m = e.what();
          EXPECT_NE(m.find("T[" + std::to_string(bad) + "]"), std::string::npos) << v << ": " << m;
          EXPECT_NE(m.find(c.message), std::string::npos) << v << ": " << m;
        }
      }
    }
    // A reflection.
    std::vector<double> p = random_poses(robot, 9, rng);
    for (int k = 0; k < 3; ++k) p[16 * 4 + 4 * k] = -p[16 * 4 + 4 * k];
    Batch b(9);
    EXPECT_THROW(solve_ik_batch(robot, p.data(), 9, b.out()), InvalidArgument);
  }
}

TEST(SimdPoseIk, ResultsDoNotDependOnTheThreadCount) {
  for (const Robot& robot : {Robot::preset("paper-limited"), mapped_robots()[2]}) {
    std::mt19937_64 rng(3);
    const std::size_t n = 3 * 8192 + 5;
    const std::vector<double> poses = random_poses(robot, n, rng);
    const Vector6d reference = random_q(robot, rng, 0.0);
    const int threads = omp_get_max_threads();
    Batch one(n), many(n);
    omp_set_num_threads(1);
    solve_ik_batch(robot, poses.data(), n, one.out(), reference.data());
    omp_set_num_threads(3);
    solve_ik_batch(robot, poses.data(), n, many.out(), reference.data());
    omp_set_num_threads(threads);
    EXPECT_EQ(std::memcmp(one.q.data(), many.q.data(), sizeof(double) * one.q.size()), 0);  // NaNs compare by bits
    EXPECT_EQ(one.valid, many.valid) << robot.name();
    EXPECT_EQ(one.singular, many.singular) << robot.name();
  }
}

// The one-rotation and the separate-rotations entries are the general kernel too.
TEST(SimdPoseIk, RotationsAndFixedRotationEntriesMatchTheGeneralOne) {
  for (const Robot& robot : {Robot::preset("paper-limited"), mapped_robots()[2]}) {
    std::mt19937_64 rng(21);
    const std::size_t n = 1001;
    std::vector<double> poses = random_poses(robot, n, rng), rotations, positions;
    for (std::size_t i = 0; i < n; ++i) {
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) rotations.push_back(poses[16 * i + 4 * r + c]);
      for (int r = 0; r < 3; ++r) positions.push_back(poses[16 * i + 4 * r + 3]);
    }
    for (const std::string& v : runnable_variants()) {
      ForcedVariant forced(v);
      Batch general(n), split(n);
      solve_ik_batch(robot, poses.data(), n, general.out());
      solve_ik_batch(robot, rotations.data(), positions.data(), n, split.out());
      EXPECT_EQ(std::memcmp(general.q.data(), split.q.data(), sizeof(double) * general.q.size()), 0) << v;
      EXPECT_EQ(general.valid, split.valid) << v;
      EXPECT_EQ(general.singular, split.singular) << v;
    }
  }
}

// The mapped robots really run on the kernels: the dispatcher counts what its kernels did
// (detail::kernel_items). Every variant but scalar must take all but the last n % lanes items
// (lanes <= 8) of each call; the scalar variant none.
TEST(SimdPoseIk, MappedRobotsRunOnTheKernels) {
  const std::size_t n = 1005;
  for (const Robot& robot : mapped_robots()) {
    ASSERT_FALSE(robot.canonical()) << robot.name();
    std::mt19937_64 rng(11);
    const std::vector<double> poses = random_poses(robot, n, rng);
    std::vector<double> rotations, positions, q(6 * n), fk_poses(16 * n);
    for (std::size_t i = 0; i < n; ++i) {
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) rotations.push_back(poses[16 * i + 4 * r + c]);
      for (int r = 0; r < 3; ++r) positions.push_back(poses[16 * i + 4 * r + 3]);
    }
    std::uniform_real_distribution<double> u(-3.0, 3.0);
    for (double& x : q) x = u(rng);
    const Vector6d reference = random_q(robot, rng, 0.0);
    for (const std::string& v : runnable_variants()) {
      ForcedVariant forced(v);
      const auto expect_kernel = [&](std::uint64_t before, const char* call) {
        const std::uint64_t did = detail::kernel_items() - before;
        if (v == "scalar") {
          EXPECT_EQ(did, 0u) << v << " " << call << " on " << robot.name();
        } else {
          EXPECT_GE(did, n - 7) << v << " " << call << " on " << robot.name();
          EXPECT_LE(did, n) << v << " " << call << " on " << robot.name();
        }
      };
      Batch b(n);
      std::uint64_t before = detail::kernel_items();
      solve_ik_batch(robot, poses.data(), n, b.out());
      expect_kernel(before, "solve_ik_batch");
      before = detail::kernel_items();
      solve_ik_batch(robot, poses.data(), n, b.out(), reference.data());
      expect_kernel(before, "solve_ik_batch with a reference");
      before = detail::kernel_items();
      solve_ik_batch(robot, rotations.data(), positions.data(), n, b.out());
      expect_kernel(before, "solve_ik_batch on rotations and positions");
      before = detail::kernel_items();
      fk_batch(robot, q.data(), n, fk_poses.data());
      expect_kernel(before, "fk_batch");
    }
  }
}

// A mapped robot's poses are checked as the user gave them (the kernel sees only mapped
// copies): the first bad one is refused with the user's item named, wherever it falls among the
// kernel's lanes and blocks (8192 poses a block).
TEST(SimdPoseIk, AMappedRobotNamesTheUsersBadPose) {
  const Robot robot = mapped_robots()[2];  // frames and reversed joints
  std::mt19937_64 rng(19);
  const std::size_t n = 9003;
  const std::vector<double> poses = random_poses(robot, n, rng);
  for (const std::string& v : runnable_variants()) {
    ForcedVariant forced(v);
    for (const std::size_t bad :
         {std::size_t(0), std::size_t(6), std::size_t(8191), std::size_t(8200), std::size_t(9002)}) {
      struct Case {
        int index;
        double value;
        const char* message;
      };
      // index -1: the rotation's first column scaled by 1 + 2e-6, so |R^T R - I| = 4e-6 is
      // above check_pose's 1e-6 (and still small enough that a scaled copy looks plausible).
      for (const Case& c : {Case{3, std::numeric_limits<double>::quiet_NaN(), "must be finite"},
                            Case{-1, 1 + 2e-6, "not orthonormal"}, Case{14, 1e-3, "last row"}}) {
        std::vector<double> p = poses;
        if (c.index < 0)
          for (int r = 0; r < 3; ++r) p[16 * bad + 4 * r] *= c.value;
        else
          p[16 * bad + c.index] += c.value;
        Batch b(n);
        try {
          solve_ik_batch(robot, p.data(), n, b.out(), nullptr, "poses");
          ADD_FAILURE() << v << ": no error for pose " << bad << " (" << c.message << ")";
        } catch (const InvalidArgument& e) {
          const std::string m = e.what();
          EXPECT_NE(m.find("poses[" + std::to_string(bad) + "]"), std::string::npos) << v << ": " << m;
          EXPECT_NE(m.find(c.message), std::string::npos) << v << ": " << m;
        }
      }
    }
  }
}

// ---- FK ----

KDL::Chain kdl_chain(const Robot& robot) {
  KDL::Chain chain;
  const DHTable& dh = robot.dh();
  for (int j = 0; j < kJoints; ++j)
    chain.addSegment(
        KDL::Segment(KDL::Joint(KDL::Joint::RotZ), KDL::Frame::DH(dh.a[j], dh.alpha[j], dh.d[j], dh.offset[j])));
  return chain;
}

TEST(SimdFk, EveryVariantAgreesWithRobotFkFramesAndKdl) {
  std::mt19937_64 rng(31);
  std::vector<Robot> robots = test_robots();
  for (const Robot& robot : mapped_robots()) robots.push_back(robot);
  for (const Robot& robot : robots) {
    // With frames the kernel's canonical frames are multiplied by the frames afterwards, where
    // Robot::frames starts from them: the same products grouped differently, so rounding of
    // order 1e-16 times the frames' translations; without frames the same sums in the same order.
    const double tolerance = robot.identity_frames() ? 1e-14 : 1e-12;
    const std::size_t n = kRandomPosesPerRobot + 3;  // not a multiple of any lane count: the tail runs too
    std::vector<double> q(6 * n);
    std::uniform_real_distribution<double> u(-4.0, 4.0);
    for (double& x : q) x = u(rng);
    const KDL::Chain chain = kdl_chain(robot);
    KDL::ChainFkSolverPos_recursive kdl(chain);
    for (const std::string& v : runnable_variants()) {
      ForcedVariant forced(v);
      std::vector<double> poses(16 * n, -7.0);
      fk_batch(robot, q.data(), n, poses.data());
      double worst = 0, worst_kdl = 0;
      for (std::size_t i = 0; i < n; ++i) {
        const Vector6d qi = Eigen::Map<const Vector6d>(&q[6 * i]);
        const Pose ref = robot.fk(qi);
        const Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>> got(&poses[16 * i]);
        worst = std::max(worst, (got - ref).cwiseAbs().maxCoeff());
        ASSERT_EQ(got.row(3), Eigen::RowVector4d(0, 0, 0, 1));
        if (i % 97 == 0 && robot.canonical()) {  // KDL's chain is the canonical D-H table
          KDL::JntArray jq(kJoints);
          for (int j = 0; j < kJoints; ++j) jq(j) = qi[j];
          KDL::Frame f;
          ASSERT_GE(kdl.JntToCart(jq, f), 0);
          for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c) worst_kdl = std::max(worst_kdl, std::abs(got(r, c) - f.M(r, c)));
            worst_kdl = std::max(worst_kdl, std::abs(got(r, 3) - f.p(r)));
          }
        }
      }
      EXPECT_LT(worst, tolerance) << v << " on " << robot.name();
      EXPECT_LT(worst_kdl, 1e-13) << v << " on " << robot.name();
      // All frames, on a few: alone, and with the poses in the same call.
      const std::size_t m = 1003;
      std::vector<double> frames(7 * 16 * m), both_frames(7 * 16 * m), both_poses(16 * m);
      fk_batch(robot, q.data(), m, nullptr, frames.data());
      fk_batch(robot, q.data(), m, both_poses.data(), both_frames.data());
      EXPECT_EQ(frames, both_frames) << v << " on " << robot.name();
      for (std::size_t i = 0; i < m; ++i) {
        const auto ref = robot.frames(Eigen::Map<const Vector6d>(&q[6 * i]));
        const Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>> pose(&both_poses[16 * i]);
        ASSERT_LT((pose - robot.fk(Eigen::Map<const Vector6d>(&q[6 * i]))).cwiseAbs().maxCoeff(), tolerance)
            << v << " pose with frames on " << robot.name();
        for (int k = 0; k <= kJoints; ++k) {
          const Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>> got(&frames[(7 * i + k) * 16]);
          ASSERT_LT((got - ref[k]).cwiseAbs().maxCoeff(), tolerance) << v << " frame " << k << " on " << robot.name();
        }
      }
    }
  }
}

TEST(SimdFk, TheFirstNonFiniteVectorIsNamedAndNothingPastTheEndIsWritten) {
  for (const Robot& robot : {Robot::preset("paper"), mapped_robots()[2]}) {
    for (const std::string& v : runnable_variants()) {
      ForcedVariant forced(v);
      for (std::size_t n = 0; n <= 19; ++n) {
        std::vector<double> q(6 * n, 0.25), poses(16 * n + 16, -7.0);
        fk_batch(robot, q.data(), n, poses.data());
        for (std::size_t k = 16 * n; k < poses.size(); ++k) ASSERT_EQ(poses[k], -7.0) << v;
        if (n < 3) continue;
        q[6 * (n - 2) + 4] = std::numeric_limits<double>::quiet_NaN();
        q[6 * (n - 1) + 1] = std::numeric_limits<double>::infinity();
        try {
          fk_batch(robot, q.data(), n, poses.data());
          ADD_FAILURE() << v << ": no error";
        } catch (const InvalidArgument& e) {
          EXPECT_NE(std::string(e.what()).find("q[" + std::to_string(n - 2) + "] must be finite"), std::string::npos)
              << e.what();
        }
      }
    }
  }
}

}  // namespace
}  // namespace bezga
