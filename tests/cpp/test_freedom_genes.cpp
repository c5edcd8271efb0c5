// The orientation freedom's genes (planning/freedom_genes.hpp): how many, what they decode to, the
// round trip, the rotations they give, and the seed the search starts from.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "bezga/core/math.hpp"
#include "bezga/geometry/bezier.hpp"
#include "bezga/planning/freedom_genes.hpp"

namespace bezga {
namespace {

Scenario with_freedom(double lo, double hi, double tilt) {
  Scenario s;
  s.free_axis_rotation = std::array<double, 2>{lo, hi};
  s.tilt_tolerance = tilt;
  return s;
}

TEST(FreedomGenes, OneCurveForTheAngleTwoMoreForTheTilt) {
  EXPECT_EQ(freedom_gene_count(Scenario{}, 3), 0);
  EXPECT_EQ(freedom_gene_count(with_freedom(-1, 1, 0), 3), 4);
  EXPECT_EQ(freedom_gene_count(with_freedom(-1, 1, 0.1), 4), 15);
  Scenario tilt_only;
  tilt_only.tilt_tolerance = 0.1;
  EXPECT_EQ(freedom_gene_count(tilt_only, 2), 6);
}

// Every gene decodes into the allowed sets, and so (convex hull) does every point of the curves.
TEST(FreedomGenes, AnyGenesDecodeIntoTheIntervalAndTheDisc) {
  const Scenario s = with_freedom(-0.4, 1.3, 0.09);
  const int order = 4;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> gene(-6.0, 6.0);
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(201, 0.0, 1.0);
  for (int trial = 0; trial < 500; ++trial) {
    std::vector<double> genes(freedom_gene_count(s, order));
    for (double& g : genes) g = gene(rng);
    Points cp;
    decode_freedom(s, order, genes.data(), cp);
    ASSERT_EQ(cp.rows(), order + 1);
    const Points curve = bezier_evaluate(cp, t);
    for (int i = 0; i < curve.rows(); ++i) {
      EXPECT_GE(curve(i, 0), -0.4 - 1e-12);
      EXPECT_LE(curve(i, 0), 1.3 + 1e-12);
      EXPECT_LE(std::hypot(curve(i, 1), curve(i, 2)), 0.09 * (1 + 1e-12));
    }
  }
}

TEST(FreedomGenes, TheGeneScaleReachesBothEndsOfTheInterval) {
  const Scenario s = with_freedom(-0.4, 1.3, 0.0);
  const std::vector<double> genes{-kFreedomGeneScale, kFreedomGeneScale, 0.0};
  Points cp;
  decode_freedom(s, 2, genes.data(), cp);
  EXPECT_NEAR(cp(0, 0), -0.4, 1e-15);
  EXPECT_NEAR(cp(1, 0), 1.3, 1e-15);
  EXPECT_NEAR(cp(2, 0), 0.45, 1e-15);
  EXPECT_EQ(cp(0, 1), 0.0);
  EXPECT_EQ(cp(0, 2), 0.0);
}

TEST(FreedomGenes, EncodeThenDecodeGivesTheControlPointsBack) {
  const Scenario s = with_freedom(-kPi, kPi, 0.1);
  Points cp(4, 3);
  cp << -2.0, 0.03, -0.05, 0.5, 0.0, 0.0, 3.0, -0.07, 0.07, 1.0, 0.1, 0.0;
  const std::vector<double> genes = encode_freedom(s, cp);
  ASSERT_EQ(static_cast<int>(genes.size()), freedom_gene_count(s, 3));
  Points back;
  decode_freedom(s, 3, genes.data(), back);
  EXPECT_LT((back - cp).cwiseAbs().maxCoeff(), 1e-12) << back;
  // A control point outside the sets comes back clamped into them.
  Points outside = cp;
  outside(0, 0) = 5.0;
  outside(1, 1) = 0.5;
  decode_freedom(s, 3, encode_freedom(s, outside).data(), back);
  EXPECT_NEAR(back(0, 0), kPi, 1e-12);
  EXPECT_LE(std::hypot(back(1, 1), back(1, 2)), 0.1 * (1 + 1e-12));
}

// The rotation of a sample: the tool axis tilted by |tilt| from the nominal one, and turned by the
// angle about it.
TEST(FreedomGenes, RotationsTiltTheAxisByTheTiltAndTurnAboutIt) {
  const Eigen::Matrix3d nominal = rpy_to_rotation(0.3, -2.0, 0.7);
  const OrientationPath path(nominal);
  Points freedom(3, 3);
  freedom << 0.0, 0.0, 0.0, 1.2, 0.0, 0.0, -0.5, 0.06, -0.08;
  const std::vector<Eigen::Matrix3d> r = free_rotations(path, freedom);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0], nominal);
  EXPECT_LT((r[1].col(2) - nominal.col(2)).norm(), 1e-15);
  EXPECT_NEAR(std::acos(std::clamp(r[1].col(0).dot(nominal.col(0)), -1.0, 1.0)), 1.2, 1e-12);
  EXPECT_NEAR(std::acos(std::clamp(r[2].col(2).dot(nominal.col(2)), -1.0, 1.0)), 0.1, 1e-12);
  for (const auto& m : r) EXPECT_LT((m.transpose() * m - Eigen::Matrix3d::Identity()).norm(), 1e-14);
}

TEST(FreedomGenes, TheSeedAngleLiesInTheIntervalAndIsConstantWithoutAProfile) {
  const Robot robot = Robot::preset("paper-limited");
  EXPECT_EQ(best_endpoint_angle(robot, Scenario{}), 0.0);
  const Scenario s = with_freedom(0.5, 2.0, 0.0);
  const double angle = best_endpoint_angle(robot, s);
  EXPECT_GE(angle, 0.5);
  EXPECT_LE(angle, 2.0);
  const Points seed = seed_freedom(robot, s, 3, Points(0, 3), Points(0, 3));
  ASSERT_EQ(seed.rows(), 4);
  for (int j = 0; j < 4; ++j) {
    EXPECT_EQ(seed(j, 0), angle);
    EXPECT_EQ(seed(j, 1), 0.0);
    EXPECT_EQ(seed(j, 2), 0.0);
  }
}

}  // namespace
}  // namespace bezga
