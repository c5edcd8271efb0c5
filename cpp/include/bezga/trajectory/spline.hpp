#pragma once
// A cubic spline through samples, many columns at once: the smooth fit that gives a joint path
// its derivatives q'(s), q''(s) for time parameterization (trajectory.hpp).
//
// Not-a-knot end conditions (the third derivative is continuous at the second and the
// second-to-last knot), the default of scipy.interpolate.CubicSpline and so of toppra's
// SplineInterpolator, which the tests compare against. Two knots give the straight line, three
// the parabola through them. Stored in the moment form: values y_i and second derivatives M_i
// at the knots, solved once with the Thomas algorithm.
#include <Eigen/Core>

#include "bezga/geometry/bezier.hpp"

namespace bezga {

class CubicSpline {
 public:
  // s: n strictly increasing finite knots (n >= 2); y: n x m finite values.
  // Throws InvalidArgument naming "s" or "q" otherwise.
  CubicSpline(const Eigen::Ref<const Eigen::VectorXd>& s, const Eigen::Ref<const RowMatrixXd>& y);

  int knots() const { return static_cast<int>(s_.size()); }
  int columns() const { return static_cast<int>(y_.cols()); }
  const Eigen::VectorXd& s() const { return s_; }

  // The segment that holds s (clamped to the first and last), for evaluate's hint.
  int segment(double s) const;
  // Value, first and second derivative at s (each `columns()` doubles; nullptr = not wanted).
  // s outside [s_0, s_{n-1}] extrapolates the end cubic. segment: from segment(s) or -1.
  void evaluate(double s, double* value, double* first, double* second, int segment = -1) const;

 private:
  Eigen::VectorXd s_;
  RowMatrixXd y_, m_;  // values and second derivatives at the knots, n x m
};

}  // namespace bezga
