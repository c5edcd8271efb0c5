#pragma once
// What a plan (or the analysis of one given curve) reports.
//
// Every per-point array is an Eigen matrix with explicit row-major storage, so that a binding
// can hand it to NumPy as an (n, k) C-contiguous array without a copy. Point indices are
// 0-based throughout.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "bezga/analysis/route.hpp"
#include "bezga/geometry/bezier.hpp"
#include "bezga/kinematics/ik.hpp"
#include "bezga/planning/objective_kind.hpp"
#include "bezga/planning/scenario.hpp"
#include "bezga/planning/status.hpp"

namespace bezga {

// n x 9 rotations, one row-major 3 x 3 matrix per row.
using Rotations = Eigen::Matrix<double, Eigen::Dynamic, 9, Eigen::RowMajor>;

struct PlanResult {
  // --- the curve ---
  int order = 0;     // Bézier order (1 = straight line); a composite path's segment order
  int segments = 1;  // 1: one curve; > 1: a composite path, a C2 chain of curves (composite.hpp)
  // (order + 1) x 3 for one curve, row 0 = start, last row = goal; a composite path's segments
  // stacked: segments * (order + 1) rows, segment s from row s * (order + 1) (composite.hpp).
  Points control_points;
  Points path;  // n x 3, the evaluated points
  // n x 9: the tool rotation at each point, row-major (R(0,0), R(0,1), ..., R(2,2)); the
  // scenario's orientation, or with orientation freedom free_orientation of the freedom's samples.
  Rotations orientations;
  // With orientation freedom only (else 0 rows): the angle and tilt curves' control points,
  // (order + 1) x 3 (angle, tilt_x, tilt_y), and their samples at the points, n x 3 (rad).
  Points freedom_control_points;
  Points freedom;
  // With a changing orientation planned over its progress (the fraction curve, freedom_genes.hpp;
  // else empty): the slerp fraction's control points (order + 1) and its value at each point (n),
  // the nominal rotation at point i the slerp from R(rpy) to R(goal_rpy) at fraction[i].
  Eigen::VectorXd fraction_control_points;
  Eigen::VectorXd fraction;

  // --- the search (empty / 0 for an analysed curve: Planner::evaluate, order 1) ---
  Eigen::VectorXd best_fitness_history;  // one entry per generation run: that generation's best
  Eigen::VectorXd mean_fitness_history;  // one entry per generation run: that generation's mean
  double best_fitness = std::numeric_limits<double>::quiet_NaN();  // the objective's value of this curve
  int best_generation = 0;   // first generation (1-based; 1 = the initial population) whose best equals best_fitness
  int generations_run = 0;   // generations evaluated (including the initial population)
  bool interrupted = false;  // stopped by the progress callback or the cancel flag
  std::int64_t evaluations = 0;  // objective evaluations actually computed (the rest came from the cache)

  // --- the configurations along the path ---
  Availability available;            // n x 4: configuration C_k available at point i (docs/paper.md reading 3)
  BranchAvailability available8;     // n x 8: IK branch b valid at point i (ik.hpp numbering)
  int total_available = 0;           // sum of available (the raw 4-configuration counts, no lambda)
  int switches = 0;                  // on the fewest-switch route, gap runs included, without the +2 (route.hpp)
  int gaps = 0;                      // points with no configuration
  bool feasible = false;             // gaps == 0
  std::vector<RouteInterval> route;  // the fewest-switch route as intervals (configuration, first, last)
  PointLabels route_configuration;   // n: the route's configuration per point, -1 in a gap
  // n x 6: joint angles along the route, each point solved with the previous point's angles as
  // the reference (so the wrist branch and the 2*pi alternatives stay continuous); NaN in gaps.
  JointPath joint_angles;

  // --- obstacles ---
  // One per obstacle in the scenario's numbering, the boxes, then the cell's shapes
  // (Cell::shapes order): the smallest FCL distance from the path's points to it (0 = touches or
  // enters a box, a sphere, a cylinder or a point's ball; a mesh's distance is to its surface).
  Eigen::VectorXd min_clearance;
  // n: point within safe_distance of some obstacle, by exact distances (boxes in closed form, as
  // the objective; shapes by Cell::point_distance, where the objective counts the field's
  // conservative bound).
  PointFlags near_obstacle;
  int points_near_obstacles = 0;  // sum of near_obstacle

  // --- the status (status.hpp), for every result of every objective ---
  // executable: a controller may run the path as planned; infeasible: the roadmap proved no
  // executable path exists (reason says why; the path is the straight line, not an answer);
  // not-found: the path is not executable, reason says what it lacks, in numbers.
  Status status = Status::not_found;
  std::string reason;
  std::string verdict_code;           // the roadmap's code (roadmap.hpp); empty without a roadmap
  std::vector<std::string> warnings;  // each once: pieces left out of the clearance, the roadmap's notes
  PathCheck check;                    // the analysis of this path the status was decided from
  double roadmap_s = 0;               // time in the roadmap

  // --- what it was planned for: orientation at A and B, obstacles, safe distance, wrist margin ---
  Scenario scenario;

  // --- the run ---
  ObjectiveKind objective = ObjectiveKind::paper;
  double wall_time_s = 0;
  int threads = 1;         // threads the GA ran on (GAConfig::threads, or omp_get_max_threads() for 0)
  std::uint64_t seed = 0;  // GAConfig::seed
};

}  // namespace bezga
