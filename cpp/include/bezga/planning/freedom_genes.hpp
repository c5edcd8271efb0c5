#pragma once
// The orientation freedom as genes (Scenario::free_axis_rotation, tilt_tolerance): beside the
// position curve a path carries scalar Bézier curves of the same order over the same parameter,
// the angle about the tool axis and, with a tilt tolerance, tilt_x and tilt_y (free_orientation,
// orientation.hpp). All their order + 1 control points are genes, the end points too (the
// rotation is free at A and B). Each control point is decoded into the allowed set: the angle
// into [lo, hi], the tilt pair into the disc of radius tilt_tolerance. Both sets are convex, so
// by the convex hull property every point of the curves stays inside them.
//
// Decoding, per gene g: u = triangle(g / kFreedomGeneScale) in [-1, 1] (the identity on
// [-1, 1], reflected beyond, so every gene the GA can make decodes and no stretch of genes is
// flat); angle = mid + half * u; the tilt pair (u_x, u_y) is mapped from the square onto the disc
// radially, (u_x, u_y) * max(|u_x|, |u_y|) / |(u_x, u_y)| * tilt_tolerance.
#include <vector>

#include "bezga/geometry/bezier.hpp"
#include "bezga/geometry/orientation.hpp"
#include "bezga/kinematics/robot.hpp"
#include "bezga/planning/scenario.hpp"

namespace bezga {

// The gene that decodes to the end of its range: genes in [-kFreedomGeneScale, kFreedomGeneScale]
// cover it once (inside GAConfig's default bounds).
constexpr double kFreedomGeneScale = 0.5;

// Control points per curve (order + 1) times the curves (1 for the angle, 3 with a tilt);
// 0 without orientation freedom.
int freedom_gene_count(const Scenario& scenario, int order);

// The freedom's control points, (order + 1) x 3 (angle, tilt_x, tilt_y), from its genes
// (freedom_gene_count values: the angle's control points, then tilt_x, tilt_y per control point).
// Without a free rotation the angle is 0; without a tilt both tilts are 0.
void decode_freedom(const Scenario& scenario, int order, const double* genes, Points& control_points);
// The genes that decode to these control points (each clamped into its allowed set first).
std::vector<double> encode_freedom(const Scenario& scenario, const Points& control_points);

// The rotation at each of n samples (rows of `freedom`, n x 3): free_orientation(nominal.at(i, n),
// angle, tilt_x, tilt_y).
std::vector<Eigen::Matrix3d> free_rotations(const OrientationPath& nominal, const Points& freedom);

// The angle about the tool axis to start the search from when nothing better is known: of 37
// angles evenly over [lo, hi] (and 0 when it is inside), the one with the most IK branches valid
// at A and at B together (ties: the smallest |angle|); 0 without a free rotation.
double best_endpoint_angle(const Robot& robot, const Scenario& scenario);

// The freedom's control points to seed the search with, (order + 1) x 3: from the roadmap's
// profile (k x 3 per polyline vertex, RoadmapResult::freedom) when it has one, by a least-squares
// fit over the polyline's arc length; else the constant best_endpoint_angle and no tilt.
Points seed_freedom(const Robot& robot, const Scenario& scenario, int order, const Points& polyline,
                    const Points& profile);

// The orientation's progress along a changing orientation (goal_rpy another rotation than rpy) as
// its own curve: the slerp fraction tau(t) from R(rpy) (tau 0) to R(goal_rpy) (tau 1), a scalar
// Bézier of the path's order over the path's parameter whose control points rise from 0 to 1. Rising
// control points make a rising curve (its derivative is a positive sum of their differences), so the
// orientation progresses with the path and never turns back, as the roadmap's orientation layers do.
// The genes are the order rises between consecutive control points: rise_j = (1 + triangle(g_j /
// kFreedomGeneScale)) / 2 in [0, 1], normalised to sum 1 (all zero: equal rises); all-zero genes
// give equal rises, the control points j / order, and so tau(t) = t, the scenario's own slerp.
int fraction_gene_count(int order);
// The fraction's control points (order + 1, 0 first, 1 last) from its genes.
void decode_fraction(int order, const double* genes, Eigen::VectorXd& control_points);
// The genes that decode to these control points (made rising within [0, 1] first).
std::vector<double> encode_fraction(const Eigen::VectorXd& control_points);
// The fraction's control points to seed the search with: the least-squares fit of the roadmap's
// fraction per polyline vertex (RoadmapResult::fractions) over the polyline's arc length, made
// rising within [0, 1]; the control points j / order (the scenario's slerp) when there is none.
Eigen::VectorXd seed_fraction(int order, const Points& polyline, const Eigen::VectorXd& fractions);

// Where a path's tool axis leaves the tilt tolerance: the largest angle between the tool's z axis
// and its nominal direction over the samples of `orientations` (n x 9, row-major), and the point.
// The nominal rotation at point i is the slerp from R(rpy) to R(goal_rpy) at `fraction`[i] when
// given (n values), else at i / (n - 1). Between two samples the analysis' precision check holds
// the motion within its orientation precision of the slerp between them (executable.hpp).
struct AxisTilt {
  double largest = 0;  // rad
  int index = -1;      // where it is largest; -1 for an empty path
};
AxisTilt largest_axis_tilt(
    const Scenario& scenario,
    const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 9, Eigen::RowMajor>>& orientations,
    const Eigen::VectorXd& fraction);

}  // namespace bezga
