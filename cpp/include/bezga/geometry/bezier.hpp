#pragma once
// Bézier curves of order 1..10 in 3-D (the seed's equation (6)).
//
// A curve of order m has m + 1 control points, stored as an (m + 1) x 3 row-major matrix:
// row 0 is the start A, row m the goal B, rows 1..m-1 the inner control points that the
// GA chooses. Order 1 is the straight line from A to B.
//
//   P(t) = sum_i B_i^m(t) P_i,   B_i^m(t) = C(m, i) t^i (1 - t)^(m - i),   0 <= t <= 1.
//
// The planner's path is n points of the curve. For a fixed order and n, the parameter
// values t_0..t_{n-1} of equal spacing in t are the same for every curve, so the n x (m+1)
// weight matrix W_ij = B_j^m(t_i) is computed once and a path is one small matrix product
// W * P (PathSampler). Arc-length spacing depends on the curve and is computed per call,
// still without allocation.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

namespace bezga {

constexpr int kMinOrder = 1;
constexpr int kMaxOrder = 10;

// n x 3 row-major: control points and paths. Row-major so that a NumPy (n, 3) C array maps
// onto it without a copy, and so that point i is the three doubles at data() + 3 * i.
using Points = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
// Any row-major matrix of doubles (Bernstein weights: n x (order + 1)).
using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// How the n points of a path are spaced along the curve.
enum class Spacing {
  kParameter,  // equally spaced in t: t_i = i / (n - 1) (the seed's reading, docs/paper.md reading 9)
  kArcLength,  // equally spaced in arc length (see arc_length_parameters)
};

// Throws InvalidArgument unless order is in [kMinOrder, kMaxOrder]:
// "<what> must be between 1 and 10, got 11".
void check_order(int order, const std::string& what = "order");
// Throws InvalidArgument unless the matrix has 2..11 rows (order 1..10) and is finite;
// returns the order (rows - 1). `what` names the argument in the message.
int check_control_points(const Eigen::Ref<const Points>& control_points, const std::string& what = "control_points");

// The m + 1 Bernstein weights B_0^m(t) .. B_m^m(t) (de Casteljau's recurrence: non-negative,
// sum to 1 up to rounding, exactly (1, 0, ..., 0) at t = 0 and (0, ..., 0, 1) at t = 1, so the
// curve passes through A and B exactly). `weights` must hold order + 1 doubles. No allocation.
void bernstein(int order, double t, double* weights) noexcept;
// The same weights from their power form, C(m, i) t^i (1 - t)^(m - i), with std::pow and the
// binomial built up term by term: equal to bernstein()'s up to rounding, not bit for bit.
// fit_bezier (roadmap.hpp) uses it, so that its fits, the planner's first seeds, keep their bits.
void bernstein_power_form(int order, double t, double* weights) noexcept;

// Weights of the derivative-th derivative: P^(k)(t_i) = sum_j W_ij P_j. Row i is for t(i).
// derivative 0 gives the Bernstein weights; derivatives above the order give zeros.
RowMatrixXd bernstein_matrix(int order, const Eigen::Ref<const Eigen::VectorXd>& t, int derivative = 0);

// t_i = i / (n - 1), i = 0..n-1 (n >= 2).
Eigen::VectorXd uniform_parameters(int n);

// Points (derivative 0), first or second derivatives (1, 2) of the curve at the given t.
// Throws InvalidArgument on bad control points, or a derivative outside 0..2.
Points bezier_evaluate(const Eigen::Ref<const Points>& control_points, const Eigen::Ref<const Eigen::VectorXd>& t,
                       int derivative = 0);

// Length of the curve (Gauss-Legendre quadrature of |P'(t)|, 5 nodes on each of
// `segments` equal pieces of [0, 1]; exact to rounding for order 1).
double arc_length(const Eigen::Ref<const Points>& control_points, int segments = 1000);

// Parameters t_0 = 0 < ... < t_{n-1} = 1 whose points are equally spaced in arc length.
// Method: the cumulative length S(t) is tabulated at max(n - 1, 256) equal steps of t with
// 5-node Gauss-Legendre quadrature, with the speed |P'(t)| at every node. Each target length
// s_i = i L / (n - 1) is bracketed in the table and inverted by cubic Hermite interpolation
// of t(s) (end slopes 1 / |P'|; error O(ds^4)); on a step where the speed drops below a quarter
// of the step's mean (near a cusp), by Newton steps on S(t) - s_i = 0 kept inside the
// bracket. A curve of zero length gets equal steps in t.
Eigen::VectorXd arc_length_parameters(const Eigen::Ref<const Points>& control_points, int n);

// n points of the curve, spaced as asked (n >= 2).
Points sample_curve(const Eigen::Ref<const Points>& control_points, int n = 1000,
                    Spacing spacing = Spacing::kParameter);

// The planner's path sampler for one order and one point count. Equal-t spacing reuses the
// n x (order + 1) weight matrix built once (shared, read-only, between copies); arc-length
// spacing keeps its scratch inside the object. sample() allocates nothing; it is not
// reentrant: give each thread its own copy (copies are cheap: the weights are shared).
class PathSampler {
 public:
  PathSampler(int order, int points, Spacing spacing = Spacing::kParameter);

  int order() const { return order_; }
  int points() const { return points_; }
  Spacing spacing() const { return spacing_; }
  // n x (order + 1), the weights for equal spacing in t.
  const RowMatrixXd& weights() const { return *weights_; }

  // control_points: (order + 1) x 3 row-major; out: points() x 3 row-major.
  void sample(const double* control_points, double* out);

 private:
  int order_, points_;
  Spacing spacing_;
  std::shared_ptr<const RowMatrixXd> weights_;
  std::vector<double> scratch_;  // arc-length table (lengths and speeds at the nodes)
};

}  // namespace bezga
