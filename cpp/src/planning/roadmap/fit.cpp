// fit_bezier (roadmap.hpp): the least-squares Bezier curve through the roadmap's polyline, the
// planner's first seed.
#include <algorithm>

#include "bezga/core/error.hpp"
#include "bezga/geometry/bezier.hpp"
#include "bezga/geometry/composite.hpp"
#include "bezga/planning/roadmap.hpp"

namespace bezga {

Points fit_bezier(const Eigen::Ref<const Points>& polyline, int order, int samples) {
  check_order(order);
  const Eigen::Index k = polyline.rows();
  if (k < 2 || !polyline.allFinite()) throw_invalid("fit_bezier needs a finite polyline of at least 2 points, got ", k);
  samples = std::max(samples, order + 2);
  const Points x = resample_polyline(polyline, samples);
  Points cp(order + 1, 3);
  cp.row(0) = polyline.row(0);
  cp.row(order) = polyline.row(k - 1);
  if (order == 1) return cp;
  // Sample i at t = i / (samples - 1); the end control points' terms move to the right-hand side.
  Eigen::MatrixXd basis(samples, order - 1);
  Eigen::MatrixXd rhs(samples, 3);
  double w[kMaxOrder + 1];
  for (int i = 0; i < samples; ++i) {
    bernstein_power_form(order, static_cast<double>(i) / (samples - 1), w);
    for (int j = 1; j < order; ++j) basis(i, j - 1) = w[j];
    rhs.row(i) = x.row(i) - w[0] * cp.row(0) - w[order] * cp.row(order);
  }
  const Eigen::MatrixXd inner = basis.colPivHouseholderQr().solve(rhs);
  for (int j = 1; j < order; ++j) cp.row(j) = inner.row(j - 1);
  return cp;
}

}  // namespace bezga
