// The workspace roadmap (roadmap.hpp): verdicts computed from the kinematics in the test, and
// every polyline it returns checked by the independent analysis (analyse_executable, FCL).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "bezga/capsules.hpp"
#include "bezga/error.hpp"
#include "bezga/executable.hpp"
#include "bezga/ik.hpp"
#include "bezga/roadmap.hpp"

namespace bezga {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string deg1(double rad) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", rad * 180.0 / kPi);
  return buf;
}

Pose tool_pose(const Eigen::Vector3d& p) {
  Pose pose = Pose::Identity();
  pose.topRightCorner<3, 1>() = p;
  return pose;
}

// The polyline resampled at n points by arc length.
Points resample(const Points& polyline, int n) {
  std::vector<double> cumulative(polyline.rows(), 0.0);
  for (Eigen::Index i = 1; i < polyline.rows(); ++i) cumulative[i] = cumulative[i - 1] + (polyline.row(i) - polyline.row(i - 1)).norm();
  Points out(n, 3);
  Eigen::Index seg = 0;
  for (int i = 0; i < n; ++i) {
    const double s = cumulative.back() * i / (n - 1);
    while (seg + 2 < polyline.rows() && cumulative[seg + 1] < s) ++seg;
    const double span = cumulative[seg + 1] - cumulative[seg];
    const double t = span > 0 ? std::clamp((s - cumulative[seg]) / span, 0.0, 1.0) : 0.0;
    out.row(i) = (1 - t) * polyline.row(seg) + t * polyline.row(seg + 1);
  }
  return out;
}

// A solvable answer must pass the analysis: executable, and clear (>= delta when it says so).
void expect_passes_analysis(const Robot& robot, const Scenario& s, const RoadmapResult& r) {
  ASSERT_TRUE(r.solvable) << r.code << ": " << r.reason;
  ASSERT_GE(r.path.rows(), 2);
  EXPECT_EQ((r.path.row(0).transpose() - s.start).norm(), 0.0);
  EXPECT_EQ((r.path.row(r.path.rows() - 1).transpose() - s.goal).norm(), 0.0);
  const Points path = resample(r.path, s.points);
  const ExecutableReport a = analyse_executable(robot, path, OrientationPath(tool_rotation(s)), s.obstacles);
  EXPECT_TRUE(a.executable) << "coverage " << a.coverage;
  if (!s.obstacles.empty() && r.warnings.empty()) {
    EXPECT_GT(a.arm_clearance, 0.0);
    if (r.clear) EXPECT_GE(a.arm_clearance, s.safe_distance - 1e-6);
  }
}

TEST(Roadmap, SeedLineCaseIsSolvableOnTheAnalysedBranch) {
  const Robot robot = Robot::preset("paper-limited");
  const Scenario s;  // the seed's A -> B at R = I
  const RoadmapResult r = plan_roadmap(robot, s);
  expect_passes_analysis(robot, s, r);
  // The analysis of the straight line picks a branch; the roadmap's path starts on the same arm configuration.
  Points line(2, 3);
  line << s.start.transpose(), s.goal.transpose();
  const ExecutableReport a = analyse_executable(robot, resample(line, s.points), OrientationPath(tool_rotation(s)), {});
  ASSERT_GE(a.best_branch, 0);
  EXPECT_EQ(r.branch / 2, a.best_branch / 2) << kBranchNames[r.branch] << " vs " << kBranchNames[a.best_branch];
  EXPECT_EQ(r.code, "solvable");
}

TEST(Roadmap, PolylinesWithBoxesPassTheAnalysis) {
  const Robot robot = Robot::preset("paper-limited");
  Scenario s;
  s.obstacles = {Box::from_limits(0.12, 0.0, 0.52, 0.2, 0.1, 0.58)};  // across the straight line, off the base column
  const RoadmapResult r = plan_roadmap(robot, s);
  EXPECT_TRUE(r.warnings.empty());
  expect_passes_analysis(robot, s, r);
}

TEST(Roadmap, BoxAroundStartIsStartInCollisionNamingTheLink) {
  const Robot robot = Robot::preset("paper-limited");
  Scenario s;
  const Eigen::Vector3d half(0.06, 0.06, 0.06);
  s.obstacles = {Box{s.start - half, s.start + half}};
  const RoadmapResult r = plan_roadmap(robot, s);
  EXPECT_FALSE(r.solvable);
  EXPECT_EQ(r.code, "start-in-collision");
  EXPECT_NE(r.reason.find("the tool is inside box 0"), std::string::npos) << r.reason;
  // The branch the reason names, and its deepest moving link in the box, from FCL here.
  const IkSolution ik = solve_ik(robot, tool_pose(s.start));
  const std::array<bool, 2 * kJoints> fixed = static_pieces(robot);
  int named = 0;
  for (int b = 0; b < kBranches; ++b) {
    if (!ik.valid[b] || r.reason.find(std::string(kBranchNames[b]) + ",") == std::string::npos) continue;
    ArmCapsules caps = arm_capsules(robot, ik.q[b]), moving;
    for (int c = 0; c < caps.count; ++c)
      if (!fixed[c]) moving.capsule[moving.count++] = caps.capsule[c];
    const ArmClearance c = arm_clearance_fcl(moving, s.obstacles);
    ASSERT_LT(c.clearance, 0.0);
    EXPECT_NE(r.reason.find("link " + std::to_string(c.link + 1) + " penetrates it"), std::string::npos) << r.reason;
    ++named;
  }
  EXPECT_EQ(named, 1) << r.reason;
}

TEST(Roadmap, BoxOnTheBaseColumnIsAStaticLinkWarning) {
  const Robot robot = Robot::preset("paper-limited");
  // The base column: link 1's piece along z0 from the base to d1, the one piece no joint moves.
  const std::array<bool, 2 * kJoints> fixed = static_pieces(robot);
  const ArmCapsules caps = arm_capsules(robot, Vector6d::Zero());
  ASSERT_TRUE(fixed[0]);
  EXPECT_EQ(caps.capsule[0].link, 0);
  for (int c = 1; c < caps.count; ++c) EXPECT_FALSE(fixed[c]) << c;
  Scenario s;
  s.obstacles = {Box::from_limits(-0.1, 0.0, 0.3, 0.4, 0.4, 0.5)};  // the seed's order-4 obstacle case
  const double column = segment_box_distance(s.obstacles[0], caps.capsule[0].a, caps.capsule[0].b) - caps.capsule[0].radius;
  ASSERT_LT(column, 0.0);
  const RoadmapResult r = plan_roadmap(robot, s);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings[0].find("link 1 (the base column), which no joint moves"), std::string::npos) << r.warnings[0];
  // A box away from the column gives no warning.
  s.obstacles = {Box::from_limits(0.3, 0.3, 0.0, 0.4, 0.4, 0.1)};
  EXPECT_TRUE(plan_roadmap(robot, s).warnings.empty());
}

TEST(Roadmap, NoSharedBranch) {
  const Robot robot = Robot::preset("paper-limited");
  // Find, on a coarse grid, two poses whose valid arm configurations are disjoint.
  auto configurations = [&](const Eigen::Vector3d& p) {
    const IkSolution ik = solve_ik(robot, tool_pose(p));
    int mask = 0;
    for (int b = 0; b < kBranches; ++b)
      if (ik.valid[b]) mask |= 1 << (b / 2);
    return mask;
  };
  std::vector<std::pair<Eigen::Vector3d, int>> poses;
  for (double x = -0.6; x <= 0.6; x += 0.1)
    for (double y = -0.6; y <= 0.6; y += 0.1)
      for (double z = 0.0; z <= 1.0; z += 0.1) {
        const Eigen::Vector3d p(x, y, z);
        if (const int m = configurations(p)) poses.emplace_back(p, m);
      }
  Scenario s;
  bool found = false;
  for (std::size_t i = 0; i < poses.size() && !found; ++i)
    for (std::size_t j = 0; j < poses.size() && !found; ++j)
      if ((poses[i].second & poses[j].second) == 0) {
        s.start = poses[i].first;
        s.goal = poses[j].first;
        found = true;
      }
  ASSERT_TRUE(found);
  const RoadmapResult r = plan_roadmap(robot, s);
  EXPECT_FALSE(r.solvable);
  EXPECT_EQ(r.code, "no-shared-branch") << r.reason;
  const IkSolution a = solve_ik(robot, tool_pose(s.start));
  for (int b = 0; b < kBranches; ++b)
    if (a.valid[b]) EXPECT_NE(r.reason.find(kBranchNames[b]), std::string::npos) << r.reason;
}

// A and B on one branch with joint 3 on either side of its excluded band (155, 190) deg.
TEST(Roadmap, JointThreeBandBetweenStartAndGoal) {
  const Robot robot = Robot::preset("paper-limited");
  const double d6 = robot.dh().d[5];
  // The tool point of a configuration at R = I: its wrist centre plus d6 along z.
  auto tool_at = [&](double q1, double q2, double q3) {
    Vector6d q;
    q << q1, q2, q3, 0, 0, 0;
    return Eigen::Vector3d(robot.frames(q)[4].topRightCorner<3, 1>() + Eigen::Vector3d(0, 0, d6));
  };
  Scenario s;
  s.start = tool_at(0.3, -0.4, 148.8 * kPi / 180);
  s.goal = tool_at(-0.3, -0.4, -148.8 * kPi / 180);
  const IkSolution a = solve_ik(robot, tool_pose(s.start)), b = solve_ik(robot, tool_pose(s.goal));
  const RoadmapResult r = plan_roadmap(robot, s);
  EXPECT_FALSE(r.solvable);
  ASSERT_EQ(r.code, "joint-limit-band") << r.reason;
  // Every configuration valid at both ends is named with joint 3's angles at A and B from the IK here.
  int named = 0;
  for (int k = 0; k < kArmConfigurations; ++k) {
    int at_a = -1, at_b = -1;
    for (int w = 0; w < 2; ++w) {
      if (a.valid[2 * k + w]) at_a = 2 * k + w;
      if (b.valid[2 * k + w]) at_b = 2 * k + w;
    }
    if (at_a < 0 || at_b < 0) continue;
    const std::string expected = "joint 3 is at " + deg1(a.q[at_a][2]) + " deg at A and " + deg1(b.q[at_b][2]) + " deg at B";
    if (r.reason.find(expected) != std::string::npos) ++named;
  }
  EXPECT_GE(named, 1) << r.reason;
  EXPECT_NE(r.reason.find("(155.0, 190.0)"), std::string::npos) << r.reason;
}

TEST(Roadmap, DeterministicAndCached) {
  const Robot robot = Robot::preset("paper-limited");
  Scenario s;
  s.obstacles = {Box::from_limits(0.12, 0.0, 0.52, 0.2, 0.1, 0.58)};
  RoadmapOptions fresh;
  fresh.use_cache = false;
  const RoadmapResult x = plan_roadmap(robot, s, fresh), y = plan_roadmap(robot, s), z = plan_roadmap(robot, s);
  EXPECT_TRUE(z.cached);
  for (const RoadmapResult* r : {&y, &z}) {
    EXPECT_EQ(r->code, x.code);
    EXPECT_EQ(r->branch, x.branch);
    ASSERT_EQ(r->path.rows(), x.path.rows());
    EXPECT_TRUE(r->path == x.path);
  }
}

TEST(Roadmap, RejectsBadInput) {
  const Robot robot = Robot::preset("paper-limited");
  Scenario s;
  s.goal_rpy = Eigen::Vector3d(0.3, 0, 0);
  EXPECT_THROW(plan_roadmap(robot, s), InvalidArgument);
  s.goal_rpy.reset();
  RoadmapOptions o;
  o.resolution = std::nan("");
  EXPECT_THROW(plan_roadmap(robot, s, o), InvalidArgument);
  o.resolution = 1e-4;  // far too many grid points
  EXPECT_THROW(plan_roadmap(robot, s, o), InvalidArgument);
}

TEST(Roadmap, FitBezierReproducesACurveOfItsOrder) {
  // A straight polyline fits exactly at every order, with its ends fixed.
  Points line(2, 3);
  line << 0, 0, 0, 1, 2, 3;
  for (int order : {1, 3, 5}) {
    const Points f = fit_bezier(line, order);
    ASSERT_EQ(f.rows(), order + 1);
    for (int j = 0; j <= order; ++j) EXPECT_NEAR((f.row(j) - line.row(0) - (line.row(1) - line.row(0)) * j / order).norm(), 0.0, 1e-9);
  }
  EXPECT_THROW(fit_bezier(Points(1, 3), 3), InvalidArgument);
}

}  // namespace
}  // namespace bezga
