#include "bezga/geometry/bezier.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include "bezga/core/error.hpp"
#include "detail/number_format.hpp"

namespace bezga {
namespace {

constexpr int kMaxControlPoints = kMaxOrder + 1;

// 5-node Gauss-Legendre rule on [0, 1]: exact for polynomials of degree 9.
constexpr std::array<double, 5> kGaussNodes = {0.5 - 0.5 * 0.9061798459386640, 0.5 - 0.5 * 0.5384693101056831, 0.5,
                                               0.5 + 0.5 * 0.5384693101056831, 0.5 + 0.5 * 0.9061798459386640};
constexpr std::array<double, 5> kGaussWeights = {0.5 * 0.2369268850561891, 0.5 * 0.4786286704993665,
                                                 0.5 * 0.5688888888888889, 0.5 * 0.4786286704993665,
                                                 0.5 * 0.2369268850561891};
// The arc-length table has at least this many steps, so that short paths (small n) still
// get an accurate length function.
constexpr int kMinArcLengthSteps = 256;
constexpr int kNewtonSteps = 4;
constexpr double kArcLengthTolerance = 1e-12;
// Hermite inversion is used where both end speeds of a table step exceed this fraction of
// the step's mean speed.
constexpr double kWellConditioned = 0.25;

double binomial(int n, int k) {
  double c = 1;
  for (int i = 1; i <= k; ++i) c = c * (n - k + i) / i;
  return c;
}

// The curve's point at t into out[3].
void point_at(const double* cp, int order, double t, double* out) {
  double w[kMaxControlPoints];
  bernstein(order, t, w);
  double x = 0, y = 0, z = 0;
  for (int j = 0; j <= order; ++j) {
    x += w[j] * cp[3 * j];
    y += w[j] * cp[3 * j + 1];
    z += w[j] * cp[3 * j + 2];
  }
  out[0] = x, out[1] = y, out[2] = z;
}

// The hodograph: P'(t) = sum_i B_i^{m-1}(t) D_i with D_i = m (P_{i+1} - P_i).
struct Hodograph {
  int degree = 0;  // m - 1
  double d[kMaxOrder][3] = {};

  Hodograph(const double* cp, int order) : degree(order - 1) {
    for (int i = 0; i < order; ++i)
      for (int c = 0; c < 3; ++c) d[i][c] = order * (cp[3 * (i + 1) + c] - cp[3 * i + c]);
  }
  double speed(double t) const {
    double w[kMaxControlPoints];
    bernstein(degree, t, w);
    double x = 0, y = 0, z = 0;
    for (int i = 0; i <= degree; ++i) {
      x += w[i] * d[i][0];
      y += w[i] * d[i][1];
      z += w[i] * d[i][2];
    }
    return std::sqrt(x * x + y * y + z * z);
  }
  // Length of the curve between a and b.
  double length(double a, double b) const {
    const double h = b - a;
    double sum = 0;
    for (int k = 0; k < 5; ++k) sum += kGaussWeights[k] * speed(a + h * kGaussNodes[k]);
    return h * sum;
  }
};

int arc_length_steps(int n) { return std::max(n - 1, kMinArcLengthSteps); }

// Doubles of scratch that arc_length_fill needs: the length and the speed at every node.
std::size_t arc_length_scratch(int n) { return 2 * (static_cast<std::size_t>(arc_length_steps(n)) + 1); }

// Arc-length parameters (see the header) into t[0..n-1], with arc_length_scratch(n) doubles.
void arc_length_fill(const double* cp, int order, int n, double* scratch, double* t) {
  const Hodograph h(cp, order);
  const int steps = arc_length_steps(n);
  const double dt = 1.0 / steps;
  double* cumulative = scratch;         // S(t_j)
  double* speed = scratch + steps + 1;  // |P'(t_j)|
  cumulative[0] = 0;
  for (int j = 0; j < steps; ++j) cumulative[j + 1] = cumulative[j] + h.length(j * dt, (j + 1) * dt);
  for (int j = 0; j <= steps; ++j) speed[j] = h.speed(j * dt);
  const double total = cumulative[steps];
  t[0] = 0;
  t[n - 1] = 1;
  if (!(total > 0)) {  // a curve of zero length: every spacing is equal
    for (int i = 1; i < n - 1; ++i) t[i] = static_cast<double>(i) / (n - 1);
    return;
  }
  int j = 0;
  for (int i = 1; i < n - 1; ++i) {
    const double s = total * i / (n - 1);
    while (j < steps - 1 && cumulative[j + 1] < s) ++j;
    const double lo = j * dt, hi = (j + 1) * dt, piece = cumulative[j + 1] - cumulative[j];
    if (!(piece > 0)) {
      t[i] = lo;
      continue;
    }
    const double x = std::min(1.0, std::max(0.0, (s - cumulative[j]) / piece));
    // On a segment where the speed stays comparable to its mean, t(s) is smooth: cubic
    // Hermite interpolation with the end slopes dt/ds = 1/|P'| (error O(ds^4)).
    const double mean_speed = piece / dt;
    if (speed[j] > kWellConditioned * mean_speed && speed[j + 1] > kWellConditioned * mean_speed) {
      const double m0 = mean_speed / speed[j], m1 = mean_speed / speed[j + 1];
      const double x2 = x * x, x3 = x2 * x;
      const double tau = (x3 - 2 * x2 + x) * m0 + (3 * x2 - 2 * x3) + (x3 - x2) * m1;
      t[i] = lo + dt * std::min(1.0, std::max(0.0, tau));
      continue;
    }
    // Near a point of zero speed (a cusp): Newton on S(u) - s from the linear guess, kept in
    // the bracket; it converges quadratically, stop below 1e-12 of the length.
    double u = lo + dt * x;
    for (int k = 0; k < kNewtonSteps; ++k) {
      const double f = cumulative[j] + h.length(lo, u) - s;
      if (std::abs(f) <= kArcLengthTolerance * total) break;
      const double v = h.speed(u);
      if (!(v > 0)) break;
      u = std::min(hi, std::max(lo, u - f / v));
    }
    t[i] = u;
  }
}

// out_i = sum_j w_ij cp_j for n rows of order + 1 weights (row-major), order fixed.
template <int Order>
void weighted_sum(const double* w, const double* cp, double* out, int n) {
  double c[3 * (Order + 1)];
  for (int k = 0; k < 3 * (Order + 1); ++k) c[k] = cp[k];
  for (int i = 0; i < n; ++i, w += Order + 1, out += 3) {
    double x = 0, y = 0, z = 0;
    for (int j = 0; j <= Order; ++j) {
      x += w[j] * c[3 * j];
      y += w[j] * c[3 * j + 1];
      z += w[j] * c[3 * j + 2];
    }
    out[0] = x, out[1] = y, out[2] = z;
  }
}

template <int... Orders>
void weighted_sum_table(int order, const double* w, const double* cp, double* out, int n,
                        std::integer_sequence<int, Orders...>) {
  using Kernel = void (*)(const double*, const double*, double*, int);
  static constexpr Kernel kernels[] = {&weighted_sum<Orders + 1>...};
  kernels[order - 1](w, cp, out, n);
}

void weighted_sum_dispatch(int order, const double* w, const double* cp, double* out, int n) {
  weighted_sum_table(order, w, cp, out, n, std::make_integer_sequence<int, kMaxOrder>{});
}

void check_points(int n, const char* what) {
  if (n < 2) throw_invalid(what, " must be at least 2, got ", n);
}

}  // namespace

void check_order(int order, const std::string& what) {
  if (order < kMinOrder || order > kMaxOrder)
    throw_invalid(what, " must be between ", kMinOrder, " and ", kMaxOrder, ", got ", order);
}

int check_control_points(const Eigen::Ref<const Points>& cp, const std::string& what) {
  const Eigen::Index rows = cp.rows();
  if (rows < kMinOrder + 1 || rows > kMaxOrder + 1)
    throw_invalid(what, " must have ", kMinOrder + 1, " to ", kMaxOrder + 1, " rows (order ", kMinOrder, " to ",
                  kMaxOrder, "), got ", rows);
  for (Eigen::Index i = 0; i < rows; ++i)
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(cp(i, c)))
        throw_invalid(what, "[", i, "][", c, "] must be finite, got ", detail::shortest(cp(i, c)));
  return static_cast<int>(rows - 1);
}

void bernstein(int order, double t, double* w) noexcept {
  // de Casteljau on the basis: start from degree 0 and raise the degree one step at a time.
  const double s = 1.0 - t;
  w[0] = 1.0;
  for (int k = 1; k <= order; ++k) {
    w[k] = t * w[k - 1];
    for (int j = k - 1; j >= 1; --j) w[j] = s * w[j] + t * w[j - 1];
    w[0] = s * w[0];
  }
}

void bernstein_power_form(int order, double t, double* w) noexcept {
  double binom = 1;
  for (int j = 0; j <= order; ++j) {
    w[j] = binom * std::pow(t, j) * std::pow(1 - t, order - j);
    binom = binom * (order - j) / (j + 1);
  }
}

RowMatrixXd bernstein_matrix(int order, const Eigen::Ref<const Eigen::VectorXd>& t, int derivative) {
  check_order(order);
  if (derivative < 0) throw_invalid("derivative must be at least 0, got ", derivative);
  RowMatrixXd w = RowMatrixXd::Zero(t.size(), order + 1);
  if (derivative > order) return w;
  // P^(k)(t) = m!/(m-k)! sum_i B_i^{m-k}(t) Delta^k P_i, Delta^k P_i = sum_j (-1)^(k-j) C(k,j) P_{i+j}.
  const int low = order - derivative;
  double scale = 1;
  for (int i = 0; i < derivative; ++i) scale *= order - i;
  double b[kMaxControlPoints];
  for (Eigen::Index r = 0; r < t.size(); ++r) {
    bernstein(low, t[r], b);
    for (int i = 0; i <= low; ++i)
      for (int j = 0; j <= derivative; ++j) {
        const double sign = (derivative - j) % 2 == 0 ? 1.0 : -1.0;
        w(r, i + j) += scale * sign * binomial(derivative, j) * b[i];
      }
  }
  return w;
}

Eigen::VectorXd uniform_parameters(int n) {
  check_points(n, "n");
  Eigen::VectorXd t(n);
  for (int i = 0; i < n; ++i) t[i] = static_cast<double>(i) / (n - 1);
  t[n - 1] = 1.0;
  return t;
}

Points bezier_evaluate(const Eigen::Ref<const Points>& cp, const Eigen::Ref<const Eigen::VectorXd>& t, int derivative) {
  const int order = check_control_points(cp);
  if (derivative < 0 || derivative > 2) throw_invalid("derivative must be 0, 1 or 2, got ", derivative);
  // Coefficient-based: a GEMM here would start an OpenMP team (the core builds with -fopenmp).
  return bernstein_matrix(order, t, derivative).lazyProduct(cp);
}

double arc_length(const Eigen::Ref<const Points>& cp, int segments) {
  const int order = check_control_points(cp);
  if (segments < 1) throw_invalid("segments must be at least 1, got ", segments);
  const Points copy = cp;
  const Hodograph h(copy.data(), order);
  double total = 0;
  for (int j = 0; j < segments; ++j)
    total += h.length(static_cast<double>(j) / segments, static_cast<double>(j + 1) / segments);
  return total;
}

Eigen::VectorXd arc_length_parameters(const Eigen::Ref<const Points>& cp, int n) {
  const int order = check_control_points(cp);
  check_points(n, "n");
  const Points copy = cp;
  std::vector<double> scratch(arc_length_scratch(n));
  Eigen::VectorXd t(n);
  arc_length_fill(copy.data(), order, n, scratch.data(), t.data());
  return t;
}

Points sample_curve(const Eigen::Ref<const Points>& cp, int n, Spacing spacing) {
  const int order = check_control_points(cp);
  check_points(n, "n");
  PathSampler sampler(order, n, spacing);
  const Points copy = cp;
  Points out(n, 3);
  sampler.sample(copy.data(), out.data());
  return out;
}

PathSampler::PathSampler(int order, int points, Spacing spacing) : order_(order), points_(points), spacing_(spacing) {
  check_order(order);
  check_points(points, "points");
  auto w = std::make_shared<RowMatrixXd>(points, order + 1);
  for (int i = 0; i < points; ++i)
    bernstein(order, i == points - 1 ? 1.0 : static_cast<double>(i) / (points - 1), w->row(i).data());
  weights_ = std::move(w);
  if (spacing_ == Spacing::kArcLength) scratch_.resize(arc_length_scratch(points));
}

void PathSampler::sample(const double* cp, double* out) {
  if (spacing_ == Spacing::kParameter) {
    // One (n x (m+1)) * ((m+1) x 3) product, written out with the order fixed at compile
    // time (the control points stay in registers; 3x faster than a run-time inner loop).
    // Eigen's GEMM path would want a blocking buffer and an OpenMP team.
    weighted_sum_dispatch(order_, weights_->data(), cp, out, points_);
    return;
  }
  // Arc length: the parameters are written densely into the first n doubles of `out`, then
  // the rows are filled back to front. Row i overwrites doubles 3i..3i+2, which hold only
  // parameters t_k with k >= i, already used; t_i itself is read before its row is written.
  double* t = out;
  arc_length_fill(cp, order_, points_, scratch_.data(), t);
  for (int i = points_ - 1; i >= 0; --i) {
    const double ti = t[i];
    point_at(cp, order_, ti, out + 3 * i);
  }
}

}  // namespace bezga
