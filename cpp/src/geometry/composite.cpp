// Composite paths (composite.hpp).
#include "bezga/geometry/composite.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "bezga/core/error.hpp"

namespace bezga {

Points elevate_order(const Eigen::Ref<const Points>& cp) {
  const int m = check_control_points(cp);
  if (m >= kMaxOrder) throw_invalid("elevate_order needs an order below ", kMaxOrder, ", got ", m);
  Points q(m + 2, 3);
  q.row(0) = cp.row(0);
  q.row(m + 1) = cp.row(m);
  for (int i = 1; i <= m; ++i) {
    const double a = static_cast<double>(i) / (m + 1);
    q.row(i) = a * cp.row(i - 1) + (1 - a) * cp.row(i);
  }
  return q;
}

Points c2_spline(const Eigen::Ref<const Points>& w, int order) {
  if (order < 3 || order > kMaxOrder) throw_invalid("order must be between 3 and 10 for a C2 spline, got ", order);
  const Eigen::Index k = w.rows() - 1;
  if (k < 1 || k > kMaxSegments || !w.allFinite())
    throw_invalid("waypoints must be 2 to ", kMaxSegments + 1, " finite points, got ", w.rows());
  // Tridiagonal system for the derivatives D_0..D_k (natural ends), Thomas' algorithm.
  const Eigen::Index n = k + 1;
  std::vector<double> c(static_cast<std::size_t>(n), 0.0);
  Points d(n, 3);
  double b0 = 2.0;
  c[0] = 1.0 / b0;
  d.row(0) = 3.0 * (w.row(1) - w.row(0)) / b0;
  for (Eigen::Index i = 1; i < n; ++i) {
    const double b = (i == k) ? 2.0 : 4.0;
    const Eigen::RowVector3d rhs = (i == k) ? Eigen::RowVector3d(3.0 * (w.row(k) - w.row(k - 1)))
                                            : Eigen::RowVector3d(3.0 * (w.row(i + 1) - w.row(i - 1)));
    const double denom = b - c[i - 1];
    c[i] = (i == k) ? 0.0 : 1.0 / denom;
    d.row(i) = (rhs - d.row(i - 1)) / denom;
  }
  for (Eigen::Index i = n - 2; i >= 0; --i) d.row(i) -= c[i] * d.row(i + 1);
  Points out(k * (order + 1), 3);
  for (Eigen::Index s = 0; s < k; ++s) {
    Points cubic(4, 3);
    cubic.row(0) = w.row(s);
    cubic.row(1) = w.row(s) + d.row(s) / 3.0;
    cubic.row(2) = w.row(s + 1) - d.row(s + 1) / 3.0;
    cubic.row(3) = w.row(s + 1);
    Points seg = cubic;
    for (int m = 3; m < order; ++m) seg = elevate_order(seg);
    out.middleRows(s * (order + 1), order + 1) = seg;
  }
  return out;
}

namespace {
int chain_order(const Eigen::Ref<const Points>& stacked, int segments) {
  if (segments < 1 || stacked.rows() % segments != 0)
    throw_invalid("segments must divide the control points' rows (", stacked.rows(), "), got ", segments);
  const int order = static_cast<int>(stacked.rows() / segments) - 1;
  check_order(order, "composite segment order");
  return order;
}
}  // namespace

Points composite_segment(const Eigen::Ref<const Points>& stacked, int segments, int s) {
  const int order = chain_order(stacked, segments);
  if (s < 0 || s >= segments) throw_invalid("segment must be between 0 and ", segments - 1, ", got ", s);
  return stacked.middleRows(static_cast<Eigen::Index>(s) * (order + 1), order + 1);
}

Points sample_composite(const Eigen::Ref<const Points>& stacked, int segments, int n) {
  const int order = chain_order(stacked, segments);
  if (n < 2) throw_invalid("n must be at least 2, got ", n);
  if (!stacked.allFinite()) throw_invalid("control_points must be finite");
  Points out(n, 3);
  double weights[kMaxOrder + 1];
  for (int i = 0; i < n; ++i) {
    const double u = static_cast<double>(i) * segments / (n - 1);
    const int s = std::min(static_cast<int>(std::floor(u)), segments - 1);
    const double t = (i == n - 1) ? 1.0 : u - s;
    bernstein(order, t, weights);
    Eigen::RowVector3d p = Eigen::RowVector3d::Zero();
    const Eigen::Index base = static_cast<Eigen::Index>(s) * (order + 1);
    for (int j = 0; j <= order; ++j) p += weights[j] * stacked.row(base + j);
    out.row(i) = p;
  }
  out.row(0) = stacked.row(0);
  out.row(n - 1) = stacked.row(stacked.rows() - 1);
  return out;
}

ArcLengthSamples arc_length_samples(const Eigen::Ref<const Points>& polyline, int count) {
  const Eigen::Index k = polyline.rows();
  if (k < 2 || !polyline.allFinite()) throw_invalid("polyline must be at least 2 finite points, got ", k);
  if (count < 2) throw_invalid("count must be at least 2, got ", count);
  std::vector<double> cumulative(static_cast<std::size_t>(k), 0.0);
  for (Eigen::Index i = 1; i < k; ++i)
    cumulative[i] = cumulative[i - 1] + (polyline.row(i) - polyline.row(i - 1)).norm();
  ArcLengthSamples out;
  out.length = cumulative.back();
  out.points.resize(count, 3);
  out.edge.resize(static_cast<std::size_t>(count));
  Eigen::Index seg = 0;
  for (int i = 0; i < count; ++i) {
    const double s = out.length * i / (count - 1);
    while (seg + 2 < k && cumulative[seg + 1] < s) ++seg;
    const double span = cumulative[seg + 1] - cumulative[seg];
    const double t = span > 0 ? std::min(1.0, std::max(0.0, (s - cumulative[seg]) / span)) : 0.0;
    out.points.row(i) = (1 - t) * polyline.row(seg) + t * polyline.row(seg + 1);
    out.edge[i] = static_cast<int>(seg);
  }
  out.points.row(0) = polyline.row(0);
  out.points.row(count - 1) = polyline.row(k - 1);
  return out;
}

Points resample_polyline(const Eigen::Ref<const Points>& polyline, int count) {
  return arc_length_samples(polyline, count).points;
}

}  // namespace bezga
