// The workspace roadmap (roadmap.hpp): verdicts computed from the kinematics in the test, and
// every polyline it returns checked by the independent analysis (analyse_executable, FCL).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <set>
#include <string>
#include <utility>

#include "bezga/analysis/executable.hpp"
#include "bezga/collision/capsules.hpp"
#include "bezga/collision/cell.hpp"
#include "bezga/collision/obstacles.hpp"
#include "bezga/core/error.hpp"
#include "bezga/core/math.hpp"
#include "bezga/kinematics/ik.hpp"
#include "bezga/planning/planner.hpp"
#include "bezga/planning/roadmap.hpp"
#include "test_support.hpp"

namespace bezga {

// gtest prints a verdict by its name.
void PrintTo(VerdictCode code, std::ostream* os) { *os << to_string(code); }

namespace {

using testing_support::resample;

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

// A solvable answer must pass the analysis: executable, and clear (>= delta when it says so).
std::string link_name_for_test(int link) { return "link " + std::to_string(link + 1); }

void expect_passes_analysis(const Robot& robot, const Scenario& s, const RoadmapResult& r) {
  ASSERT_TRUE(r.solvable) << to_string(r.code) << ": " << r.reason;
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

// Why a path refutes an unsolvable verdict: executable under the scenario's own orientation with
// the tool and every link clear of every box (clearance > 0 for a verdict about collisions, at
// least `level` for a claim made at that distance); "" when it does not.
std::string refutes(const Robot& robot, const Scenario& s, const Points& path, double level = 0) {
  const ExecutableReport a = analyse_executable(robot, path, OrientationPath(tool_rotation(s)), s.obstacles);
  double tool = std::numeric_limits<double>::infinity();
  for (const Box& b : s.obstacles)
    for (Eigen::Index i = 0; i < path.rows(); ++i)
      tool = std::min(tool, point_box_distance(b, path.row(i).transpose()));
  const auto clear = [level](double d) { return level > 0 ? d >= level : d > 0; };
  if (!a.executable || !clear(a.arm_clearance) || !clear(tool)) return "";
  return std::string("executable on ") + kBranchNames[a.best_branch] + ", arm clearance " +
         std::to_string(a.arm_clearance) + " m";
}

// An unsolvable verdict must survive the straight line and the executable objective's GA run
// without the roadmap (the goal orientation turned by 1e-9 rad, so the planner has no fixed
// orientation to ask the roadmap about; the paths are judged on the scenario itself).
void expect_no_counterexample(const Robot& robot, const Scenario& s, double level = 0) {
  Points line(s.points, 3);
  for (int i = 0; i < s.points; ++i)
    line.row(i) = (s.start + (s.goal - s.start) * (double(i) / (s.points - 1))).transpose();
  EXPECT_EQ(refutes(robot, s, line, level), "") << "the straight line refutes the verdict";
  Scenario ga_only = s;
  ga_only.goal_rpy = s.rpy + Eigen::Vector3d(1e-9, 0, 0);
  ga_only.min_wrist_margin = 0;  // the roadmap's rules know no wrist margin: nor may the search
  GAConfig config;
  config.objective = ObjectiveKind::executable;
  config.population = 30;
  config.generations = 40;
  config.threads = 1;
  const PlanResult r = Planner(robot, ga_only, config).plan_without_roadmap(3);
  EXPECT_EQ(refutes(robot, s, r.path, level), "") << "the GA's order-3 path refutes the verdict";
}

TEST(Roadmap, PaperLineCaseIsSolvableOnTheAnalysedBranch) {
  const Robot robot = Robot::preset("paper-limited");
  const Scenario s;  // the paper's A -> B at R = I
  const RoadmapResult r = plan_roadmap(robot, s);
  expect_passes_analysis(robot, s, r);
  // The analysis of the straight line picks a branch; the roadmap's path starts on the same arm configuration.
  Points line(2, 3);
  line << s.start.transpose(), s.goal.transpose();
  const ExecutableReport a = analyse_executable(robot, resample(line, s.points), OrientationPath(tool_rotation(s)), {});
  ASSERT_GE(a.best_branch, 0);
  EXPECT_EQ(r.branch / 2, a.best_branch / 2) << kBranchNames[r.branch] << " vs " << kBranchNames[a.best_branch];
  EXPECT_EQ(r.code, VerdictCode::solvable);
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
  EXPECT_EQ(r.code, VerdictCode::start_in_collision);
  EXPECT_NE(r.reason.find("is in collision on every valid branch"), std::string::npos) << r.reason;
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
    EXPECT_NE(r.reason.find(" penetrates box 0"), std::string::npos) << r.reason;
    ++named;
  }
  EXPECT_EQ(named, 1) << r.reason;
  expect_no_counterexample(robot, s);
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
  s.obstacles = {Box::from_limits(-0.1, 0.0, 0.3, 0.4, 0.4, 0.5)};  // the paper's order-4 obstacle case
  const double column =
      segment_box_distance(s.obstacles[0], caps.capsule[0].a, caps.capsule[0].b) - caps.capsule[0].radius;
  ASSERT_LT(column, 0.0);
  const RoadmapResult r = plan_roadmap(robot, s);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings[0].find("link 1 (the base column), which no joint moves"), std::string::npos) << r.warnings[0];
  // A box away from the column gives no warning.
  s.obstacles = {Box::from_limits(0.3, 0.3, 0.0, 0.4, 0.4, 0.1)};
  EXPECT_TRUE(plan_roadmap(robot, s).warnings.empty());
}

// A closed box as a triangle mesh named `name` (what a fixture from a file is to the cell).
MeshObstacle box_mesh(const Box& box, const std::string& name) {
  auto mesh = std::make_shared<TriangleMesh>();
  for (int i = 0; i < 8; ++i)
    mesh->vertices.emplace_back(i & 1 ? box.max.x() : box.min.x(), i & 2 ? box.max.y() : box.min.y(),
                                i & 4 ? box.max.z() : box.min.z());
  const int faces[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                            {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& f : faces) mesh->triangles.emplace_back(f[0], f[1], f[2]);
  return MeshObstacle{mesh, name};
}

TEST(Roadmap, ShapeBesideTheBaseColumnIsPinnedAndWarnedAboutAsABoxIs) {
  // A table the base column stands beside, as a box, as a mesh and as a cylinder: each is within the
  // safe distance of the column only, which no joint moves. Each is pinned, warned about by its name,
  // and the query answered on the moving links (before, a shape was not pinned: the column's own
  // clearance refused every branch at A, "start-in-collision").
  const Robot robot = Robot::preset("paper-limited");
  const Box table = Box::from_limits(-0.3, -0.1, 0.0, -0.1, 0.1, 0.15);
  Cylinder drum;
  drum.pose.topRightCorner<3, 1>() = Eigen::Vector3d(-0.2, 0.0, 0.075);
  drum.radius = 0.1;
  drum.length = 0.15;
  Scenario boxes;
  boxes.obstacles = {table};
  const RoadmapResult as_box = plan_roadmap(robot, boxes);
  ASSERT_TRUE(as_box.solvable) << as_box.reason;
  ASSERT_EQ(as_box.warnings.size(), 1u);
  const std::pair<Shape, std::string> shapes[] = {{box_mesh(table, "table"), "mesh 0 ('table')"}, {drum, "cylinder 0"}};
  for (const auto& [shape, name] : shapes) {
    Scenario s;
    s.cell = std::make_shared<Cell>(std::vector<Shape>{shape});
    const RoadmapResult r = plan_roadmap(robot, s);
    EXPECT_TRUE(r.solvable) << name << ": " << r.reason;
    ASSERT_EQ(r.warnings.size(), 1u) << name;
    EXPECT_EQ(
        r.warnings[0].rfind(name + " is within the safe distance of link 1 (the base column), which no joint moves", 0),
        0u)
        << r.warnings[0];
    EXPECT_EQ(r.reason.find("(no boxes)"), std::string::npos) << r.reason;  // the scene has an obstacle
    EXPECT_NE(r.reason.find("every obstacle"), std::string::npos) << r.reason;
    expect_passes_analysis(robot, s, r);
  }
}

TEST(Roadmap, ReasonsNameAShapeAsTheStatusDoes) {
  const Robot robot = Robot::preset("paper-limited");
  Scenario s;
  const Eigen::Vector3d half(0.06, 0.06, 0.06);
  s.obstacles = {Box::from_limits(0.6, 0.6, 0.0, 0.7, 0.7, 0.1)};  // one box far away: shapes are counted after it
  s.cell = std::make_shared<Cell>(std::vector<Shape>{Sphere{Eigen::Vector3d(0.7, -0.6, 0.05), 0.05},
                                                     box_mesh(Box{s.start - half, s.start + half}, "torus")});
  const RoadmapResult r = plan_roadmap(robot, s);
  EXPECT_EQ(r.code, VerdictCode::start_in_collision) << r.reason;
  EXPECT_NE(r.reason.find("mesh 1 ('torus')"), std::string::npos) << r.reason;
  EXPECT_EQ(r.reason.find("shape "), std::string::npos) << r.reason;
  EXPECT_EQ(obstacle_label(s, 2), "mesh 1 ('torus')");  // the status's name for the same obstacle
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
  EXPECT_EQ(r.code, VerdictCode::no_shared_branch) << r.reason;
  const IkSolution a = solve_ik(robot, tool_pose(s.start));
  for (int b = 0; b < kBranches; ++b)
    if (a.valid[b]) EXPECT_NE(r.reason.find(kBranchNames[b]), std::string::npos) << r.reason;
  expect_no_counterexample(robot, s);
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
  ASSERT_EQ(r.code, VerdictCode::joint_limit_band) << r.reason;
  // Every configuration valid at both ends is named with joint 3's angles at A and B from the IK here.
  int named = 0;
  for (int k = 0; k < kArmConfigurations; ++k) {
    int at_a = -1, at_b = -1;
    for (int w = 0; w < 2; ++w) {
      if (a.valid[2 * k + w]) at_a = 2 * k + w;
      if (b.valid[2 * k + w]) at_b = 2 * k + w;
    }
    if (at_a < 0 || at_b < 0) continue;
    const std::string expected =
        "joint 3 is at " + deg1(a.q[at_a][2]) + " deg at A and " + deg1(b.q[at_b][2]) + " deg at B";
    if (r.reason.find(expected) != std::string::npos) ++named;
  }
  EXPECT_GE(named, 1) << r.reason;
  EXPECT_NE(r.reason.find("(155.0, 190.0)"), std::string::npos) << r.reason;
  expect_no_counterexample(robot, s);
}

// --- A mounted arm: the same answer as the arm at the origin, for the query in its base frame ---

Pose mount_pose(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& offset) {
  Pose t = Pose::Identity();
  t.topLeftCorner<3, 3>() = rotation;
  t.topRightCorner<3, 1>() = offset;
  return t;
}

Eigen::Vector3d carry(const Pose& t, const Eigen::Vector3d& p) {
  return t.topLeftCorner<3, 3>() * p + t.topRightCorner<3, 1>();
}

// The scenario moved by t: A and B, the tool rotation, and the boxes (t must map axes onto axes,
// so that a box stays a box).
Scenario carried(const Scenario& s, const Pose& t) {
  Scenario out = s;
  out.start = carry(t, s.start);
  out.goal = carry(t, s.goal);
  const Eigen::Matrix3d r = t.topLeftCorner<3, 3>() * tool_rotation(s);
  const Eigen::Vector3d ypr = r.eulerAngles(2, 1, 0);  // R = Rz(yaw) Ry(pitch) Rx(roll)
  out.rpy = Eigen::Vector3d(ypr[2], ypr[1], ypr[0]);
  out.obstacles.clear();
  for (const Box& b : s.obstacles) {
    const Eigen::Vector3d u = carry(t, b.min), v = carry(t, b.max);
    out.obstacles.push_back(Box{u.cwiseMin(v), u.cwiseMax(v)});
  }
  return out;
}

void expect_same_answer(const Robot& robot, const Pose& base, const Scenario& in_base, const std::string& what) {
  const Robot mounted = robot.with_base(base);
  const Scenario in_world = carried(in_base, base);
  ASSERT_LT((tool_rotation(in_world) - base.topLeftCorner<3, 3>() * tool_rotation(in_base)).norm(), 1e-12) << what;
  const RoadmapResult origin = plan_roadmap(robot, in_base), moved = plan_roadmap(mounted, in_world);
  EXPECT_EQ(moved.code, origin.code) << what << "\nmounted: " << moved.reason << "\nat the origin: " << origin.reason;
  EXPECT_EQ(moved.solvable, origin.solvable) << what;
  EXPECT_EQ(moved.branch, origin.branch) << what;
  EXPECT_EQ(moved.clear, origin.clear) << what;
  EXPECT_EQ(moved.warnings.size(), origin.warnings.size()) << what;
  if (std::isfinite(origin.clearance)) EXPECT_NEAR(moved.clearance, origin.clearance, 1e-6) << what;
  ASSERT_EQ(moved.path.rows(), origin.path.rows()) << what;
  for (Eigen::Index i = 0; i < origin.path.rows(); ++i)
    ASSERT_LT((carry(base, origin.path.row(i).transpose()) - moved.path.row(i).transpose()).norm(), 1e-9)
        << what << " point " << i;
  ASSERT_EQ(moved.joints.rows(), origin.joints.rows()) << what;
  for (Eigen::Index i = 0; i < origin.joints.size();
       ++i)  // the same angle: at +-pi either sign is the same joint position
    ASSERT_LT(std::abs(std::remainder(moved.joints(i) - origin.joints(i), 2 * kPi)), 1e-6)
        << what << " joint entry " << i;
  if (moved.solvable) expect_passes_analysis(mounted, in_world, moved);
}

TEST(Roadmap, MountedArmAnswersAsTheArmAtTheOriginForTheQueryInItsBaseFrame) {
  const Robot robot = Robot::preset("paper-limited");
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d ceiling = Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Matrix3d wall = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Matrix3d quarter = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const std::vector<std::pair<std::string, Pose>> mounts = {
      {"offset (1.0, 0.5, 0)", mount_pose(I, {1.0, 0.5, 0.0})},
      {"at z 0.8 m", mount_pose(I, {0.0, 0.0, 0.8})},
      {"ceiling", mount_pose(ceiling, {0.2, -0.3, 2.0})},
      {"wall", mount_pose(wall, {-0.7, 0.1, 1.0})},
      {"turned a quarter on a pedestal", mount_pose(quarter, {0.4, 0.4, 0.3})},
  };
  Scenario plain;  // the paper's A -> B
  Scenario boxed = plain;
  boxed.obstacles = {Box::from_limits(0.12, 0.0, 0.52, 0.2, 0.1, 0.58)};
  Scenario down = plain;  // tool pointing down
  down.rpy = Eigen::Vector3d(kPi, 0, 0);
  down.start = Eigen::Vector3d(0.611, -0.102, 0.274);  // query 1 of bench/compare/queries-paper-limited-down.json
  down.goal = Eigen::Vector3d(0.549, -0.384, 0.113);
  down.obstacles = {Box::from_limits(0.565, -0.258, 0.11, 0.655, -0.187, 0.216)};
  Scenario down_free = down;
  down_free.obstacles.clear();
  for (const auto& [name, base] : mounts)
    for (const Scenario* s : {&plain, &boxed, &down, &down_free}) expect_same_answer(robot, base, *s, name);
  // Tilted mounts carry no box (a tilted box is no box); the grid turns with the arm all the same.
  for (const double tilt : {30.0, -45.0}) {
    const Eigen::Matrix3d r =
        Eigen::AngleAxisd(tilt * kPi / 180, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
    expect_same_answer(robot, mount_pose(r, {0.3, -0.2, 0.5}), plain, "tilted " + std::to_string(tilt));
    expect_same_answer(robot, mount_pose(r, {0.3, -0.2, 0.5}), down_free, "tilted, tool down " + std::to_string(tilt));
  }
}

TEST(Roadmap, GridCacheTellsMountsApart) {
  // The same arm at the origin and mounted where no other test mounts it: the cache must not hand
  // one the other's grid.
  const Robot robot = Robot::preset("paper-limited");
  const Scenario s;
  ASSERT_EQ(plan_roadmap(robot, s).code, VerdictCode::solvable);
  const Pose base = mount_pose(Eigen::Matrix3d::Identity(), {1.1, 0.6, 0.0});
  const RoadmapResult moved = plan_roadmap(robot.with_base(base), carried(s, base));
  EXPECT_FALSE(moved.cached);
  EXPECT_EQ(moved.code, VerdictCode::solvable) << moved.reason;
}

// --- What the reason says agrees with the warnings and with the analysis ---

TEST(Roadmap, EachLinkIsWarnedAboutOnce) {
  const Robot robot = Robot::preset("paper-limited");
  Scenario s;
  s.obstacles = {Box::from_limits(-0.1, 0.0, 0.3, 0.4, 0.4, 0.5)};  // over the base column and the shoulder
  const RoadmapResult r = plan_roadmap(robot, s);
  ASSERT_FALSE(r.warnings.empty());
  std::set<std::string> links;
  for (const std::string& w : r.warnings) {
    const std::size_t at = w.find("link ");
    ASSERT_NE(at, std::string::npos) << w;
    const std::string link = w.substr(at, 6);
    EXPECT_TRUE(links.insert(link).second) << link << " twice:\n" << w;
  }
}

// The links a warning names as left out of the clearance.
std::vector<int> warned_links(const RoadmapResult& r) {
  std::vector<int> out;
  for (const std::string& w : r.warnings)
    for (int link = 0; link < kJoints; ++link)
      if (w.find("link " + std::to_string(link + 1)) != std::string::npos) out.push_back(link);
  return out;
}

TEST(Roadmap, CorridorClaimHoldsForEveryLinkItNames) {
  // A box beside the base column: the column, which no joint moves, is left out and warned about;
  // every moving link and the tool keep delta along the checked path (FCL here), as the claim says.
  const Robot robot = Robot::preset("paper-limited");
  Scenario s;
  s.obstacles = {Box::from_limits(-0.3, -0.1, 0.0, -0.1, 0.1, 0.15)};
  const RoadmapResult r = plan_roadmap(robot, s);
  ASSERT_TRUE(r.solvable) << to_string(r.code) << ": " << r.reason;
  const std::vector<int> warned = warned_links(r);
  ASSERT_EQ(warned, std::vector<int>{0}) << r.warnings.size();
  const std::array<bool, 2 * kJoints> fixed = static_pieces(robot);
  const Points path = resample(r.path, s.points);
  const ExecutableReport a = analyse_executable(robot, path, OrientationPath(tool_rotation(s)), s.obstacles);
  ASSERT_TRUE(a.executable);
  double claimed = std::numeric_limits<double>::infinity(), all = claimed;
  for (int i = a.first; i <= a.last; ++i) {
    const ArmCapsules caps = arm_capsules(robot, Vector6d(a.joint_angles.row(i).transpose()));
    ArmCapsules kept, moving;
    for (int c = 0; c < caps.count; ++c) {
      if (fixed[c]) continue;
      moving.capsule[moving.count++] = caps.capsule[c];
      if (std::find(warned.begin(), warned.end(), caps.capsule[c].link) == warned.end())
        kept.capsule[kept.count++] = caps.capsule[c];
    }
    claimed = std::min({claimed, arm_clearance_fcl(kept, s.obstacles).clearance,
                        point_box_distance(s.obstacles[0], path.row(i).transpose())});
    all = std::min(all, arm_clearance_fcl(moving, s.obstacles).clearance);
  }
  if (r.clear) EXPECT_GE(claimed, s.safe_distance - 2e-3) << r.reason;  // the polyline between the checked samples
  EXPECT_GT(claimed, 0.0) << r.reason;
  EXPECT_NEAR(r.arm_clearance, all, 2e-3) << r.reason;
  if (all < s.safe_distance)
    EXPECT_EQ(r.reason.find("keeps the tool and the moving links at least"), std::string::npos) << r.reason;
}

TEST(Roadmap, MovingLinksWithinDeltaAtAnEndAreNamedAndProved) {
  // A box 0.08 m from A along -x: no branch at A touches it, but on every valid branch a moving
  // link comes within delta of it. No path can start clear: start-in-collision, with every such
  // link named, each claim checked here against the IK and the capsules.
  const Robot robot = Robot::preset("paper-limited");
  Scenario s;
  s.obstacles = {Box::from_limits(-0.23, 0.15, 0.65, -0.13, 0.25, 0.75)};
  const RoadmapResult r = plan_roadmap(robot, s);
  ASSERT_EQ(r.code, VerdictCode::start_in_collision) << r.reason;
  EXPECT_EQ(r.reason.rfind("at the start", 0), 0u) << r.reason;
  const PinnedPieces pinned = pinned_pieces(robot, s);
  ASSERT_FALSE(pinned.end_contacts.empty());
  for (const EndContact& contact : pinned.end_contacts) {
    EXPECT_NE(r.reason.find("link " + std::to_string(contact.link + 1)), std::string::npos) << r.reason;
    const IkSolution ik = solve_ik(robot, tool_pose(contact.end == 0 ? s.start : s.goal));
    int valid = 0;
    for (int b = 0; b < kBranches; ++b) {
      if (!ik.valid[b]) continue;
      ++valid;
      const ArmCapsules caps = arm_capsules(robot, ik.q[b]);
      double nearest = std::numeric_limits<double>::infinity();
      for (int c = 0; c < caps.count; ++c)
        if (caps.capsule[c].link == contact.link)
          nearest = std::min(nearest, segment_box_distance(s.obstacles[0], caps.capsule[c].a, caps.capsule[c].b) -
                                          caps.capsule[c].radius);
      EXPECT_LT(nearest, s.safe_distance) << "link " << contact.link + 1 << " on " << kBranchNames[b];
    }
    EXPECT_GT(valid, 0);
  }
  expect_no_counterexample(robot, s, s.safe_distance);  // the claim is made at delta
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
  s.free_axis_rotation = std::array<double, 2>{-1.0, 1.0};  // a changing orientation and part of a turn
  EXPECT_THROW(plan_roadmap(robot, s), InvalidArgument);
  s.goal_rpy.reset();
  s.free_axis_rotation.reset();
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
    for (int j = 0; j <= order; ++j)
      EXPECT_NEAR((f.row(j) - line.row(0) - (line.row(1) - line.row(0)) * j / order).norm(), 0.0, 1e-9);
  }
  EXPECT_THROW(fit_bezier(Points(1, 3), 3), InvalidArgument);
}

TEST(Roadmap, VerdictCodesHaveOneNameEach) {
  const std::vector<std::pair<VerdictCode, std::string>> names = {
      {VerdictCode::start_out_of_reach, "start-out-of-reach"},
      {VerdictCode::goal_out_of_reach, "goal-out-of-reach"},
      {VerdictCode::start_outside_limits, "start-outside-limits"},
      {VerdictCode::goal_outside_limits, "goal-outside-limits"},
      {VerdictCode::start_in_collision, "start-in-collision"},
      {VerdictCode::goal_in_collision, "goal-in-collision"},
      {VerdictCode::no_shared_branch, "no-shared-branch"},
      {VerdictCode::joint_limit_band, "joint-limit-band"},
      {VerdictCode::no_kinematic_corridor, "no-kinematic-corridor"},
      {VerdictCode::obstacles_cut, "obstacles-cut"},
      {VerdictCode::solvable, "solvable"},
      {VerdictCode::unresolved, "unresolved"},
  };
  for (const auto& [code, name] : names) {
    EXPECT_EQ(to_string(code), name);
    EXPECT_EQ(parse_verdict_code(name), code) << name;
  }
  try {
    parse_verdict_code("infeasible");
    FAIL() << "no verdict is called infeasible";
  } catch (const InvalidArgument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("verdict code"), std::string::npos) << m;
    EXPECT_NE(m.find("got 'infeasible'"), std::string::npos) << m;
    EXPECT_NE(m.find("'obstacles-cut'"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace bezga
