#include "bezga/trajectory/spline.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "bezga/core/error.hpp"

namespace bezga {

CubicSpline::CubicSpline(const Eigen::Ref<const Eigen::VectorXd>& s, const Eigen::Ref<const RowMatrixXd>& y)
    : s_(s), y_(y) {
  const Eigen::Index n = s_.size();
  if (n < 2) throw_invalid("s must have at least 2 knots, got ", n);
  if (y_.rows() != n) throw_invalid("q must have one row per knot (", n, "), got ", y_.rows());
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!std::isfinite(s_[i])) throw_invalid("s[", i, "] must be finite, got ", s_[i]);
    if (i > 0 && !(s_[i] > s_[i - 1]))
      throw_invalid("s must increase strictly: s[", i, "] = ", s_[i], " is not above s[", i - 1, "] = ", s_[i - 1]);
  }
  if (!y_.allFinite()) {
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < y_.cols(); ++j)
        if (!std::isfinite(y_(i, j))) throw_invalid("q[", i, "][", j, "] must be finite, got ", y_(i, j));
  }
  m_ = RowMatrixXd::Zero(n, y_.cols());
  if (n == 2) return;  // the straight line
  std::vector<double> h(n - 1);
  for (Eigen::Index i = 0; i + 1 < n; ++i) h[i] = s_[i + 1] - s_[i];
  auto slope = [&](Eigen::Index i, Eigen::Index j) { return (y_(i + 1, j) - y_(i, j)) / h[i]; };
  if (n == 3) {  // not-a-knot on three knots: the one parabola, constant M
    for (Eigen::Index j = 0; j < y_.cols(); ++j) m_.col(j).setConstant(2 * (slope(1, j) - slope(0, j)) / (h[0] + h[1]));
    return;
  }
  // Unknowns M_1 .. M_{n-2}; M_0 and M_{n-1} follow from not-a-knot and are substituted into
  // the first and last interior equation.
  const Eigen::Index k = n - 2;
  std::vector<double> lower(k), diag(k), upper(k), c(k), rhs(k);
  for (Eigen::Index r = 0; r < k; ++r) {
    const Eigen::Index i = r + 1;
    lower[r] = h[i - 1];
    diag[r] = 2 * (h[i - 1] + h[i]);
    upper[r] = h[i];
  }
  const double h0 = h[0], h1 = h[1], hl = h[n - 2], hm = h[n - 3];
  // M_0 = ((h0 + h1) M_1 - h0 M_2) / h1
  diag[0] = (h0 + h1) * (h0 + 2 * h1) / h1;
  upper[0] = (h1 * h1 - h0 * h0) / h1;
  // M_{n-1} = ((hl + hm) M_{n-2} - hl M_{n-3}) / hm
  lower[k - 1] = (hm * hm - hl * hl) / hm;
  diag[k - 1] = (hm + hl) * (2 * hm + hl) / hm;
  for (Eigen::Index j = 0; j < y_.cols(); ++j) {
    for (Eigen::Index r = 0; r < k; ++r) rhs[r] = 6 * (slope(r + 1, j) - slope(r, j));
    // Thomas algorithm (forward sweep, back substitution).
    std::vector<double> d(diag);
    for (Eigen::Index r = 1; r < k; ++r) {
      const double w = lower[r] / d[r - 1];
      d[r] -= w * upper[r - 1];
      rhs[r] -= w * rhs[r - 1];
    }
    c[k - 1] = rhs[k - 1] / d[k - 1];
    for (Eigen::Index r = k - 2; r >= 0; --r) c[r] = (rhs[r] - upper[r] * c[r + 1]) / d[r];
    for (Eigen::Index r = 0; r < k; ++r) m_(r + 1, j) = c[r];
    m_(0, j) = ((h0 + h1) * m_(1, j) - h0 * m_(2, j)) / h1;
    m_(n - 1, j) = ((hl + hm) * m_(n - 2, j) - hl * m_(n - 3, j)) / hm;
  }
}

int CubicSpline::segment(double s) const {
  const Eigen::Index n = s_.size();
  const double* begin = s_.data();
  const double* it = std::upper_bound(begin, begin + n, s);
  const Eigen::Index i = (it - begin) - 1;
  return static_cast<int>(std::clamp<Eigen::Index>(i, 0, n - 2));
}

void CubicSpline::evaluate(double s, double* value, double* first, double* second, int segment_hint) const {
  const int i = segment_hint >= 0 ? segment_hint : segment(s);
  const double h = s_[i + 1] - s_[i];
  const double a = (s_[i + 1] - s) / h, b = (s - s_[i]) / h;
  const Eigen::Index cols = y_.cols();
  for (Eigen::Index j = 0; j < cols; ++j) {
    const double y0 = y_(i, j), y1 = y_(i + 1, j), m0 = m_(i, j), m1 = m_(i + 1, j);
    if (value) value[j] = a * y0 + b * y1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * h * h / 6;
    if (first) first[j] = (y1 - y0) / h - (3 * a * a - 1) / 6 * h * m0 + (3 * b * b - 1) / 6 * h * m1;
    if (second) second[j] = a * m0 + b * m1;
  }
}

}  // namespace bezga
