// The objective base: gene layout, the shared evaluation steps and the full analysis of one
// curve. The seed's fitness itself is in objective_paper.cpp.
#include "bezga/planning/objective.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string_view>
#include <utility>

#include "bezga/core/error.hpp"
#include "bezga/kinematics/ik.hpp"
#include "bezga/planning/freedom_genes.hpp"
#include "detail/enum_names.hpp"

namespace bezga {
namespace {

// The one table of the objective names.
constexpr detail::NameTable<ObjectiveKind, 2> kObjectiveNames{{
    {ObjectiveKind::paper, "paper"},
    {ObjectiveKind::executable, "executable"},
}};

Scenario validated(Scenario scenario, const Robot& robot) {
  validate(scenario, robot);
  return scenario;
}

int validated_order(int order) {
  check_order(order);
  return order;
}

}  // namespace

const char* to_string(ObjectiveKind kind) noexcept { return detail::name_of(kObjectiveNames, kind, "unknown"); }

ObjectiveKind parse_objective_kind(std::string_view name) {
  return detail::parse_name(kObjectiveNames, name, "ga.objective");
}

Workspace::Workspace(const Objective& objective)
    : control_points(objective.order() + 1, 3),
      sampler(objective.sampler()),
      path(objective.points(), 3),
      valid8(static_cast<std::size_t>(objective.points()) * kBranches),
      masks(objective.points()),
      near(objective.points()) {
  control_points.row(0) = objective.scenario().start.transpose();
  control_points.row(objective.order()) = objective.scenario().goal.transpose();
  if (objective.has_freedom()) objective.set_freedom(objective.middle_freedom(), *this);
  // The fraction curve alone: the scenario's slerp until set_fraction (the same rotations, sampled).
  if (objective.has_fraction() && !objective.has_freedom()) objective.set_freedom(objective.middle_freedom(), *this);
}

Objective::Objective(Robot robot, Scenario scenario, int order, bool fraction_curve)
    : robot_(std::move(robot)),
      scenario_(validated(std::move(scenario), robot_)),
      order_(validated_order(order)),
      rotation_(tool_rotation(scenario_)),
      orientation_(orientation_path(scenario_)),
      path_rotations_(orientation_.fixed() ? std::vector<double>{}
                                           : orientation_.rotations(static_cast<std::size_t>(scenario_.points))),
      obstacles_(scenario_.obstacles, scenario_.safe_distance),
      cell_(scenario_.cell && !scenario_.cell->empty() ? scenario_.cell.get() : nullptr),
      sampler_(order_, scenario_.points, spacing()),
      freedom_(has_orientation_freedom(scenario_)),
      freedom_genes_(bezga::freedom_gene_count(scenario_, order_)),
      fraction_genes_(fraction_curve && !orientation_.fixed() ? bezga::fraction_gene_count(order_) : 0),
      sampled_(freedom_ || fraction_genes_ > 0),
      q_start_(orientation_.start()),
      q_goal_(orientation_.goal()) {}

std::unique_ptr<Workspace> Objective::make_workspace() const { return std::make_unique<Workspace>(*this); }

Points Objective::freedom_control_points(const double* genes) const {
  Points cp = Points::Zero(order_ + 1, 3);
  if (freedom_) decode_freedom(scenario_, order_, genes + 3 * (order_ - 1), cp);
  return cp;
}

void Objective::set_freedom(const Eigen::Ref<const Points>& freedom_control_points, Workspace& ws) const {
  ws.freedom_control_points = freedom_control_points;
  ws.freedom.noalias() = sampler_.weights() * ws.freedom_control_points;
  update_rotations(ws);
}

Eigen::VectorXd Objective::fraction_control_points(const double* genes) const {
  Eigen::VectorXd cp(order_ + 1);
  if (fraction_genes_ > 0) {
    decode_fraction(order_, genes + 3 * (order_ - 1) + freedom_genes_, cp);
  } else {
    for (int j = 0; j <= order_; ++j) cp[j] = static_cast<double>(j) / order_;
  }
  return cp;
}

void Objective::set_fraction(const Eigen::Ref<const Eigen::VectorXd>& fraction_control_points, Workspace& ws) const {
  ws.fraction_control_points = fraction_control_points;
  sample_fraction(ws);
  update_rotations(ws);
}

void Objective::sample_fraction(Workspace& ws) const {
  ws.fraction.noalias() = sampler_.weights() * ws.fraction_control_points;
  const std::size_t n = static_cast<std::size_t>(scenario_.points);
  ws.nominal.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    // The ends are R(rpy) and R(goal_rpy) exactly, as the scenario's slerp has them.
    const double tau = std::clamp(ws.fraction[static_cast<Eigen::Index>(i)], 0.0, 1.0);
    ws.nominal[i] = i == 0       ? orientation_.start()
                    : i + 1 == n ? orientation_.goal()
                                 : Eigen::Matrix3d(q_start_.slerp(tau, q_goal_).toRotationMatrix());
  }
}

void Objective::update_rotations(Workspace& ws) const {
  // free_rotations(nominal, ws.freedom) and its rows for the batch IK, in one pass and in the
  // storage of the last evaluation's; the nominal rotations the fraction curve's when it is set,
  // else as orientation_.at() gives them.
  const std::size_t n = static_cast<std::size_t>(scenario_.points);
  std::vector<Eigen::Matrix3d> samples = ws.orientation.release_samples();
  samples.resize(n);
  ws.rotations.resize(9 * n);
  using RowMajor3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
  for (std::size_t i = 0; i < n; ++i) {
    const auto row = static_cast<Eigen::Index>(i);
    const Eigen::Matrix3d nominal = !ws.nominal.empty() ? ws.nominal[i]
                                    : path_rotations_.empty()
                                        ? orientation_.at(i, n)
                                        : Eigen::Matrix3d(Eigen::Map<const RowMajor3>(path_rotations_.data() + 9 * i));
    samples[i] =
        freedom_ ? free_orientation(nominal, ws.freedom(row, 0), ws.freedom(row, 1), ws.freedom(row, 2)) : nominal;
    Eigen::Map<RowMajor3>(ws.rotations.data() + 9 * i) = samples[i];
  }
  ws.orientation = OrientationPath::sampled(std::move(samples));
}

Points Objective::middle_freedom() const {
  const std::vector<double> zeros(static_cast<std::size_t>(gene_count()), 0.0);
  return freedom_control_points(zeros.data());
}

PlanResult Objective::analyse_genes(const double* genes) const {
  if (!sampled_) return analyse(control_points(genes));
  if (fraction_genes_ == 0) return analyse(control_points(genes), freedom_control_points(genes));
  return analyse_sampled(control_points(genes), freedom_ ? freedom_control_points(genes) : Points(),
                         fraction_control_points(genes));
}

Points Objective::control_points(const double* genes) const {
  Points cp(order_ + 1, 3);
  cp.row(0) = scenario_.start.transpose();
  for (int j = 1; j < order_; ++j)
    for (int c = 0; c < 3; ++c) cp(j, c) = genes[3 * (j - 1) + c];
  cp.row(order_) = scenario_.goal.transpose();
  return cp;
}

double Objective::evaluate(const double* genes, Workspace& ws) const {
  double* cp = ws.control_points.data();
  for (int c = 0; c < 3; ++c) {
    cp[c] = scenario_.start[c];
    cp[3 * order_ + c] = scenario_.goal[c];
  }
  for (int g = 0; g < 3 * (order_ - 1); ++g) cp[3 + g] = genes[g];
  if (fraction_genes_ > 0) {  // the nominal rotations first, then the freedom about them
    decode_fraction(order_, genes + 3 * (order_ - 1) + freedom_genes_, ws.fraction_control_points);
    sample_fraction(ws);
    if (!freedom_) update_rotations(ws);
  }
  if (freedom_) {
    decode_freedom(scenario_, order_, genes + 3 * (order_ - 1), ws.freedom_control_points);
    set_freedom(Points(ws.freedom_control_points), ws);
  }
  return evaluate_curve(ws);
}

void Objective::sample_path(Workspace& ws) const {
  if (!ws.path_given) ws.sampler.sample(ws.control_points.data(), ws.path.data());
}

double Objective::evaluate_path(const Eigen::Ref<const Points>& path, Workspace& ws) const {
  if (path.rows() != scenario_.points || !path.allFinite())
    throw_invalid("path must be ", scenario_.points, " finite points for this scenario, got ", path.rows());
  ws.path = path;
  ws.path_given = true;
  return evaluate_curve(ws);
}

PlanResult Objective::analyse_path(const Eigen::Ref<const Points>& path, const Eigen::Ref<const Points>& control_points,
                                   int segments) const {
  std::unique_ptr<Workspace> ws = make_workspace();
  const double fitness = evaluate_path(path, *ws);
  PlanResult r;
  r.objective = kind();
  r.order = order_;
  r.segments = segments;
  r.control_points = control_points;
  r.best_fitness = fitness;
  analyse_workspace(*ws, r);
  return r;
}

void Objective::compute_availability(Workspace& ws) const {
  const std::size_t n = static_cast<std::size_t>(scenario_.points);
  if (orientation_.fixed() && !freedom_) {
    branch_validity(robot_, rotation_, ws.path.data(), n, ws.valid8.data());
  } else {
    IkBatchOutput out;
    out.valid = ws.valid8.data();
    solve_ik_batch(robot_, rotations(ws), ws.path.data(), n, out);
  }
  for (std::size_t i = 0; i < n; ++i) ws.masks[i] = configuration_mask(ws.valid8.data() + kBranches * i);
}

void Objective::compute_near(Workspace& ws) const {
  const auto n = static_cast<std::size_t>(scenario_.points);
  obstacles_.near_mask(ws.path.data(), n, ws.near.data());
  if (!cell_) return;
  const double delta = scenario_.safe_distance + kNearTolerance;  // conservative: a lower bound within delta is near
  for (std::size_t i = 0; i < n; ++i)
    if (!ws.near[i] && cell_->point_bound(ws.path.data() + 3 * i) <= delta) ws.near[i] = 1;
}

PlanResult Objective::analyse(const Eigen::Ref<const Points>& control_points) const {
  const int order = check_control_points(control_points);
  if (order != order_)
    throw_invalid("control_points must have ", order_ + 1, " rows for this order-", order_, " objective, got ",
                  control_points.rows());
  std::unique_ptr<Workspace> ws = make_workspace();
  ws->control_points = control_points;

  PlanResult r;
  r.objective = kind();
  r.order = order_;
  r.control_points = control_points;
  r.best_fitness = evaluate_curve(*ws);
  analyse_workspace(*ws, r);
  return r;
}

PlanResult Objective::analyse(const Eigen::Ref<const Points>& control_points,
                              const Eigen::Ref<const Points>& freedom_control_points) const {
  const int order = check_control_points(control_points);
  if (order != order_)
    throw_invalid("control_points must have ", order_ + 1, " rows for this order-", order_, " objective, got ",
                  control_points.rows());
  if (freedom_control_points.rows() != order_ + 1 || !freedom_control_points.allFinite())
    throw_invalid("freedom_control_points must be ", order_ + 1, " finite rows (angle, tilt_x, tilt_y), got ",
                  freedom_control_points.rows());
  if (!freedom_) throw_invalid("freedom_control_points need a scenario with orientation freedom");
  return analyse_sampled(control_points, freedom_control_points, Eigen::VectorXd());
}

PlanResult Objective::analyse_sampled(const Eigen::Ref<const Points>& control_points,
                                      const Eigen::Ref<const Points>& freedom_control_points,
                                      const Eigen::Ref<const Eigen::VectorXd>& fraction_control_points) const {
  std::unique_ptr<Workspace> ws = make_workspace();
  ws->control_points = control_points;
  if (fraction_control_points.size() > 0) set_fraction(fraction_control_points, *ws);
  if (freedom_control_points.rows() > 0) set_freedom(freedom_control_points, *ws);

  PlanResult r;
  r.objective = kind();
  r.order = order_;
  r.control_points = control_points;
  r.best_fitness = evaluate_curve(*ws);
  analyse_workspace(*ws, r);
  return r;
}

void Objective::analyse_workspace(Workspace& workspace, PlanResult& r) const {
  const int n = scenario_.points;
  Workspace* ws = &workspace;
  // Recompute the shared steps: an objective's evaluate_curve need not leave them in ws.
  sample_path(*ws);
  compute_availability(*ws);
  compute_near(*ws);
  r.path = ws->path;
  const OrientationPath& along = orientation(*ws);
  {
    const std::vector<double> flat = along.rotations(static_cast<std::size_t>(n));
    r.orientations = Eigen::Map<const Rotations>(flat.data(), n, 9);
  }
  if (freedom_) {
    r.freedom_control_points = ws->freedom_control_points;
    r.freedom = ws->freedom;
  }
  if (ws->fraction.size() > 0) {
    r.fraction_control_points = ws->fraction_control_points;
    r.fraction = ws->fraction;
  }

  r.available8 = Eigen::Map<const BranchAvailability>(ws->valid8.data(), n, kBranches);
  r.available.resize(n, kArmConfigurations);
  r.total_available = 0;
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < kArmConfigurations; ++k) r.available(i, k) = (ws->masks[i] >> k) & 1u;
    r.total_available += configuration_count(ws->masks[i]);
  }

  const Route route = fewest_switch_route(ws->masks);
  r.switches = route.switches;
  r.gaps = route.gaps;
  r.feasible = route.feasible;
  r.route = route.intervals;
  r.route_configuration = Eigen::Map<const PointLabels>(route.configuration.data(), n);

  // Joint angles along the route. solve_ik (the scalar reference IK) may disagree with the
  // batch kernel on the last bit at a joint limit; then the reachable branch of the route's
  // configuration nearest the reference is taken, as it is within rounding of the limit.
  r.joint_angles = JointPath::Constant(n, kJoints, std::numeric_limits<double>::quiet_NaN());
  Pose pose = Pose::Identity();
  pose.topLeftCorner<3, 3>() = rotation_;
  Vector6d reference = Vector6d::Zero();
  bool have_reference = false;
  for (int i = 0; i < n; ++i) {
    const int k = route.configuration[i];
    if (k < 0) continue;
    pose.topLeftCorner<3, 3>() = along.at(static_cast<std::size_t>(i), static_cast<std::size_t>(n));
    pose.topRightCorner<3, 1>() = r.path.row(i).transpose();
    const IkSolution s = solve_ik(robot_, pose, have_reference ? &reference : nullptr);
    int chosen = -1;
    double chosen_distance = std::numeric_limits<double>::infinity();
    for (const bool need_valid : {true, false}) {
      for (int b = 2 * k; b <= 2 * k + 1; ++b) {
        if (!(need_valid ? s.valid[b] : s.reachable[b])) continue;
        const double d = have_reference ? (s.q[b] - reference).cwiseAbs().maxCoeff() : static_cast<double>(b);
        if (d < chosen_distance) chosen = b, chosen_distance = d;
      }
      if (chosen >= 0) break;
    }
    if (chosen < 0) continue;
    r.joint_angles.row(i) = s.q[chosen].transpose();
    reference = s.q[chosen];
    have_reference = true;
  }

  // One clearance per obstacle, boxes first, then the cell's shapes (the scenario's numbering).
  std::vector<double> clearance = obstacles_.min_clearance(r.path.data(), static_cast<std::size_t>(n));
  if (cell_) {
    const std::vector<double> shapes = cell_->min_point_distances(r.path.data(), static_cast<std::size_t>(n));
    clearance.insert(clearance.end(), shapes.begin(), shapes.end());
  }
  r.min_clearance = Eigen::Map<const Eigen::VectorXd>(clearance.data(), static_cast<Eigen::Index>(clearance.size()));
  r.near_obstacle = Eigen::Map<const PointFlags>(ws->near.data(), n);
  if (cell_) {  // the shapes' exact distance, not the field's bound the objective counted with
    obstacles_.near_mask(r.path.data(), static_cast<std::size_t>(n), r.near_obstacle.data());
    const double delta = scenario_.safe_distance + kNearTolerance;
    for (int i = 0; i < n; ++i)
      if (!r.near_obstacle[i] && cell_->point_within(r.path.row(i).transpose(), delta)) r.near_obstacle[i] = 1;
  }
  r.points_near_obstacles = static_cast<int>(r.near_obstacle.cast<int>().sum());
}

}  // namespace bezga
