// The roadmap over a changing orientation (goal_rpy another rotation than rpy): the orientation
// layers from R(rpy) to R(goal_rpy) (docs/roadmap.md, "A changing orientation").
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <string>
#include <vector>

#include "bezga/analysis/executable.hpp"
#include "bezga/core/error.hpp"
#include "bezga/core/math.hpp"
#include "bezga/geometry/composite.hpp"
#include "bezga/geometry/orientation.hpp"
#include "bezga/kinematics/ik.hpp"
#include "bezga/planning/planner.hpp"
#include "bezga/planning/roadmap.hpp"
#include "bezga/planning/status.hpp"

namespace bezga {
namespace {

// The rotation at vertex i of a roadmap answer.
Eigen::Matrix3d layers_rotation_at(const RoadmapResult& r, Eigen::Index i) {
  return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(r.orientations.row(i).data());
}

// A roadmap answer as a path of n samples by arc length, each with the rotation its polyline
// edge's ends give, interpolated (geodesically) along the edge: what the status judges.
struct LayersSampled {
  Points path;
  std::vector<Eigen::Matrix3d> rotations;
};
LayersSampled layers_sample(const RoadmapResult& r, int n) {
  const ArcLengthSamples s = arc_length_samples(r.path, n);
  LayersSampled out{s.points, {}};
  for (int i = 0; i < n; ++i) {
    const int e = s.edge[static_cast<std::size_t>(i)];
    const Eigen::Vector3d a = r.path.row(e), b = r.path.row(e + 1);
    const double span = (b - a).norm();
    const double t = span > 0 ? std::min(1.0, (Eigen::Vector3d(s.points.row(i)) - a).norm() / span) : 0.0;
    const Eigen::Quaterniond qa(layers_rotation_at(r, e)), qb(layers_rotation_at(r, e + 1));
    out.rotations.push_back(qa.slerp(t, qb).toRotationMatrix());
  }
  return out;
}

// The tool point of joints (q1, q2, q3, 0, 0, 0) of the paper arm at R = I (its wrist centre plus d6 along z).
Eigen::Vector3d layers_tool_at(const Robot& robot, double q1, double q2, double q3) {
  Vector6d q;
  q << q1, q2, q3, 0, 0, 0;
  return robot.frames(q)[4].topRightCorner<3, 1>() + Eigen::Vector3d(0, 0, robot.dh().d[5]);
}

// The straight line from A to B at n points.
Points layers_line(const Scenario& s) {
  Points line(s.points, 3);
  for (int i = 0; i < s.points; ++i)
    line.row(i) = (s.start + (s.goal - s.start) * (double(i) / (s.points - 1))).transpose();
  return line;
}

// The slerp from R(rpy) to R(goal_rpy) along n points with fraction profile(i / (n - 1)).
OrientationPath layers_profile(const Scenario& s, double (*profile)(double)) {
  const Eigen::Quaterniond qa(tool_rotation(s)), qb(goal_rotation(s));
  std::vector<Eigen::Matrix3d> rotations;
  for (int i = 0; i < s.points; ++i)
    rotations.push_back(qa.slerp(profile(double(i) / (s.points - 1)), qb).toRotationMatrix());
  return OrientationPath::sampled(std::move(rotations));
}

TEST(RoadmapOrientationLayers, ChangingOrientationPlansAPathTheStatusCallsExecutable) {
  const Robot robot = Robot::preset("paper-limited");
  Scenario s;  // the paper's A -> B, the tool turning by 30 deg about y on the way
  s.goal_rpy = Eigen::Vector3d(0, 30 * kPi / 180, 0);
  const RoadmapResult r = plan_roadmap(robot, s);
  ASSERT_TRUE(r.solvable) << r.reason;
  EXPECT_EQ(r.code, VerdictCode::solvable);
  ASSERT_EQ(r.orientations.rows(), r.path.rows());
  EXPECT_TRUE(layers_rotation_at(r, 0).isApprox(tool_rotation(s), 1e-12));
  EXPECT_TRUE(layers_rotation_at(r, r.path.rows() - 1).isApprox(goal_rotation(s), 1e-12));
  EXPECT_NE(r.reason.find("turning from rpy to goal_rpy (30.0 deg)"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("4 orientations every 10.0 deg"), std::string::npos) << r.reason;
  // The orientation never turns back: the angle from R(rpy) grows along the path.
  double previous = -1;
  for (Eigen::Index i = 0; i < r.path.rows(); ++i) {
    const double angle = Eigen::AngleAxisd(tool_rotation(s).transpose() * layers_rotation_at(r, i)).angle();
    EXPECT_GE(angle, previous - 1e-9) << "vertex " << i;
    previous = angle;
  }
  const LayersSampled sampled = layers_sample(r, s.points);
  const PathCheck check = check_path(robot, s, sampled.path, OrientationPath::sampled(sampled.rotations));
  EXPECT_EQ(check.status, Status::executable) << check.reason;
}

// A and B on one branch with joint 3 on either side of its excluded band (155, 190) deg, the tool
// turning by 0.25 rad about x on the way: no orientation profile crosses the band.
TEST(RoadmapOrientationLayers, JointThreeBandIsProvedOverEveryOrientationProfile) {
  const Robot robot = Robot::preset("paper-limited");
  Scenario s;
  s.start = layers_tool_at(robot, 0.3, -0.4, 148.8 * kPi / 180);
  s.goal = layers_tool_at(robot, -0.3, -0.4, -148.8 * kPi / 180);
  s.goal_rpy = Eigen::Vector3d(0.25, 0, 0);
  const RoadmapResult r = plan_roadmap(robot, s);
  EXPECT_FALSE(r.solvable);
  ASSERT_EQ(r.code, VerdictCode::joint_limit_band) << r.reason;
  EXPECT_EQ(r.reason.rfind("no path with the tool orientation turning from rpy to goal_rpy (14.3 deg)", 0), 0u)
      << r.reason;
  EXPECT_NE(r.reason.find("joint 3"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("(155.0, 190.0)"), std::string::npos) << r.reason;
  // Cross-check: the straight line under orientation profiles fixed in advance, and the GA's
  // order-3 search at the scenario's own slerp, find nothing executable either.
  const Points line = layers_line(s);
  for (double (*profile)(double) :
       {+[](double t) { return t; }, +[](double t) { return t * t; }, +[](double t) { return std::sqrt(t); },
        +[](double t) { return t < 0.5 ? 0.0 : 1.0; }})
    EXPECT_NE(check_path(robot, s, line, layers_profile(s, profile)).status, Status::executable);
  GAConfig config;
  config.objective = ObjectiveKind::executable;
  config.population = 30;
  config.generations = 40;
  config.threads = 1;
  const PlanResult ga = Planner(robot, s, config).plan_without_roadmap(3);
  EXPECT_NE(ga.status, Status::executable) << ga.reason;
}

TEST(RoadmapOrientationLayers, GoalRpyEqualToRpyIsTheFixedRoadmapBitForBit) {
  const Robot robot = Robot::preset("paper-limited");
  Scenario s;
  s.rpy = Eigen::Vector3d(0.1, -0.2, 0.3);
  const RoadmapResult fixed = plan_roadmap(robot, s);
  s.goal_rpy = s.rpy;
  const RoadmapResult same = plan_roadmap(robot, s);
  EXPECT_EQ(same.code, fixed.code);
  EXPECT_EQ(same.reason, fixed.reason);
  EXPECT_TRUE(same.path == fixed.path);
  EXPECT_TRUE(same.joints == fixed.joints);
  EXPECT_EQ(same.orientations.rows(), 0);
  EXPECT_EQ(same.expanded, fixed.expanded);
}

// A start whose wrist centre is just beyond the reach with the tool upright, within it with the
// tool tilted toward the base by 5 deg: solvable only with the tilt.
TEST(RoadmapOrientationLayers, TiltSolvesAQueryTheUprightToolCannotStart) {
  const Robot robot = Robot::preset("paper-limited");
  Scenario s;
  // The farthest x at this height where the upright tool reaches, to 0.1 mm.
  const auto reaches = [&](double x) {
    Pose pose = Pose::Identity();
    pose.topRightCorner<3, 1>() = Eigen::Vector3d(x, 0.0, 0.45);
    const IkSolution ik = solve_ik(robot, pose);
    for (int b = 0; b < kBranches; ++b)
      if (ik.valid[b]) return true;
    return false;
  };
  double lo = 0.35, hi = 1.5;
  ASSERT_TRUE(reaches(lo));
  while (hi - lo > 1e-4) (reaches(0.5 * (lo + hi)) ? lo : hi) = 0.5 * (lo + hi);
  s.start = Eigen::Vector3d(hi + 0.002, 0.0, 0.45);
  s.goal = Eigen::Vector3d(hi - 0.05, 0.1, 0.45);  // the elbow on A's side of joint 3's band
  const RoadmapResult upright = plan_roadmap(robot, s);
  EXPECT_FALSE(upright.solvable) << upright.reason;
  s.tilt_tolerance = 5 * kPi / 180;
  const RoadmapResult r = plan_roadmap(robot, s);
  ASSERT_TRUE(r.solvable) << r.reason;
  EXPECT_TRUE(r.covers_freedom);
  EXPECT_NE(r.reason.find("tilted up to 5.0 deg"), std::string::npos) << r.reason;
  ASSERT_EQ(r.freedom.rows(), r.path.rows());
  EXPECT_GT(std::hypot(r.freedom(0, 1), r.freedom(0, 2)), 0) << "A is reached tilted";
  for (Eigen::Index i = 0; i < r.path.rows(); ++i) {
    EXPECT_LE(std::hypot(r.freedom(i, 1), r.freedom(i, 2)), s.tilt_tolerance + 1e-12);
    // The axis stays within the tolerance of the upright one, and the rotation is what freedom says.
    const Eigen::Matrix3d rot = layers_rotation_at(r, i);
    EXPECT_LE(std::acos(std::min(1.0, rot(2, 2))), s.tilt_tolerance + 1e-9);
    EXPECT_TRUE(
        rot.isApprox(free_orientation(tool_rotation(s), r.freedom(i, 0), r.freedom(i, 1), r.freedom(i, 2)), 1e-9));
  }
  const LayersSampled sampled = layers_sample(r, s.points);
  const PathCheck check = check_path(robot, s, sampled.path, OrientationPath::sampled(sampled.rotations));
  EXPECT_EQ(check.status, Status::executable) << check.reason;
}

TEST(RoadmapOrientationLayers, RefusesAChangingOrientationWithPartOfAFreeTurn) {
  const Robot robot = Robot::preset("paper-limited");
  Scenario s;
  s.goal_rpy = Eigen::Vector3d(0.3, 0, 0);
  s.free_axis_rotation = std::array<double, 2>{-1.0, 1.0};
  try {
    plan_roadmap(robot, s);
    ADD_FAILURE() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("scenario.goal_rpy"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bezga
