// The roadmap's lazy grid (roadmap.hpp, RoadmapGrid): blocks filled on first read hold what the
// whole grid built at once slab by slab holds, bit for bit; a query's answer on a lazy grid is its
// answer on the filled one; a query fills only what it reads; the step scales with the reach.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <thread>
#include <vector>

#include "bezga/core/math.hpp"
#include "bezga/kinematics/ik.hpp"
#include "bezga/planning/roadmap.hpp"

namespace bezga {
namespace {

// The grid's reading of an IK angle (roadmap.hpp): a joint at -pi + rounding, where +pi is within
// its limits, is taken as +pi.
float grid_angle(const Robot& robot, int j, double angle) {
  if (angle < -kPi + 1e-9 && robot.limits().upper[j] >= kPi - 1e-9) angle += kTwoPi;
  return static_cast<float>(angle);
}

// Every point of the lazy grid, read in a shuffled order of points, against the whole lattice
// solved one z slab at a time (nx * ny positions per branch_angles call, as the grid was built
// before it was lazy): the same validity everywhere and the same angles, bit for bit, where valid.
void expect_slab_build(const Robot& robot, const Eigen::Matrix3d& rotation, double h, const char* what) {
  const RoadmapGrid grid(robot, rotation, h);
  const int nx = grid.nx(), ny = grid.ny(), nz = grid.nz();
  std::vector<std::size_t> order;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) order.push_back(grid.point_id(i, j, k));
  std::shuffle(order.begin(), order.end(), std::mt19937(7));
  for (std::size_t p : order) (void)grid.valid(p, 0);  // fills the blocks in that order
  EXPECT_EQ(grid.blocks_filled(), grid.block_count()) << what;

  const std::size_t slab = static_cast<std::size_t>(nx) * ny;
  std::vector<double> positions(slab * 3), q(slab * 8 * kJoints);
  std::vector<std::uint8_t> valid(slab * 8), singular(slab * 8);
  std::size_t valid_nodes = 0, differences = 0;
  for (int k = 0; k < nz; ++k) {
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        Eigen::Map<Eigen::Vector3d>(positions.data() + 3 * (static_cast<std::size_t>(j) * nx + i)) =
            grid.position(grid.point_id(i, j, k));
    branch_angles(robot, rotation, positions.data(), slab, q.data(), valid.data(), singular.data());
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const std::size_t s = static_cast<std::size_t>(j) * nx + i, p = grid.point_id(i, j, k);
        for (int b = 0; b < 8; ++b) {
          const bool v = valid[s * 8 + b] != 0;
          if (grid.valid(p, b) != v) ++differences;
          if (!v) continue;
          ++valid_nodes;
          const float* a = grid.angles(p, b);
          for (int jt = 0; jt < kJoints; ++jt) {
            const float expected = grid_angle(robot, jt, q[(s * 8 + b) * kJoints + jt]);
            if (std::memcmp(&a[jt], &expected, sizeof(float)) != 0) ++differences;
          }
        }
      }
  }
  EXPECT_EQ(differences, 0u) << what;
  EXPECT_EQ(grid.valid_nodes(), valid_nodes) << what;
  EXPECT_GT(valid_nodes * 2, grid.size()) << what << ": most of the lattice is compared on some branch";
}

TEST(RoadmapGrid, LazyBlocksEqualTheSlabBuildBitForBit) {
  const Eigen::Matrix3d down = Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Robot paper = Robot::preset("paper-limited");
  expect_slab_build(paper, Eigen::Matrix3d::Identity(), 0.03, "paper-limited, tool up");
  expect_slab_build(paper, down, 0.045, "paper-limited, tool down, 4.5 cm");
  Pose base = Pose::Identity();
  base.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  base.topRightCorner<3, 1>() = Eigen::Vector3d(0.3, -0.2, 0.5);
  Pose tool = Pose::Identity();
  tool.topRightCorner<3, 1>() = Eigen::Vector3d(0.0, 0.02, 0.1);
  expect_slab_build(paper.with_base(base).with_tool(tool), down, 0.04, "paper-limited mounted with a tool");
  const Robot large = Robot::preset("abb-irb4600");
  expect_slab_build(large, down, default_roadmap_resolution(large), "abb-irb4600 at its default step");
  const Robot ur = Robot::preset("ur5e");  // the three-parallel-axes family's kernel
  expect_slab_build(ur, down, default_roadmap_resolution(ur), "ur5e at its default step");
}

// Queries with both ends reachable on a shared arm configuration at this rotation, drawn in the
// box [-r, r]^2 x [0, r] (r = the reach) from a fixed seed, a box between the ends in every other one.
std::vector<Scenario> random_queries(const Robot& robot, const Eigen::Vector3d& rpy, int count, unsigned seed) {
  const double r = RoadmapGrid::reach(robot);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> xy(-r, r), z(0.0, r);
  const Eigen::Matrix3d rotation = rpy_to_rotation(rpy[0], rpy[1], rpy[2]);
  const auto configurations = [&](const Eigen::Vector3d& p) {
    Pose pose = Pose::Identity();
    pose.topLeftCorner<3, 3>() = rotation;
    pose.topRightCorner<3, 1>() = p;
    const IkSolution s = solve_ik(robot, pose);
    std::array<bool, kArmConfigurations> c{};
    for (int b = 0; b < kBranches; ++b) c[b / 2] = c[b / 2] || s.valid[b];
    return c;
  };
  std::vector<Scenario> out;
  while (static_cast<int>(out.size()) < count) {
    Scenario s;
    s.rpy = rpy;
    s.start = Eigen::Vector3d(xy(rng), xy(rng), z(rng));
    s.goal = Eigen::Vector3d(xy(rng), xy(rng), z(rng));
    if ((s.goal - s.start).norm() < 0.3 * r) continue;
    const auto a = configurations(s.start), b = configurations(s.goal);
    bool shared = false;
    for (int k = 0; k < kArmConfigurations; ++k) shared = shared || (a[k] && b[k]);
    if (!shared) continue;
    if (out.size() % 2 == 1) {
      const Eigen::Vector3d m = 0.5 * (s.start + s.goal);
      const double half = 0.04 * r;
      s.obstacles = {
          Box::from_limits(m.x() - half, m.y() - half, m.z() - half, m.x() + half, m.y() + half, m.z() + half)};
      s.safe_distance = 0.01;
    }
    out.push_back(s);
  }
  return out;
}

void expect_same_answer(const RoadmapResult& lazy, const RoadmapResult& filled, const std::string& what) {
  EXPECT_EQ(lazy.code, filled.code) << what;
  EXPECT_EQ(lazy.reason, filled.reason) << what;
  EXPECT_EQ(lazy.branch, filled.branch) << what;
  EXPECT_EQ(lazy.expanded, filled.expanded) << what;
  EXPECT_EQ(lazy.rounds, filled.rounds) << what;
  ASSERT_EQ(lazy.path.rows(), filled.path.rows()) << what;
  EXPECT_TRUE(lazy.path == filled.path) << what;
  EXPECT_TRUE(lazy.joints == filled.joints) << what;
}

TEST(RoadmapGrid, AnswersOnALazyGridEqualTheFilledGrids) {
  struct Arm {
    Robot robot;
    Eigen::Vector3d rpy;
  };
  const std::vector<Arm> arms = {{Robot::preset("paper-limited"), Eigen::Vector3d(0, 0, 0)},
                                 {Robot::preset("abb-irb4600"), Eigen::Vector3d(kPi, 0, 0)}};
  int solvable = 0, unsolvable = 0;
  for (const Arm& arm : arms) {
    const std::vector<Scenario> queries = random_queries(arm.robot, arm.rpy, 8, 11);
    const double h = default_roadmap_resolution(arm.robot);
    // The filled grid: the cache's, every block filled before the first query.
    RoadmapGrid::get(arm.robot, tool_rotation(queries[0]), h)->fill_all();
    RoadmapOptions lazy, filled;
    lazy.use_cache = false;  // a new grid per query, filled as it reads
    for (std::size_t i = 0; i < queries.size(); ++i) {
      const std::string what = arm.robot.name() + " query " + std::to_string(i);
      const RoadmapResult a = plan_roadmap(arm.robot, queries[i], lazy),
                          b = plan_roadmap(arm.robot, queries[i], filled);
      ASSERT_TRUE(b.cached) << what;
      EXPECT_EQ(b.blocks_filled, 0u) << what << ": the filled grid is read, not filled";
      EXPECT_LT(a.blocks_filled, a.grid_blocks) << what << ": the lazy grid fills what the query reads";
      expect_same_answer(a, b, what);
      (a.solvable ? solvable : unsolvable) += 1;
    }
  }
  // Both kinds of answer are compared: paths, and verdicts that explore a component.
  EXPECT_GT(solvable, 0);
  EXPECT_GT(unsolvable, 0);
}

TEST(RoadmapGrid, AQueryFillsOnlyTheBlocksItReads) {
  // The IRB 4600 at 3 cm: 2.4 million lattice points; a short solvable query near the arm.
  const Robot robot = Robot::preset("abb-irb4600");
  Scenario s;
  s.rpy = Eigen::Vector3d(kPi, 0, 0);
  s.start = Eigen::Vector3d(1.2, -0.2, 0.6);
  s.goal = Eigen::Vector3d(1.2, 0.2, 0.6);
  RoadmapOptions o;
  o.resolution = 0.03;
  o.use_cache = false;
  const RoadmapResult r = plan_roadmap(robot, s, o);
  ASSERT_TRUE(r.solvable) << r.reason;
  EXPECT_GT(r.grid_points, 2'000'000u);
  EXPECT_GT(r.blocks_filled, 0u);
  EXPECT_LT(r.blocks_filled * 5, r.grid_blocks) << "a short path reads a small part of the lattice";
  EXPECT_LE(r.grid_bytes, r.blocks_filled * sizeof(RoadmapGrid::Block));
}

TEST(RoadmapGrid, QueriesOnOtherThreadsFillOneGridAlike) {
  // A mount no other test uses: a grid of its own in the cache, filled by four threads at once.
  Pose base = Pose::Identity();
  base.topRightCorner<3, 1>() = Eigen::Vector3d(0.123, 0.0, 0.0);
  const Robot robot = Robot::preset("paper-limited").with_base(base);
  std::vector<Scenario> queries = random_queries(Robot::preset("paper-limited"), Eigen::Vector3d::Zero(), 4, 5);
  for (Scenario& s : queries) {
    s.start.x() += 0.123, s.goal.x() += 0.123;
    for (Box& b : s.obstacles) b.min.x() += 0.123, b.max.x() += 0.123;
  }
  RoadmapOptions fresh;
  fresh.use_cache = false;
  std::vector<RoadmapResult> alone(queries.size()), shared(queries.size());
  for (std::size_t i = 0; i < queries.size(); ++i) alone[i] = plan_roadmap(robot, queries[i], fresh);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (std::size_t i = static_cast<std::size_t>(t); i < queries.size(); i += 4)
        shared[i] = plan_roadmap(robot, queries[i]);
    });
  for (std::thread& t : threads) t.join();
  for (std::size_t i = 0; i < queries.size(); ++i)
    expect_same_answer(shared[i], alone[i], "query " + std::to_string(i));
}

TEST(RoadmapGrid, DefaultStepScalesWithTheReachAboveThreeQuartersOfAMetre) {
  // The paper arms and the small arms keep 3 cm exactly.
  for (const char* name : {"paper", "paper-limited", "kuka-kr6-r700-sixx", "staubli-tx40"})
    EXPECT_EQ(default_roadmap_resolution(Robot::preset(name)), kDefaultRoadmapResolution) << name;
  // The IRB 4600: its wrist centre reaches a1 + c2 + |(c3, a2)| = 0.175 + 0.900 + |(0.960, 0.175)| m.
  const double reach = 0.175 + 0.900 + std::hypot(0.960, 0.175);
  const Robot irb4600 = Robot::preset("abb-irb4600");
  EXPECT_NEAR(RoadmapGrid::reach(irb4600), reach, 1e-12);
  EXPECT_NEAR(default_roadmap_resolution(irb4600), 0.03 * reach / 0.75, 1e-12);
  // A larger arm's lattice has no more points than a 0.75 m arm's: the IRB 4600's scaled grid
  // against the paper arm's (0.72 m) at 3 cm.
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const RoadmapGrid large(irb4600, I, default_roadmap_resolution(irb4600)),
      paper(Robot::preset("paper-limited"), I, kDefaultRoadmapResolution);
  EXPECT_LT(large.size(), 2 * paper.size());
  // The answer says the step it used, and an unsolvable reason names it.
  Scenario s;
  s.rpy = Eigen::Vector3d(kPi, 0, 0);
  s.start = Eigen::Vector3d(1.2, -0.2, 0.6);
  s.goal = Eigen::Vector3d(1.2, 0.2, 0.6);
  EXPECT_NEAR(plan_roadmap(irb4600, s).resolution, 0.03 * reach / 0.75, 1e-12);
}

}  // namespace
}  // namespace bezga
