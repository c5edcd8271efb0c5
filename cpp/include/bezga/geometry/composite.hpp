#pragma once
// Composite paths: a C2-continuous chain of Bézier segments of one order (3..10).
//
// Storage: `segments` curves stacked in one Points matrix of segments * (order + 1) rows;
// segment s is rows s * (order + 1) .. s * (order + 1) + order, and its last row equals the
// first row of segment s + 1. Each segment runs over its own t in [0, 1]; the chain's global
// parameter is u = s + t in [0, segments].
//
// c2_spline builds the interpolating cubic spline through waypoints W_0 .. W_k (uniform
// parameter, one unit per segment, natural ends: zero second derivative at A and B): its
// derivatives D_i solve D_{i-1} + 4 D_i + D_{i+1} = 3 (W_{i+1} - W_{i-1}) (Thomas' algorithm), and
// segment i is the cubic W_i, W_i + D_i / 3, W_{i+1} - D_{i+1} / 3, W_{i+1}. First and second
// derivatives in u agree at every joint. For an order above 3 each cubic is degree-elevated,
// which keeps the curve, so the joints stay C2 (up to rounding).
#include <Eigen/Core>
#include <vector>

#include "bezga/geometry/bezier.hpp"

namespace bezga {

constexpr int kMaxSegments = 256;

// The same curve one order higher: (order + 2) x 3 control points.
Points elevate_order(const Eigen::Ref<const Points>& control_points);

// The C2 spline through the waypoints ((k + 1) x 3, k >= 1 segments, finite) as k stacked
// segments of this order (3..10). Throws InvalidArgument naming the bad argument.
Points c2_spline(const Eigen::Ref<const Points>& waypoints, int order = 3);

// Segment s of a stacked chain ((order + 1) x 3).
Points composite_segment(const Eigen::Ref<const Points>& stacked, int segments, int s);

// n points of a chain (n >= 2), equally spaced in u: point i at u = i * segments / (n - 1), in
// segment min(floor(u), segments - 1) at t = u - s. The first point is exactly row 0, the last
// exactly the last row.
Points sample_composite(const Eigen::Ref<const Points>& stacked, int segments, int n);

// count points of a polyline (k x 3, k >= 2, finite) equally spaced in arc length, its ends
// exactly: point i at arc length L i / (count - 1) (L the polyline's length), on the first edge
// whose end lies at or beyond it, interpolated linearly there; a point on an edge of zero length
// is that edge's start. Throws InvalidArgument naming the bad argument.
Points resample_polyline(const Eigen::Ref<const Points>& polyline, int count);

// The same points, with the edge each lies on and the polyline's length.
struct ArcLengthSamples {
  Points points;          // count x 3, as resample_polyline
  std::vector<int> edge;  // edge[i] = s: point i lies on the edge from row s to row s + 1
  double length = 0;      // L, m
};
ArcLengthSamples arc_length_samples(const Eigen::Ref<const Points>& polyline, int count);

}  // namespace bezga
