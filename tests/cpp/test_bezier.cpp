#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "bezga/core/error.hpp"
#include "bezga/geometry/bezier.hpp"

namespace bezga {
namespace {

Points random_control_points(int order, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  Points cp(order + 1, 3);
  for (int i = 0; i <= order; ++i)
    for (int c = 0; c < 3; ++c) cp(i, c) = u(rng);
  return cp;
}

Points paper_line() {
  Points cp(2, 3);
  cp << -0.1, 0.2, 0.7, 0.3, -0.1, 0.4;
  return cp;
}

TEST(Bezier, BernsteinWeightsAreNonNegativeAndSumToOne) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0, 1);
  double w[kMaxOrder + 1];
  for (int order = kMinOrder; order <= kMaxOrder; ++order)
    for (int k = 0; k < 200; ++k) {
      const double t = k < 2 ? k : u(rng);
      bernstein(order, t, w);
      double sum = 0;
      for (int j = 0; j <= order; ++j) {
        EXPECT_GE(w[j], 0.0);
        sum += w[j];
      }
      EXPECT_NEAR(sum, 1.0, 1e-14) << "order " << order << " t " << t;
    }
}

TEST(Bezier, BernsteinMatchesTheClosedForm) {
  double w[kMaxOrder + 1];
  for (int order = kMinOrder; order <= kMaxOrder; ++order)
    for (double t : {0.0, 0.13, 0.5, 0.77, 1.0}) {
      bernstein(order, t, w);
      for (int i = 0; i <= order; ++i) {
        const double binom = std::tgamma(order + 1) / (std::tgamma(i + 1) * std::tgamma(order - i + 1));
        EXPECT_NEAR(w[i], binom * std::pow(t, i) * std::pow(1 - t, order - i), 1e-13);
      }
    }
}

TEST(Bezier, BernsteinPowerFormAgreesWithDeCasteljauUpToRounding) {
  double a[kMaxOrder + 1], b[kMaxOrder + 1];
  for (int order = kMinOrder; order <= kMaxOrder; ++order)
    for (double t : {0.0, 0.005, 0.13, 0.5, 0.77, 0.995, 1.0}) {
      bernstein(order, t, a);
      bernstein_power_form(order, t, b);
      for (int i = 0; i <= order; ++i) EXPECT_NEAR(a[i], b[i], 1e-14) << "order " << order << " t " << t << " i " << i;
      if (t == 0.0 || t == 1.0)  // exactly the end weights, as de Casteljau's
        for (int i = 0; i <= order; ++i) EXPECT_EQ(a[i], b[i]) << "order " << order << " t " << t << " i " << i;
    }
}

TEST(Bezier, TheCurveHitsTheEndpointsExactly) {
  std::mt19937_64 rng(2);
  for (int order = kMinOrder; order <= kMaxOrder; ++order) {
    const Points cp = random_control_points(order, rng);
    for (const Spacing spacing : {Spacing::kParameter, Spacing::kArcLength}) {
      const Points path = sample_curve(cp, 57, spacing);
      EXPECT_EQ(path.row(0), cp.row(0)) << "order " << order;
      EXPECT_EQ(path.row(56), cp.row(order)) << "order " << order;
    }
  }
}

TEST(Bezier, OrderOneIsTheStraightLine) {
  const Points cp = paper_line();
  const Points path = sample_curve(cp, 1000);
  for (int i = 0; i < 1000; ++i) {
    const double t = i / 999.0;
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(path(i, c), (1 - t) * cp(0, c) + t * cp(1, c), 1e-15);
  }
  // Equal spacing in t is equal spacing in length on a line: both spacings agree.
  const Points by_length = sample_curve(cp, 1000, Spacing::kArcLength);
  EXPECT_LT((by_length - path).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_NEAR(arc_length(cp), (cp.row(1) - cp.row(0)).norm(), 1e-13);  // 5000 nodes summed
}

TEST(Bezier, ElevatingTheDegreeKeepsTheCurve) {
  // A straight line written as an order-3 curve with evenly placed inner points is the same
  // line, equally parameterised.
  const Points line = paper_line();
  Points cubic(4, 3);
  for (int j = 0; j <= 3; ++j) cubic.row(j) = line.row(0) + (j / 3.0) * (line.row(1) - line.row(0));
  EXPECT_LT((sample_curve(cubic, 101) - sample_curve(line, 101)).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(Bezier, DerivativesAgreeWithFiniteDifferences) {
  std::mt19937_64 rng(3);
  const double h = 1e-5;
  for (int order = kMinOrder; order <= kMaxOrder; ++order) {
    const Points cp = random_control_points(order, rng);
    Eigen::VectorXd t(7), tp(7), tm(7);
    t << 0.01, 0.1, 0.3, 0.5, 0.62, 0.9, 0.99;
    tp = t.array() + h;
    tm = t.array() - h;
    const Points p = bezier_evaluate(cp, t), pp = bezier_evaluate(cp, tp), pm = bezier_evaluate(cp, tm);
    const Points d1 = bezier_evaluate(cp, t, 1), d1p = bezier_evaluate(cp, tp, 1), d1m = bezier_evaluate(cp, tm, 1);
    const Points d2 = bezier_evaluate(cp, t, 2);
    const Points fd1 = (pp - pm) / (2 * h);
    const Points fd2 = (pp - 2 * p + pm) / (h * h);
    const Points fd2_from_d1 = (d1p - d1m) / (2 * h);
    const double scale = 1 + cp.cwiseAbs().maxCoeff() * order * order;
    EXPECT_LT((d1 - fd1).cwiseAbs().maxCoeff(), 1e-6 * scale) << "order " << order;
    EXPECT_LT((d2 - fd2_from_d1).cwiseAbs().maxCoeff(), 1e-5 * scale * order) << "order " << order;
    EXPECT_LT((d2 - fd2).cwiseAbs().maxCoeff(), 1e-2 * scale * order) << "order " << order;
  }
}

TEST(Bezier, DerivativesAtTheEndsAreTheControlPolygonsDirections) {
  std::mt19937_64 rng(4);
  const Points cp = random_control_points(4, rng);
  Eigen::VectorXd t(2);
  t << 0, 1;
  const Points d1 = bezier_evaluate(cp, t, 1);
  EXPECT_LT((d1.row(0) - 4 * (cp.row(1) - cp.row(0))).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((d1.row(1) - 4 * (cp.row(4) - cp.row(3))).cwiseAbs().maxCoeff(), 1e-14);
  const Points d2 = bezier_evaluate(cp, t, 2);
  EXPECT_LT((d2.row(0) - 12 * (cp.row(2) - 2 * cp.row(1) + cp.row(0))).cwiseAbs().maxCoeff(), 1e-13);
  // The second derivative of a line is zero.
  EXPECT_EQ(bezier_evaluate(paper_line(), t, 2).cwiseAbs().maxCoeff(), 0.0);
}

// Length of the curve between t0 and t1 measured independently: a 200-piece polyline.
double piece_length(const Points& cp, double t0, double t1) {
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(201, t0, t1);
  const Points p = bezier_evaluate(cp, t);
  double sum = 0;
  for (int i = 0; i < 200; ++i) sum += (p.row(i + 1) - p.row(i)).norm();
  return sum;
}

TEST(Bezier, ArcLengthSpacingGivesEqualPieces) {
  std::mt19937_64 rng(5);
  for (int order : {2, 3, 4, 7, 10}) {
    const Points cp = random_control_points(order, rng);
    const int n = 200;
    const Eigen::VectorXd t = arc_length_parameters(cp, n);
    const double piece = arc_length(cp) / (n - 1);
    double worst = 0;
    for (int i = 0; i + 1 < n; ++i) worst = std::max(worst, std::abs(piece_length(cp, t[i], t[i + 1]) - piece));
    EXPECT_LT(worst / piece, 1e-5) << "order " << order;
  }
}

TEST(Bezier, ArcLengthSpacingGivesNearEqualChords) {
  // The paper's Table 4 third-order curve: gently curved, so chords and arc pieces agree closely.
  Points cp(4, 3);
  cp << -0.1, 0.2, 0.7, 0.3299, 0.3317, 0.4009, 0.5517, 0.5517, 0.5517, 0.3, -0.1, 0.4;
  const int n = 1000;
  const Points path = sample_curve(cp, n, Spacing::kArcLength);
  Eigen::VectorXd chord(n - 1);
  for (int i = 0; i + 1 < n; ++i) chord[i] = (path.row(i + 1) - path.row(i)).norm();
  EXPECT_LT((chord.array() - chord.mean()).abs().maxCoeff() / chord.mean(), 1e-4);
  EXPECT_NEAR(chord.sum(), arc_length(cp), 1e-5 * arc_length(cp));
  // Equal steps in t are far from equal in length on the same curve (the test has teeth).
  const Points by_t = sample_curve(cp, n);
  Eigen::VectorXd chord_t(n - 1);
  for (int i = 0; i + 1 < n; ++i) chord_t[i] = (by_t.row(i + 1) - by_t.row(i)).norm();
  EXPECT_GT((chord_t.array() - chord_t.mean()).abs().maxCoeff() / chord_t.mean(), 0.1);
}

TEST(Bezier, ArcLengthParametersAreIncreasingAndTheLengthConverges) {
  std::mt19937_64 rng(6);
  const Points cp = random_control_points(5, rng);
  const Eigen::VectorXd t = arc_length_parameters(cp, 300);
  EXPECT_EQ(t[0], 0.0);
  EXPECT_EQ(t[299], 1.0);
  for (int i = 0; i + 1 < 300; ++i) EXPECT_LT(t[i], t[i + 1]);
  EXPECT_NEAR(arc_length(cp, 50), arc_length(cp, 5000), 1e-10);
}

TEST(Bezier, ZeroLengthCurveFallsBackToEqualParameters) {
  Points cp(3, 3);
  cp.rowwise() = Eigen::RowVector3d(0.1, 0.2, 0.3);
  const Eigen::VectorXd t = arc_length_parameters(cp, 5);
  for (int i = 0; i < 5; ++i) EXPECT_DOUBLE_EQ(t[i], i / 4.0);
}

TEST(Bezier, SamplerMatchesTheWeightMatrixProduct) {
  std::mt19937_64 rng(7);
  const Points cp = random_control_points(3, rng);
  PathSampler sampler(3, 250);
  Points out(250, 3);
  sampler.sample(cp.data(), out.data());
  EXPECT_LT((out - sampler.weights() * cp).cwiseAbs().maxCoeff(), 1e-15);
  // Copies share the weights and give the same bits.
  PathSampler copy = sampler;
  Points again(250, 3);
  copy.sample(cp.data(), again.data());
  EXPECT_EQ(out, again);
  EXPECT_EQ(&copy.weights(), &sampler.weights());
}

TEST(Bezier, BadInputNamesTheField) {
  Points twelve = Points::Zero(12, 3);
  try {
    sample_curve(twelve, 10);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "control_points must have 2 to 11 rows (order 1 to 10), got 12");
  }
  Points bad = paper_line();
  bad(1, 2) = std::nan("");
  try {
    sample_curve(bad, 10);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "control_points[1][2] must be finite, got nan");
  }
  EXPECT_THROW(sample_curve(paper_line(), 1), InvalidArgument);
  EXPECT_THROW(PathSampler(11, 10), InvalidArgument);
  EXPECT_THROW(PathSampler(0, 10), InvalidArgument);
  EXPECT_THROW(bezier_evaluate(paper_line(), Eigen::VectorXd::Zero(1), 3), InvalidArgument);
  try {
    check_order(11);
    FAIL();
  } catch (const std::invalid_argument& e) {  // InvalidArgument is a std::invalid_argument
    EXPECT_STREQ(e.what(), "order must be between 1 and 10, got 11");
  }
}

}  // namespace
}  // namespace bezga
