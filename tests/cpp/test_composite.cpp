// Composite paths (composite.hpp) and Planner::plan(order, segments): C2 joints
// computed from the segments, and the executable answer on a query of the committed set
// (bench/compare/queries-paper-limited.json) where one order-3 curve does not follow the corridor.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "bezga/analysis/executable.hpp"
#include "bezga/core/error.hpp"
#include "bezga/geometry/composite.hpp"
#include "bezga/planning/planner.hpp"

namespace bezga {
namespace {

Points random_waypoints(int count, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-0.8, 0.8);
  Points w(count, 3);
  for (int i = 0; i < count; ++i)
    for (int c = 0; c < 3; ++c) w(i, c) = u(gen);
  return w;
}

Eigen::VectorXd at(double t) { return Eigen::VectorXd::Constant(1, t); }

TEST(Composite, SplineIsC2AtTheJointsAndInterpolates) {
  for (const int order : {3, 4, 5, 10}) {
    for (const int k : {1, 2, 3, 7, 20}) {
      const Points w = random_waypoints(k + 1, 17u * k + order);
      const Points chain = c2_spline(w, order);
      ASSERT_EQ(chain.rows(), k * (order + 1));
      for (int s = 0; s < k; ++s) {
        const Points seg = composite_segment(chain, k, s);
        EXPECT_LT((bezier_evaluate(seg, at(0.0)).row(0) - w.row(s)).norm(), 1e-12);
        EXPECT_LT((bezier_evaluate(seg, at(1.0)).row(0) - w.row(s + 1)).norm(), 1e-12);
        if (s + 1 == k) continue;
        const Points next = composite_segment(chain, k, s + 1);
        for (int d = 0; d <= 2; ++d) {
          const Eigen::RowVector3d left = bezier_evaluate(seg, at(1.0), d).row(0);
          const Eigen::RowVector3d right = bezier_evaluate(next, at(0.0), d).row(0);
          EXPECT_LT((left - right).norm(), 1e-9) << "order " << order << ", " << k << " segments, joint " << s
                                                 << ", derivative " << d << ": " << left << " vs " << right;
        }
      }
      // Natural ends: no second derivative at A and B.
      EXPECT_LT(bezier_evaluate(composite_segment(chain, k, 0), at(0.0), 2).norm(), 1e-9);
      EXPECT_LT(bezier_evaluate(composite_segment(chain, k, k - 1), at(1.0), 2).norm(), 1e-9);
    }
  }
}

TEST(Composite, ElevationKeepsTheCurve) {
  const Points cubic = random_waypoints(4, 3);
  const Points quintic = elevate_order(elevate_order(cubic));
  ASSERT_EQ(quintic.rows(), 6);
  const Eigen::VectorXd t = uniform_parameters(33);
  EXPECT_LT((bezier_evaluate(cubic, t) - bezier_evaluate(quintic, t)).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(Composite, SamplesByParameterWithExactEnds) {
  const Points w = random_waypoints(5, 9);
  const Points chain = c2_spline(w, 3);
  const Points path = sample_composite(chain, 4, 101);
  ASSERT_EQ(path.rows(), 101);
  EXPECT_EQ(path.row(0), w.row(0));
  EXPECT_EQ(path.row(100), w.row(4));
  for (int s = 1; s < 4; ++s) EXPECT_LT((path.row(25 * s) - w.row(s)).norm(), 1e-12);  // u = s: the waypoints
  EXPECT_THROW(c2_spline(w, 2), InvalidArgument);
  EXPECT_THROW(c2_spline(w.topRows(1), 3), InvalidArgument);
  EXPECT_THROW(sample_composite(chain, 3, 101), InvalidArgument);
}

// Query 18 of bench/compare/queries-paper-limited.json (paper-limited, R = I, delta = 5 cm).
Scenario query18() {
  Scenario s;
  s.start = Eigen::Vector3d(-0.579, 0.155, 0.678);
  s.goal = Eigen::Vector3d(0.051, -0.656, 0.321);
  s.obstacles = {Box{Eigen::Vector3d(-0.506, -0.115, 0.497), Eigen::Vector3d(-0.334, -0.054, 0.658)}};
  s.safe_distance = 0.05;
  return s;
}

GAConfig small_ga(int threads) {
  GAConfig ga;
  ga.objective = ObjectiveKind::executable;
  ga.population = 20;
  ga.generations = 3;
  ga.seed = 446429690;
  ga.threads = threads;
  return ga;
}

TEST(PlannerComposite, QueryWhereOneCurveFailsIsExecutableAsAChain) {
  const Robot robot = Robot::preset("paper-limited");
  const Scenario s = query18();
  const Planner planner(robot, s, small_ga(1));
  const PlanResult one = planner.plan(3, 1);
  EXPECT_EQ(one.status, bezga::Status::not_found);
  EXPECT_EQ(one.segments, 1);
  const PlanResult r = planner.plan(3);  // auto, the executable objective's default
  ASSERT_EQ(r.status, bezga::Status::executable) << r.reason;
  ASSERT_GT(r.segments, 1);
  EXPECT_EQ(r.order, 3);
  EXPECT_EQ(r.control_points.rows(), r.segments * 4);
  EXPECT_EQ(r.path.rows(), s.points);
  EXPECT_EQ(r.path.row(0), s.start.transpose());
  EXPECT_EQ(r.path.row(s.points - 1), s.goal.transpose());
  EXPECT_GE(r.best_fitness, 1.0);
  const ExecutableReport report = analyse_executable(robot, r.path, orientation_path(s), s.obstacles);
  EXPECT_TRUE(report.executable);
  EXPECT_GT(report.arm_clearance, 0.0);
  // The same answer with two threads, bit for bit.
  const PlanResult two = Planner(robot, s, small_ga(2)).plan(3, kSegmentsAuto);
  EXPECT_EQ(two.segments, r.segments);
  EXPECT_EQ(two.control_points, r.control_points);
  EXPECT_EQ(two.path, r.path);
  EXPECT_EQ(two.best_fitness, r.best_fitness);
  // A fixed count: that chain, no GA.
  const PlanResult fixed = planner.plan(5, r.segments);
  EXPECT_EQ(fixed.segments, r.segments);
  EXPECT_EQ(fixed.order, 5);
  EXPECT_EQ(fixed.control_points.rows(), r.segments * 6);
  EXPECT_EQ(fixed.generations_run, 0);
}

TEST(PlannerComposite, PaperObjectiveKeepsOneCurveBitForBit) {
  GAConfig ga;
  ga.population = 20;
  ga.generations = 5;
  ga.threads = 1;
  const Planner planner(Robot::preset("paper-limited"), Scenario{}, ga);
  const PlanResult a = planner.plan(3);
  const PlanResult b = planner.plan(3, 1);
  const PlanResult c = planner.plan(3, kSegmentsAuto);
  for (const PlanResult* r : {&b, &c}) {
    EXPECT_EQ(r->segments, 1);
    EXPECT_EQ(r->control_points, a.control_points);
    EXPECT_EQ(r->path, a.path);
    EXPECT_EQ(r->best_fitness, a.best_fitness);
  }
}

TEST(PlannerComposite, BadSegmentsAreRefusedNamingTheValue) {
  GAConfig ga;
  ga.population = 4;
  ga.generations = 1;
  const Planner paper(Robot::preset("paper-limited"), Scenario{}, ga);
  ga.objective = ObjectiveKind::executable;
  const Planner executable(Robot::preset("paper-limited"), Scenario{}, ga);
  const auto message = [](const Planner& p, int order, int segments) {
    try {
      p.plan(order, segments);
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  for (const int bad : {-2, -100, kMaxSegments + 1}) {
    const std::string m = message(executable, 3, bad);
    EXPECT_NE(m.find("segments"), std::string::npos) << m;
    EXPECT_NE(m.find(std::to_string(bad)), std::string::npos) << m;
  }
  EXPECT_NE(message(paper, 3, 4).find("segments = 4"), std::string::npos);
  EXPECT_NE(message(executable, 2, 4).find("order"), std::string::npos);
  EXPECT_NE(message(executable, 3, 1000).find("segments"), std::string::npos);
}

TEST(Composite, ArcLengthSamplesSayTheEdgeEachPointLiesOn) {
  // An L of length 3: 1 m along x, then 2 m along y; four points 1 m apart.
  Points polyline(3, 3);
  polyline << 0, 0, 0, 1, 0, 0, 1, 2, 0;
  const ArcLengthSamples s = arc_length_samples(polyline, 4);
  EXPECT_EQ(s.length, 3.0);
  Points expected(4, 3);
  expected << 0, 0, 0, 1, 0, 0, 1, 1, 0, 1, 2, 0;
  EXPECT_LT((s.points - expected).norm(), 1e-15) << s.points;
  EXPECT_EQ(s.edge, (std::vector<int>{0, 0, 1, 1}));  // the corner on the first edge: the first whose end reaches it
  EXPECT_TRUE(s.points == resample_polyline(polyline, 4));
  // A repeated point is an edge of zero length: its point is that edge's start.
  Points repeated(3, 3);
  repeated << 0, 0, 0, 0, 0, 0, 2, 0, 0;
  const ArcLengthSamples r = arc_length_samples(repeated, 3);
  EXPECT_EQ(r.edge, (std::vector<int>{0, 1, 1}));
  EXPECT_EQ(r.points(1, 0), 1.0);
  EXPECT_THROW(arc_length_samples(polyline, 1), InvalidArgument);
  EXPECT_THROW(arc_length_samples(Points(1, 3), 4), InvalidArgument);
}

}  // namespace
}  // namespace bezga
