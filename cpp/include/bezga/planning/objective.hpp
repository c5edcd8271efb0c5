#pragma once
// The planner's objective as a strategy: the GA (ga.hpp) sees only Objective, so a later
// objective (e.g. one that also scores executability) plugs in without touching the GA.
//
// Genes are the inner control points of a Bézier curve of a fixed order, row-major
// (order - 1) x 3: (x_1, y_1, z_1, x_2, ...). The curve's first and last control points are
// the scenario's start and goal. Order 1 has no genes: its one curve is the straight line.
// A scenario with orientation freedom adds the freedom's genes after them (freedom_genes.hpp):
// the angle (and tilt) curves of the same order, sampled at t_i = i / (n - 1), give the
// rotation at every point (free_orientation). An objective made with the fraction curve at a
// changing orientation adds the slerp fraction's genes last (decode_fraction): the nominal rotation
// at point i is then the slerp at tau(t_i) rather than at i / (n - 1).
//
// Threading: evaluate() is const and touches only its Workspace, so any number of threads
// may evaluate at once, each with its own workspace (make_workspace()). Its result depends on
// the genes alone: the same genes give the same bits on every thread.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "bezga/collision/obstacles.hpp"
#include "bezga/geometry/bezier.hpp"
#include "bezga/geometry/orientation.hpp"
#include "bezga/kinematics/robot.hpp"
#include "bezga/planning/result.hpp"
#include "bezga/planning/scenario.hpp"

namespace bezga {

class Objective;

// Per-thread scratch, sized once for the objective's order and point count. An objective
// with more state derives from it and returns its own type from make_workspace().
struct Workspace {
  explicit Workspace(const Objective& objective);
  virtual ~Workspace() = default;

  Points control_points;             // (order + 1) x 3
  PathSampler sampler;               // this thread's sampler (shares the weight matrix)
  Points path;                       // n x 3
  std::vector<std::uint8_t> valid8;  // n x 8, branch_validity's output
  std::vector<std::uint8_t> masks;   // n, bit k = configuration C_k available
  std::vector<std::uint8_t> near;    // n, 1 = within the safe distance of a box
  // Set by evaluate_path / analyse_path: `path` holds a given path (a composite chain's
  // samples) and sample_path leaves it as it is.
  bool path_given = false;
  // With orientation freedom only (Objective::set_freedom): the freedom's control points,
  // (order + 1) x 3 (angle, tilt_x, tilt_y); their samples, n x 3; the rotation per point, as
  // OrientationPath::sampled and row-major n x 9 for the batch IK.
  Points freedom_control_points;
  Points freedom;
  OrientationPath orientation{Eigen::Matrix3d::Identity()};
  std::vector<double> rotations;
  // With the fraction curve only (Objective::has_fraction): its control points (order + 1) and
  // samples (n) once set_fraction gave them, and the nominal rotation at each point, the slerp at
  // each sample's fraction; all empty until then (the nominal is the scenario's own slerp).
  Eigen::VectorXd fraction_control_points;
  Eigen::VectorXd fraction;
  std::vector<Eigen::Matrix3d> nominal;
};

class Objective {
 public:
  // Validates the scenario against the robot and the order (1..10). fraction_curve: with a changing
  // orientation, the slerp fraction is a curve of its own (freedom_genes.hpp, decode_fraction), its
  // genes after the freedom's; ignored at a fixed orientation.
  Objective(Robot robot, Scenario scenario, int order, bool fraction_curve = false);
  virtual ~Objective() = default;
  Objective(const Objective&) = delete;
  Objective& operator=(const Objective&) = delete;

  virtual ObjectiveKind kind() const = 0;

  int order() const { return order_; }
  int gene_count() const { return 3 * (order_ - 1) + freedom_genes_ + fraction_genes_; }
  // The freedom's genes after the position's (freedom_genes.hpp); 0 without freedom.
  int freedom_gene_count() const { return freedom_genes_; }
  bool has_freedom() const { return freedom_; }
  // The fraction curve's genes, last (decode_fraction); 0 without it.
  int fraction_gene_count() const { return fraction_genes_; }
  bool has_fraction() const { return fraction_genes_ > 0; }
  int points() const { return scenario_.points; }
  const Robot& robot() const { return robot_; }
  const Scenario& scenario() const { return scenario_; }
  const Eigen::Matrix3d& rotation() const { return rotation_; }  // at the start (everywhere when fixed)
  const OrientationPath& orientation() const { return orientation_; }
  // orientation().rotations(points()) when the orientation is not fixed (else empty), made once.
  const std::vector<double>& path_rotations() const { return path_rotations_; }
  const ObstacleSet& obstacles() const { return obstacles_; }
  // The scenario's shapes beyond boxes (nullptr: none), and whether any obstacle is there.
  const Cell* cell() const { return cell_; }
  bool has_obstacles() const { return !obstacles_.empty() || cell_; }
  Spacing spacing() const { return scenario_.arc_length ? Spacing::kArcLength : Spacing::kParameter; }
  // The path sampler every workspace copies (the copies share its weight matrix).
  const PathSampler& sampler() const { return sampler_; }

  virtual std::unique_ptr<Workspace> make_workspace() const;

  // (order + 1) x 3 control points for these genes: start, genes, goal.
  Points control_points(const double* genes) const;
  // (order + 1) x 3 freedom control points for these genes (zeros without freedom).
  Points freedom_control_points(const double* genes) const;
  // The orientation along ws's path: the scenario's (orientation()) without freedom, else the
  // rotations set_freedom made; and the n x 9 rotations the batch IK reads (nullptr when fixed).
  // With the fraction curve too, the rotations its samples give.
  const OrientationPath& orientation(const Workspace& ws) const { return sampled_ ? ws.orientation : orientation_; }
  const double* rotations(const Workspace& ws) const {
    if (sampled_) return ws.rotations.data();
    return path_rotations_.empty() ? nullptr : path_rotations_.data();
  }
  // The freedom's control points of all-zero genes: the middle of [lo, hi], no tilt. What a
  // workspace starts with, and what analyse(control_points) and analyse_path use.
  Points middle_freedom() const;
  // Samples the freedom curves with these control points into ws (freedom, orientation,
  // rotations). Only with freedom.
  void set_freedom(const Eigen::Ref<const Points>& freedom_control_points, Workspace& ws) const;
  // The fraction's control points for these genes (the scenario's slerp, j / order, without the curve).
  Eigen::VectorXd fraction_control_points(const double* genes) const;
  // Samples the fraction curve with these control points into ws (fraction, nominal, and the
  // orientation and rotations with ws's freedom). Only with the fraction curve.
  void set_fraction(const Eigen::Ref<const Eigen::VectorXd>& fraction_control_points, Workspace& ws) const;
  // analyse() of the curve these genes give, freedom and fraction included.
  PlanResult analyse_genes(const double* genes) const;
  // analyse() with the freedom's control points ((order + 1) x 3) beside the curve's.
  PlanResult analyse(const Eigen::Ref<const Points>& control_points,
                     const Eigen::Ref<const Points>& freedom_control_points) const;
  // The same with the fraction's control points (order + 1) too; an empty argument is left at the
  // workspace's start (the middle of the freedom, the scenario's slerp).
  PlanResult analyse_sampled(const Eigen::Ref<const Points>& control_points,
                             const Eigen::Ref<const Points>& freedom_control_points,
                             const Eigen::Ref<const Eigen::VectorXd>& fraction_control_points) const;

  // Fitness of the curve whose inner control points are `genes` (gene_count() values, may be
  // nullptr for order 1). Writes the control points into ws.control_points and evaluates.
  double evaluate(const double* genes, Workspace& ws) const;
  // Fitness of the curve in ws.control_points (any endpoints). What a new objective overrides.
  virtual double evaluate_curve(Workspace& ws) const = 0;

  // Everything a result reports about one curve of this objective's order (any endpoints):
  // path, availability (4 and 8), route, joint angles along the route, FCL clearances, points
  // near obstacles, and best_fitness = evaluate_curve of it. The search fields stay empty.
  // Throws InvalidArgument when the control points are not finite or not of this order.
  PlanResult analyse(const Eigen::Ref<const Points>& control_points) const;

  // The same for a given path of points() x 3 (a composite chain's samples, composite.hpp):
  // evaluate_path is its fitness, analyse_path its analysis with control_points = the chain's
  // stacked control points (segments * (order() + 1) rows) and segments recorded.
  double evaluate_path(const Eigen::Ref<const Points>& path, Workspace& ws) const;
  PlanResult analyse_path(const Eigen::Ref<const Points>& path, const Eigen::Ref<const Points>& control_points,
                          int segments) const;

 protected:
  // Shared steps for evaluate_curve implementations.
  void sample_path(Workspace& ws) const;  // ws.control_points -> ws.path
  // ws.path -> ws.valid8, ws.masks: the SIMD kernels, the one-rotation validity kernel for a
  // fixed orientation, else the general-pose kernel on path_rotations().
  void compute_availability(Workspace& ws) const;
  void compute_near(Workspace& ws) const;  // ws.path -> ws.near
  // ws holds the path (sampled or given) -> every field of r after best_fitness.
  void analyse_workspace(Workspace& ws, PlanResult& r) const;

 private:
  // ws.orientation and ws.rotations from ws's nominal rotations and freedom samples.
  void update_rotations(Workspace& ws) const;
  // ws.fraction_control_points -> ws.fraction and ws.nominal.
  void sample_fraction(Workspace& ws) const;

  Robot robot_;
  Scenario scenario_;
  int order_;
  Eigen::Matrix3d rotation_;
  OrientationPath orientation_;
  std::vector<double> path_rotations_;
  ObstacleSet obstacles_;
  const Cell* cell_;                     // owned by scenario_
  PathSampler sampler_;                  // the prototype every workspace copies
  bool freedom_;                         // has_orientation_freedom(scenario_)
  int freedom_genes_;                    // freedom_gene_count(scenario_, order_)
  int fraction_genes_;                   // fraction_gene_count(order_) with the fraction curve, else 0
  bool sampled_;                         // one rotation per point from the workspace: freedom or the fraction curve
  Eigen::Quaterniond q_start_, q_goal_;  // the slerp's ends, for the fraction curve
};

// The seed's objective, equation (7) with Table 1 and docs/paper.md readings 5 and 6:
//   SAC_i = number of the 4 configurations available at point i (within reach and limits),
//           times lambda when point i is within delta of any box (Euclidean, closed form);
//   fitness = sum_i SAC_i / (switches + 2), switches on the fewest-switch route, each gap run
//           counting as one switch (route.hpp).
// The numerator is summed in integers (far count + lambda * near count), so it is exact and
// independent of summation order. Note the seed's formula as it stands: when the numerator is
// negative (lambda < 0 and most points near a box), more switches make the fitness larger.
class PaperObjective final : public Objective {
 public:
  PaperObjective(Robot robot, Scenario scenario, int order);
  ObjectiveKind kind() const override { return ObjectiveKind::paper; }
  double evaluate_curve(Workspace& ws) const override;
};

}  // namespace bezga
